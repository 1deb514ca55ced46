// Real-time properties of the core: no heap allocation once the caller's buffers exist (a
// counting global operator new), and no exception can escape (every entry point noexcept).
#include <array>
#include <cstdio>
#include <cstdlib>
#include <new>
#include <type_traits>
#include <utility>
#include <vector>

#include "check.hpp"
#include "swmr/controller.hpp"
#include "swmr/geometry.hpp"
#include "swmr/icr.hpp"
#include "swmr/kinematics.hpp"
#include "swmr/limits.hpp"
#include "swmr/projective.hpp"
#include "swmr/qp.hpp"
#include "swmr/wedges.hpp"

namespace {
long g_allocations = 0;
}

void* operator new(std::size_t n) {
  ++g_allocations;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) {
  ++g_allocations;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

using namespace swmr;

// Every leaf is declared noexcept: an exception cannot leave the core.
static_assert(noexcept(geometry::wrap_to_pi(0.0)));
static_assert(noexcept(kinematics::odometry({}, 0.0, 0.0, {}, {}, {}, 0.0)));
static_assert(noexcept(icr::current_icr({}, {}, 0.0, 0.0)));
static_assert(noexcept(qp::project_onto_polygon({}, {}, 0.0, {})));
static_assert(noexcept(qp::least_violation_point({}, {})));
static_assert(noexcept(projective::current_icr({}, {}, 0.0)));
static_assert(noexcept(limits::jerk_rate_interval(0, 0, 0, 0, 0, 0)));
static_assert(noexcept(limits::range_rate_interval(0, 0, 0, 0, 0, 0, 0, 0, 0)));
static_assert(noexcept(limits::drive_scale({}, {}, {}, 0, 0, 0)));
static_assert(noexcept(limits::braking_rate(limits::SteerLimits{}, 0, 0, 0)));
// The enforced limits are built once, at the Controller's construction; asking their pieces
// (virtual interval / braking) allocates nothing and cannot throw.
static_assert(noexcept(std::declval<const limits::SteerLimit&>().interval(0, 0, 0, 0, 0)));
static_assert(noexcept(std::declval<const limits::SteerLimit&>().braking(0, 0, 0, 0, 0)));
static_assert(noexcept(std::declval<Controller&>().step(Command::given, Vec3{}, Vec3{},
                                                       Measurement{})));

// The whole step, N wheels on a circle, every limit enforced or the paper's configuration:
// the number of allocations during `steps` steps after construction.
enum class Config { paper, planar_robust, robust };

static long controller_allocations(std::size_t n, Config config, int steps) {
  RobotModel model;
  for (std::size_t i = 0; i < n; ++i) {
    const double a = 6.283185307179586 * static_cast<double>(i) / static_cast<double>(n) + 0.3;
    model.hip_positions.push_back({0.35 * std::cos(a), 0.25 * std::sin(a)});
  }
  model.steer_offset = 0.045;
  model.wheel_radius = 0.09;
  ControllerParams params;
  if (config != Config::paper) {  // ControllerParams.robust() with every limit of the model
    params = ControllerParams::robust();
    if (config == Config::planar_robust) {  // and the planar options beyond the paper
      params.icr_space = IcrSpace::planar;
      params.icr_least_squares = true;
      params.translation = swmr::Translation::handover;
      params.icr_saturation = Saturation::norm;
    }
    model.drive_rate_max = 10.0;
    model.drive_accel_max = 30.0;
    model.steer_jerk_max = 1000.0;
    model.steer_angle_min = -3.0;
    model.steer_angle_max = 3.0;
  }
  Controller ctrl(model, params);
  std::vector<double> angles(n), rates(n), drives(n);
  const long before = g_allocations;
  for (int k = 0; k < steps; ++k) {
    // Piecewise-constant commands with jumps, spins about a hip, pure translations, stale
    // commands and measurement faults: every stage and fallback of the step.
    const int phase = (k / 40) % 8;
    const Vec3 cmds[8] = {{0.3, 0.0, 0.0}, {0.0, 0.3, 0.8}, {-0.2, 0.1, -1.5}, {0.0, 0.0, 2.0},
                          {0.35 * 2.0 * std::sin(0.3), -0.35 * 2.0 * std::cos(0.3), 2.0},
                          {1e12, -1e12, 3.0}, {0.2, 0.2, 0.0}, {0.0, 0.0, 0.0}};
    Command kind = phase == 7 ? Command::none : Command::given;
    Measurement meas;  // perfect tracking, or a fault every 13 steps
    if (k % 13 == 5) {
      meas.kind = Measurement::Kind::malformed;
    } else if (k % 17 == 3) {
      for (std::size_t i = 0; i < n; ++i) {
        angles[i] = ctrl.state().steer_angles[i] + 3.141592653589793;  // a pi jump
        rates[i] = 0.0;
        drives[i] = 0.0;
      }
      meas.kind = Measurement::Kind::given;
      meas.steer_angles = angles;
      meas.steer_rates = rates;
      meas.drive_rates = drives;
    }
    const StepOutput& r = ctrl.step(kind, cmds[phase], Vec3{0.0, 0.0, 0.0}, meas);
    CHECK(std::isfinite(r.twist[0] + r.twist[1] + r.twist[2]));
  }
  return g_allocations - before;
}

int main() {
  constexpr std::size_t N = 12;
  // Buffers sized once for N wheels (2 half-planes per wheel), before counting starts.
  std::vector<Point> hips(N);
  std::vector<double> beta(N), rates(N), drive(N), out(N), coupled(N), prev(N);
  std::vector<Vec3> rows(N);
  std::vector<HalfPlane> hps(2 * N);
  std::vector<qp::Violation> scratch(2 * N);
  std::vector<icr::HipDistance> near(N);
  for (std::size_t i = 0; i < N; ++i) {
    const double a = 6.283185307179586 * static_cast<double>(i) / N;
    hips[i] = {0.3 * std::cos(a), 0.3 * std::sin(a)};
    beta[i] = 0.1 * static_cast<double>(i) - 0.5;
    rates[i] = 0.2;
    drive[i] = 3.0;
  }
  const long before = g_allocations;
  double sink = 0.0;
  for (int rep = 0; rep < 1000; ++rep) {
    const double k = 1e-3 * rep;
    const Vec3 twist{0.2 + k, -0.1, 0.3 - k};
    const Point want = icr::desired_icr(twist, 10.0, 1e-9, Saturation::norm);
    const Point rate = icr::desired_icr_rate(twist, Vec3{0.1, 0.0, -0.2}, 10.0, 1e-9);
    const Point cur = icr::current_icr(hips, beta, 0.005, 10.0);
    icr::hips_by_distance(hips, cur, near);
    const Point ref{cur.x + 0.025 * rate.x, cur.y + 0.025 * rate.y};
    for (std::size_t i = 0; i < N; ++i) {
      const auto iv = limits::eq12_rate_interval(rates[i], 2.0, 25.0, 0.025);
      const auto jv = limits::jerk_rate_interval(rates[i], 0.0, 2.0, 25.0, 500.0, 0.025);
      const auto rv = limits::range_rate_interval(beta[i], rates[i], jv.first, jv.second, -3.0,
                                                  3.0, 25.0, 500.0, 0.025);
      const auto w = wedges::wedge_halfplanes(hips[i], beta[i] + 0.025 * iv.first,
                                          beta[i] + 0.025 * iv.second,
                                          icr::side_of_axle(hips[i], beta[i], cur));
      hps[2 * i] = w[0];
      hps[2 * i + 1] = w[1];
      rows[i] = kinematics::g_row(hips[i], beta[i]);
      sink += rv.first + geometry::reduce_mod_pi(beta[i] + k) +
              icr::steer_angle_to_icr(hips[i], want).value_or(0.0);
    }
    const projective::Sphere sc = projective::current_icr(hips, beta, 0.3);
    const projective::Sphere sd = projective::desired_icr(twist, 0.3, sc);
    const auto [tangent, arc] = projective::arc_toward(sc, sd);
    const double ar = projective::arc_rate(hips, sc, tangent, arc, rates, 2.0, 25.0, 500.0, 20.0,
                                           0.025, 0.3);
    const projective::Sphere sr = projective::icr_velocity_step(
        sc, sd, projective::desired_icr_rate(twist, Vec3{0.1, 0.0, -0.2}, 0.3, sd), ar, 0.025,
        30.0, 0.3, projective::braking_arc_rate(hips, sc, tangent, arc, 25.0, 500.0, 0.3));
    const projective::Chart chart = projective::chart_at(sc);
    const Wedge pw = projective::wedge_halfplanes(chart, hips[0], beta[0] - 0.05, beta[0] + 0.05,
                                                  projective::side_of_axle(hips[0], beta[0], sc, 0.3),
                                                  0.3);
    sink += projective::reported(sr, 0.3).x + projective::chart_coords(chart, sr).y + pw.count;
    const auto p = qp::project_onto_polygon(ref, hps, qp::FEASIBILITY_TOL, scratch);
    const auto lv = qp::least_violation_point(ref, hps);
    const Vec3 proj = kinematics::project_to_null_space(rows, twist, 1e-3);
    kinematics::drive_rates(hips, 0.05, 0.1, beta, rates, proj, out);
    const Vec3 odo = kinematics::odometry(hips, 0.05, 0.1, beta, rates, drive, 1e-3);
    const auto s = limits::drive_scale(out, coupled, prev, 50.0, 100.0, 0.025);
    sink += (p ? p->x : 0.0) + lv.second + odo[0] + s.value_or(0.0) + near[0].distance + want.x;
  }
  long allocated = g_allocations - before;
  std::printf("allocations during 1000 x (N = %zu leaves): %ld (sink %g)\n", N, allocated, sink);
  CHECK(allocated == 0);
  for (std::size_t n : {3u, 4u, 6u, 8u, 12u}) {
    for (Config config : {Config::paper, Config::planar_robust, Config::robust}) {
      allocated = controller_allocations(n, config, 2000);
      std::printf("allocations during 2000 Controller steps (N = %zu, %s): %ld\n", n,
                  config == Config::paper           ? "paper"
                  : config == Config::planar_robust ? "robust, planar ICR"
                                                    : "robust (projective ICR)",
                  allocated);
      CHECK(allocated == 0);
    }
  }
  // The counter counts: a std::vector does allocate.
  const long probe = g_allocations;
  std::vector<double> v(3);
  CHECK(g_allocations == probe + 1);
  return TEST_MAIN_RESULT();
}
