// Uses the installed headers and library as a C++ user does: a four-wheel robot driven forward
// while turning, first with perfect tracking, then with measured steer angles only.
#include <swmr/controller.hpp>

#include <cmath>
#include <cstdio>
#include <vector>

int main() {
  swmr::RobotModel model;
  model.hip_positions = {{0.24, 0.19}, {-0.24, 0.19}, {-0.24, -0.19}, {0.24, -0.19}};
  model.wheel_radius = 0.09;
  if (!swmr::validation_error(model, swmr::ControllerParams::robust()).empty()) return 1;
  swmr::Controller ctrl(model, swmr::ControllerParams::robust());
  const swmr::Vec3 twist{0.3, 0.0, 0.4}, accel{0.0, 0.0, 0.0};
  const swmr::Measurement ideal;  // perfect tracking: the state is the measurement
  for (int k = 0; k < 200; ++k) ctrl.step(swmr::Command::given, twist, accel, ideal);
  // Position-only hardware: the steer angles read back, the rates not measured (empty).
  std::vector<double> angles(ctrl.state().steer_angles);
  swmr::Measurement measured;
  measured.kind = swmr::Measurement::Kind::given;
  measured.steer_angles = angles;
  const swmr::StepOutput& out = ctrl.step(swmr::Command::given, twist, accel, measured);
  std::printf("twist (%.3g, %.3g, %.3g), status %#x\n", out.twist[0], out.twist[1], out.twist[2],
              static_cast<unsigned>(out.status));
  const bool fault = (out.status & swmr::status::MEASUREMENT_FAULT) != 0;
  return !fault && out.twist[0] > 0.2 && out.twist[2] > 0.2 && out.drive_rates.size() == 4 ? 0 : 1;
}
