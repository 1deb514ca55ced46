// The C++ API's contract: swmr::validate refuses what the Python refuses, with the Python's
// message (the same text as swmr.ConfigError; tests/test_schema.py compares them live through
// the test bindings), the Controller's constructor throws swmr::InvalidArgument for it, and
// StepOutput carries every output of a step.
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "check.hpp"
#include "swmr/controller.hpp"
#include "swmr/validate.hpp"

using namespace swmr;

namespace {

const double inf = std::numeric_limits<double>::infinity();
const double nan = std::numeric_limits<double>::quiet_NaN();

RobotModel mpo700() {
  RobotModel m;
  m.hip_positions = {{0.24, 0.19}, {0.24, -0.19}, {-0.24, -0.19}, {-0.24, 0.19}};
  m.steer_offset = 0.045;
  m.wheel_radius = 0.09;
  m.steer_rate_max = 2.0;
  m.steer_accel_max = 25.0;
  return m;
}

#define CHECK_MESSAGE(got, expected)                                                         \
  do {                                                                                      \
    const std::string g_ = (got), e_ = (expected);                                          \
    if (g_ != e_) {                                                                         \
      std::fprintf(stderr, "%s:%d: message\n  got      '%s'\n  expected '%s'\n", __FILE__, \
                   __LINE__, g_.c_str(), e_.c_str());                                      \
      ++swmr_test::failures();                                                              \
    }                                                                                       \
  } while (0)

void test_py_repr() {
  CHECK_MESSAGE(py_repr(0.0), "0.0");
  CHECK_MESSAGE(py_repr(-0.0), "-0.0");
  CHECK_MESSAGE(py_repr(0.025), "0.025");
  CHECK_MESSAGE(py_repr(1e-5), "1e-05");
  CHECK_MESSAGE(py_repr(0.0001), "0.0001");
  CHECK_MESSAGE(py_repr(2000.0), "2000.0");
  CHECK_MESSAGE(py_repr(1e16), "1e+16");
  CHECK_MESSAGE(py_repr(1e15), "1000000000000000.0");
  CHECK_MESSAGE(py_repr(1.5707963267948966), "1.5707963267948966");
  CHECK_MESSAGE(py_repr(-1.25e-300), "-1.25e-300");
  CHECK_MESSAGE(py_repr(inf), "inf");
  CHECK_MESSAGE(py_repr(-inf), "-inf");
  CHECK_MESSAGE(py_repr(nan), "nan");
}

void test_valid_input() {
  CHECK_MESSAGE(validation_error(mpo700(), ControllerParams{}), "");
  CHECK_MESSAGE(validation_error(mpo700(), ControllerParams::robust()), "");
  ControllerParams fast = ControllerParams::robust();
  fast.dt = 0.001;
  CHECK_MESSAGE(validation_error(mpo700(), fast), "");
}

void test_model_checks() {
  RobotModel m = mpo700();
  m.hip_positions = {{0, 0}, {1, 0}};
  CHECK_MESSAGE(validation_error(m), "RobotModel.hip_positions has 2 wheel(s): an SWMR needs at "
                "least 3 steerable wheels (valid range: N >= 3)");
  m.hip_positions = {{0, 0}, {0, 0}, {1, 1}};
  CHECK_MESSAGE(validation_error(m), "RobotModel.hip_positions: hips 0 (0.0, 0.0) and 1 (0.0, "
                "0.0) coincide (distance 0 m; hips must be distinct, > 1e-6 m apart)");
  m.hip_positions = {{0, 0}, {1, 0}, {2, 0}};
  CHECK_MESSAGE(validation_error(m), "RobotModel.hip_positions = ((0.0, 0.0), (1.0, 0.0), (2.0, "
                "0.0)): all hips are collinear (max distance from their common line 0 m); the "
                "base is not steerable. Place at least one hip off the line (> 1e-6 of the "
                "footprint span).");
  m.hip_positions = {{0, 0}, {1, 0}, {2000, 1}};
  CHECK_MESSAGE(validation_error(m), "RobotModel.hip_positions[2][0] = 2000.0 m: out of range "
                "(valid range: [-1000, 1000] m)");
  m = mpo700();
  m.steer_rate_max = nan;
  CHECK_MESSAGE(validation_error(m), "RobotModel.steer_rate_max = nan: expected a finite real number");
  m = mpo700();
  m.steer_accel_max = 0.0;
  CHECK_MESSAGE(validation_error(m), "RobotModel.steer_accel_max = 0.0 rad/s^2: out of range "
                "(valid range: [0.001, 1e+06] rad/s^2)");
  m = mpo700();
  m.drive_rate_max = -1.0;
  CHECK_MESSAGE(validation_error(m), "RobotModel.drive_rate_max = -1.0 rad/s: out of range (valid "
                "range: (0, 1e+09] rad/s, or inf for none)");
  m = mpo700();
  m.steer_jerk_max = 0.0;
  CHECK_MESSAGE(validation_error(m), "RobotModel.steer_jerk_max = 0.0 rad/s^3: out of range (valid "
                "range: [0.001, 1e+12] rad/s^3, or inf for none)");
  m = mpo700();
  m.steer_angle_min = -1.0;
  m.steer_angle_max = 1.0;
  CHECK_MESSAGE(validation_error(m), "RobotModel.steer_angle_min/max = (-1.0, 1.0) rad: the steer "
                "range must span at least pi rad so every axle direction is reachable (valid: "
                "steer_angle_max - steer_angle_min >= 3.14159)");
  m.steer_angle_min = 0.5;
  m.steer_angle_max = 4.0;
  CHECK_MESSAGE(validation_error(m), "RobotModel.steer_angle_min/max = (0.5, 4.0) rad: the range "
                "must contain the zero angle (valid: steer_angle_min <= 0 <= steer_angle_max)");
  m.steer_angle_min = nan;
  CHECK_MESSAGE(validation_error(m), "RobotModel.steer_angle_min = nan: expected a number or +-inf "
                "(no stop) [rad]");
}

void test_params_checks() {
  const RobotModel m = mpo700();
  ControllerParams p;
  p.dt = 0.0;
  CHECK_MESSAGE(validation_error(m, p), "ControllerParams.dt = 0.0 s: out of range (valid range: "
                "[0.0001, 1] s)");
  p.dt = 0.8;
  CHECK_MESSAGE(validation_error(m, p), "ControllerParams.dt = 0.8 s: with steer_rate_max = 2.0 "
                "rad/s a wheel could turn 3.2 rad >= pi in one step, which the wedge constraints "
                "cannot represent (valid range: (0, 0.785398) s)");
  p = ControllerParams{};
  p.icr_eps = 1e-16;
  CHECK_MESSAGE(validation_error(p), "ControllerParams.icr_eps = 1e-16: out of range (valid range: "
                "[1e-15, 1])");
  p = ControllerParams{};
  p.parallel_threshold = 1.5707963267948966;
  CHECK_MESSAGE(validation_error(p), "ControllerParams.parallel_threshold = 1.5707963267948966: "
                "must be < pi/2 rad (valid range: (0, 1.5708))");
  p = ControllerParams{};
  p.singular_zone_radius = 0.2;
  CHECK_MESSAGE(validation_error(m, p), "ControllerParams.singular_zone_radius = 0.2 m: must be "
                "smaller than half the minimum hip distance of robot 'robot' (valid range: (0, "
                "0.19) m)");
  p = ControllerParams{};
  p.command_timeout = -inf;
  CHECK_MESSAGE(validation_error(p), "ControllerParams.command_timeout = -inf: expected a finite "
                "real number");
  p.command_timeout = inf;  // "no timeout"
  CHECK_MESSAGE(validation_error(p), "");
  p.limits = {std::make_shared<limits::SteerJerk>(2.0)};
  CHECK_MESSAGE(validation_error(p), "SteerJerk.plan_share = 2.0: out of range (valid "
                "range: [0.01, 1])");
  p.limits = {std::make_shared<limits::SteerRange>(), std::make_shared<limits::SteerRange>()};
  CHECK_MESSAGE(validation_error(p), "ControllerParams.limits: SteerRange ('steer_range') is "
                "given twice: give each limit once");
  p.limits = {std::make_shared<limits::Grip>(5.0)};
  CHECK_MESSAGE(validation_error(p), "ControllerParams.limits: a Grip limit has no effect "
                "without icr_space = \"projective\": set that too, or remove the Grip limit");
  p.icr_space = IcrSpace::projective;
  CHECK_MESSAGE(validation_error(p), "");
  p.limits = {limits::make_limit("steer_rate_cap", {{"rate_max", 0.0}})};
  CHECK_MESSAGE(validation_error(p), "SteerRateCap.rate_max = 0.0 rad/s: out of range (valid "
                "range: (0, 1e+06] rad/s)");
  p = ControllerParams{};
  p.anchor = static_cast<Anchor>(7);
  CHECK_MESSAGE(validation_error(p), "ControllerParams.anchor = 7: expected one of ('measured', "
                "'reference')");
  RobotModel stops = mpo700();
  stops.steer_angle_min = -3.0;
  stops.steer_angle_max = 3.0;
  stops.steer_accel_max = 0.001;
  p = ControllerParams{};
  p.dt = 0.0001;
  CHECK_MESSAGE(validation_error(stops, p), "ControllerParams.dt = 0.0001 s: braking a steer joint "
                "of robot 'robot' from steer_rate_max would take 2e+07 control periods; with steer "
                "stops it must take at most 10,000 (raise steer_accel_max or steer_jerk_max, or "
                "lengthen dt)");
}

void test_constructor_refuses_invalid_input() {
  RobotModel two = mpo700();
  two.hip_positions.resize(2);
  for (int k = 0; k < 2; ++k) {
    ControllerParams p;
    if (k == 1) p.dt = 0.0;
    const RobotModel& m = k == 0 ? two : mpo700();
    bool thrown = false;
    try {
      Controller ctrl(m, p);
    } catch (const InvalidArgument& e) {  // a std::invalid_argument
      thrown = true;
      CHECK_MESSAGE(e.what(), validation_error(m, p));
      const std::invalid_argument& base = e;
      CHECK(std::string(base.what()).find(k == 0 ? "hip_positions" : "dt") != std::string::npos);
    }
    CHECK(thrown);
  }
  bool thrown = false;
  try {
    validate(mpo700(), ControllerParams{});
  } catch (const InvalidArgument&) {
    thrown = true;
  }
  CHECK(!thrown);
}

void test_step_output_carries_every_output() {
  Controller ctrl(mpo700(), ControllerParams::robust());
  const Measurement ideal;
  const StepOutput& out = ctrl.step(Command::given, Vec3{0.3, 0.1, 0.5}, Vec3{}, ideal);
  CHECK(&out == &ctrl.result());
  const ControllerState& s = ctrl.state();
  CHECK(out.steer_rates.size() == 4 && out.drive_rates.size() == 4 && out.steer_angles.size() == 4);
  bool moving = false;
  for (std::size_t i = 0; i < 4; ++i) {
    CHECK_BITS(out.steer_rates[i], s.steer_rates[i]);
    CHECK_BITS(out.drive_rates[i], s.drive_rates.values[i]);
    CHECK_BITS(out.steer_angles[i], s.steer_angles[i]);
    moving = moving || out.steer_rates[i] != 0.0 || out.drive_rates[i] != 0.0;
  }
  CHECK(moving);
  for (int j = 0; j < 3; ++j) CHECK_BITS(out.twist[static_cast<std::size_t>(j)], s.twist[static_cast<std::size_t>(j)]);
  const StepOutput snapshot = out;  // a copy is a snapshot
  for (int k = 0; k < 20; ++k) ctrl.step(Command::given, Vec3{0.3, 0.1, 0.5}, Vec3{}, ideal);
  CHECK(snapshot.steer_angles != out.steer_angles);
  for (std::size_t i = 0; i < 4; ++i) CHECK_BITS(out.steer_angles[i], ctrl.state().steer_angles[i]);
}

// A given measurement whose spans have the wrong length is malformed: the step is the one a
// Kind::malformed measurement gives (MEASUREMENT_FAULT), bit for bit, and reads nothing.
void test_measurement_of_the_wrong_length_is_malformed() {
  const double values[5] = {0.01, 0.02, 0.03, 0.04, 0.05};
  Measurement short_angles, long_rates, short_drives, malformed;
  short_angles.kind = long_rates.kind = short_drives.kind = Measurement::Kind::given;
  short_angles.steer_angles = {values, 3};
  long_rates.steer_angles = short_drives.steer_angles = {values, 4};
  long_rates.steer_rates = {values, 5};
  short_drives.drive_rates = {values, 1};
  malformed.kind = Measurement::Kind::malformed;
  Measurement positions_only;  // rates not measured: well formed
  positions_only.kind = Measurement::Kind::given;
  positions_only.steer_angles = {values, 4};
  const Vec3 cmd{0.3, 0.1, 0.5};
  for (const Measurement* m : {&short_angles, &long_rates, &short_drives}) {
    Controller ctrl(mpo700(), ControllerParams{});
    Controller ref(mpo700(), ControllerParams{});
    for (int k = 0; k < 3; ++k) {
      const StepOutput& a = ctrl.step(Command::given, cmd, Vec3{}, *m);
      const StepOutput& b = ref.step(Command::given, cmd, Vec3{}, malformed);
      CHECK((a.status & status::MEASUREMENT_FAULT) != 0);
      CHECK(a.status == b.status);
      for (std::size_t i = 0; i < 4; ++i) {
        CHECK_BITS(a.steer_rates[i], b.steer_rates[i]);
        CHECK_BITS(a.drive_rates[i], b.drive_rates[i]);
      }
      for (std::size_t j = 0; j < 3; ++j) CHECK_BITS(a.twist[j], b.twist[j]);
    }
  }
  Controller ctrl(mpo700(), ControllerParams{});
  const StepOutput& ok = ctrl.step(Command::given, cmd, Vec3{}, positions_only);
  CHECK((ok.status & status::MEASUREMENT_FAULT) == 0);
}

}  // namespace

int main() {
  test_py_repr();
  test_valid_input();
  test_model_checks();
  test_params_checks();
  test_constructor_refuses_invalid_input();
  test_step_output_carries_every_output();
  test_measurement_of_the_wrong_length_is_malformed();
  return TEST_MAIN_RESULT();
}
