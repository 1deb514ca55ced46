// The paper's 30 s benchmark (section IV-A, Fig. 7) on the MPO-700, from C++ alone: the
// trajectory of swmr.BenchmarkTrajectory, ideal joint tracking, the paper's parameters.
// Prints the per-step time and checks the steer limits hold on every step (exit 1 if not).
//
//   cmake -S . -B build && cmake --build build && build/swmr_benchmark [DT]
// DT: the control period [s] in [0.0001, 1] (default 0.025); an argument swmr::validate refuses
// exits with 2.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <utility>
#include <vector>

#include "swmr/controller.hpp"

namespace {

using swmr::Point;
using swmr::Vec3;

// T_c4b velocity blend of eq. (17) and its derivative (trajectories.tc4b).
std::pair<double, double> tc4b(double v_i, double v_f, double t_i, double t_f, double t) {
  if (t <= t_i) return {v_i, 0.0};
  if (t >= t_f) return {v_f, 0.0};
  const double T = t_f - t_i, tb = 0.1 * T, m = (v_f - v_i) / (T - tb);
  const double tau = t - t_i;
  if (tau < tb) {
    return {v_i + m / std::pow(tb, 2) * std::pow(tau, 3) - m / (2 * std::pow(tb, 3)) * std::pow(tau, 4),
            3 * m / std::pow(tb, 2) * std::pow(tau, 2) - 2 * m / std::pow(tb, 3) * std::pow(tau, 3)};
  }
  const double tau_e = t_f - t;
  if (tau_e < tb) {
    return {v_f - (m / std::pow(tb, 2) * std::pow(tau_e, 3) -
                   m / (2 * std::pow(tb, 3)) * std::pow(tau_e, 4)),
            3 * m / std::pow(tb, 2) * std::pow(tau_e, 2) - 2 * m / std::pow(tb, 3) * std::pow(tau_e, 3)};
  }
  return {v_i + m * tb / 2 + m * (tau - tb), m};
}

// The benchmark command (xi_dot*, xi_ddot*) at time t (trajectories.BenchmarkTrajectory).
std::pair<Vec3, Vec3> benchmark(const std::vector<Point>& hips, double t) {
  const auto hip = [&](int k) { return hips[static_cast<std::size_t>(k - 1) % hips.size()]; };
  const auto about = [&](int k) { return Vec3{0.5 * hip(k).y, -0.5 * hip(k).x, 0.5}; };
  const Vec3 zero{0.0, 0.0, 0.0};
  const double hx2 = hip(2).x, hy2 = hip(2).y;
  if (t < 2.0) return {Vec3{0.5 * (hx2 * hx2 + hy2), 0.0, 0.5}, zero};
  if (t < 6.0) {
    const auto [yd, ydd] = tc4b(0.0, -hx2, 2.0, 6.0, t);
    const double u = 2.0 * yd + hx2;
    return {Vec3{0.5 * (u * u + hy2), yd, 0.5}, Vec3{2.0 * u * ydd, ydd, 0.0}};
  }
  if (t < 8.0) return {about(1), zero};
  if (t < 10.0) return {Vec3{0.2, 0.1, 0.0}, zero};
  if (t < 28.0) {
    static const int order[9] = {1, 2, 3, 4, 2, 1, 4, 3, 1};
    return {about(order[std::min(static_cast<int>(std::floor((t - 10.0) / 2.0)), 8)]), zero};
  }
  return {zero, zero};
}

// The control period t_s [s] from the command line, checked by swmr::validation_error as
// the Python checks ControllerParams.dt (its range [1e-4, 1] s, and below pi / (2
// steer_rate_max)); anything else (not a number, 0, trailing text, more arguments) is a usage
// error: a one-line message and exit code 2, as the swmr CLI does.
constexpr int kExitUsage = 2;

bool parse_dt(int argc, char** argv, const swmr::RobotModel& model, swmr::ControllerParams& params) {
  if (argc > 2) {
    std::fprintf(stderr, "%s: error: expected at most one argument, the control period DT [s] (got %d; "
                 "usage: %s [DT], default 0.025)\n", argv[0], argc - 1, argv[0]);
    return false;
  }
  if (argc < 2) return true;
  const char* text = argv[1];
  char* end = nullptr;
  const double x = std::strtod(text, &end);
  if (end == text || *end != '\0') {
    std::fprintf(stderr, "%s: error: DT '%s' is not a number: give the control period in seconds\n",
                 argv[0], text);
    return false;
  }
  swmr::ControllerParams p = params;
  p.dt = x;
  const std::string error = swmr::validation_error(model, p);
  if (!error.empty()) {
    std::fprintf(stderr, "%s: error: DT = %s s: %s\n", argv[0], text, error.c_str());
    return false;
  }
  params = p;
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  swmr::RobotModel mpo700;  // swmr.robots.mpo700()
  mpo700.hip_positions = {{0.24, 0.19}, {0.24, -0.19}, {-0.24, -0.19}, {-0.24, 0.19}};
  mpo700.steer_offset = 0.045;
  mpo700.wheel_radius = 0.09;
  mpo700.steer_rate_max = 2.0;
  mpo700.steer_accel_max = 25.0;
  swmr::ControllerParams params;  // Table I
  if (!parse_dt(argc, argv, mpo700, params)) return kExitUsage;
  swmr::Controller ctrl(mpo700, params);  // validated: does not throw

  const int steps = static_cast<int>(std::lround(30.0 / params.dt));
  std::vector<double> prev(4, 0.0), times;
  times.reserve(static_cast<std::size_t>(steps));
  double max_rate = 0.0, max_accel = 0.0;
  int qp_levels[4] = {0, 0, 0, 0};
  const swmr::Measurement ideal;  // perfect tracking: the state is the measurement
  for (int k = 0; k < steps; ++k) {
    const auto [cmd, acc] = benchmark(mpo700.hip_positions, k * params.dt);
    const auto t0 = std::chrono::steady_clock::now();
    const swmr::StepOutput& out = ctrl.step(swmr::Command::given, cmd, acc, ideal);
    times.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
    for (int q = 0; q < 4; ++q) {
      if (out.status & (1u << q)) ++qp_levels[q];
    }
    for (std::size_t i = 0; i < 4; ++i) {
      const double rate = out.steer_rates[i];
      max_rate = std::max(max_rate, std::fabs(rate));
      max_accel = std::max(max_accel, std::fabs(rate - prev[i]) / params.dt);
      prev[i] = rate;
    }
  }
  std::sort(times.begin(), times.end());
  std::printf("MPO-700 benchmark, t_s = %g s: %d steps, step median %.3f us, p99 %.3f us\n",
              params.dt, steps, times[times.size() / 2], times[times.size() * 99 / 100]);
  std::printf("QP levels: unconstrained %d, projected %d, dropped wheel %d, relaxed %d\n",
              qp_levels[0], qp_levels[1], qp_levels[2], qp_levels[3]);
  std::printf("max |steer rate| %.6f rad/s (limit 2), max |steer accel| %.6f rad/s^2 (limit 25)\n",
              max_rate, max_accel);
  const bool ok = max_rate <= 2.0 + 1e-9 && max_accel <= 25.0 + 1e-9;
  return ok ? 0 : 1;
}
