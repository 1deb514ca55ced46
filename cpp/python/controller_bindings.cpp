// swmr._core.Controller: the C++ Controller behind swmr.Controller(backend="native").
//
// Input: the command and measurement as the Python step receives them. Three (or N) exact
// finite Python floats are read directly (what guards.as_vec3 / as_floats would return
// unchanged); anything else is handed to those Python functions, so every object the Python
// accepts (ints, numpy scalars, lists) is converted by the same code.
// Output: the same swmr.StepOutput and swmr.ControllerState types as the Python step. Both are
// frozen slots dataclasses without __post_init__; they are filled through their slot
// descriptors (what object.__setattr__ in their __init__ ends up doing), which costs a
// fraction of calling __init__. The state is built only when read.
#include <nanobind/nanobind.h>
#include <nanobind/stl/pair.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/vector.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "convert.hpp"
#include "swmr/controller.hpp"
#include "swmr/geometry.hpp"
#include "swmr/icr.hpp"
#include "swmr/pymath.hpp"
#include "swmr/kinematics.hpp"

namespace nb = nanobind;
using namespace nb::literals;

namespace {

using swmr::Point;
using swmr::Vec3;
using swmr_py::attr_float;
using swmr_py::model_from;
using swmr_py::params_from;

PyObject* float_tuple(const double* v, std::size_t n) {
  PyObject* t = PyTuple_New(static_cast<Py_ssize_t>(n));
  for (std::size_t i = 0; i < n; ++i) PyTuple_SET_ITEM(t, i, PyFloat_FromDouble(v[i]));
  return t;
}
PyObject* pair_tuple(Point p) {
  PyObject* t = PyTuple_New(2);
  PyTuple_SET_ITEM(t, 0, PyFloat_FromDouble(p.x));
  PyTuple_SET_ITEM(t, 1, PyFloat_FromDouble(p.y));
  return t;
}
PyObject* vec3_tuple(const Vec3& v) { return float_tuple(v.data(), 3); }

// n exact finite floats read from a tuple or list without conversion: true on success.
bool read_exact_floats(PyObject* o, std::size_t n, double* out) {
  PyObject** items;
  Py_ssize_t len;
  if (PyTuple_CheckExact(o)) {
    items = &PyTuple_GET_ITEM(o, 0);
    len = PyTuple_GET_SIZE(o);
  } else if (PyList_CheckExact(o)) {
    items = reinterpret_cast<PyListObject*>(o)->ob_item;
    len = PyList_GET_SIZE(o);
  } else {
    return false;
  }
  if (len != static_cast<Py_ssize_t>(n) || n == 0) return false;
  for (std::size_t i = 0; i < n; ++i) {
    if (!PyFloat_CheckExact(items[i])) return false;
    out[i] = PyFloat_AS_DOUBLE(items[i]);
    if (!std::isfinite(out[i])) return false;  // the slow path decides (it rejects)
  }
  return true;
}

class PyController {
 public:
  PyController(nb::handle model, nb::handle params)
      : ctrl_(model_from(model), params_from(params)), n_(ctrl_.num_wheels()) {
    nb::module_ types = nb::module_::import_("swmr.core.types");
    nb::module_ guards = nb::module_::import_("swmr.core.guards");
    step_output_ = types.attr("StepOutput");
    state_type_ = types.attr("ControllerState");
    status_type_ = types.attr("Status");
    as_vec3_ = guards.attr("as_vec3");
    as_floats_ = guards.attr("as_floats");
    not_measured_ = guards.attr("not_measured");
    for (const char* f : {"steer_rates", "drive_rates", "steer_angles", "twist", "icr_ref",
                          "icr_next", "status", "icr_desired", "icr_current", "twist_measured"}) {
      out_slots_.push_back(step_output_.attr(f));
    }
    for (const char* f : {"steer_angles", "steer_rates", "twist", "drive_rates", "last_command",
                          "command_age", "steer_accels", "raw_steer_angles", "unseen_travel",
                          "fault_age", "stall_age", "sync_error"}) {
      state_slots_.push_back(state_type_.attr(f));
    }
    buf_.assign(3 * n_, 0.0);
  }

  void reset(const std::vector<double>& angles) {
    if (angles.size() != n_) throw nb::value_error("reset: one steer angle per wheel");
    ctrl_.reset({angles.data(), angles.size()});
  }

  nb::object step(nb::handle twist_des, nb::handle twist_acc_des, nb::handle measured) {
    swmr::Command kind = swmr::Command::given;
    Vec3 cmd{0.0, 0.0, 0.0}, acc{0.0, 0.0, 0.0};
    if (twist_des.is_none()) {
      kind = swmr::Command::none;
    } else if (!vec3(twist_des, cmd) ||
               (!twist_acc_des.is_none() && !vec3(twist_acc_des, acc))) {
      kind = swmr::Command::rejected;
    }
    swmr::Measurement meas;
    if (!measured.is_none()) {
      meas.kind = swmr::Measurement::Kind::given;
      const char* fields[3] = {"steer_angles", "steer_rates", "drive_rates"};
      bool given[3] = {true, true, true};
      for (int f = 0; f < 3; ++f) {
        nb::object v = nb::getattr(measured, fields[f], nb::none());
        if (f > 0 && nb::cast<bool>(not_measured_(v))) {
          given[f] = false;  // position-only hardware (guards.not_measured)
        } else if (!floats(v, buf_.data() + f * n_)) {
          meas.kind = swmr::Measurement::Kind::malformed;
        }
      }
      meas.steer_angles = {buf_.data(), n_};
      if (given[1]) meas.steer_rates = {buf_.data() + n_, n_};
      if (given[2]) meas.drive_rates = {buf_.data() + 2 * n_, n_};
    }
    const swmr::StepOutput& r = ctrl_.step(kind, cmd, acc, meas);
    return output(r);
  }

  nb::object state() const {
    const swmr::ControllerState& s = ctrl_.state();
    PyObject* obj = reinterpret_cast<PyTypeObject*>(state_type_.ptr())
                        ->tp_alloc(reinterpret_cast<PyTypeObject*>(state_type_.ptr()), 0);
    if (obj == nullptr) throw nb::python_error();
    nb::object o = nb::steal(obj);
    auto w = [](const swmr::WheelValues& v) { return float_tuple(v.values.data(), v.size); };
    PyObject* values[12] = {float_tuple(s.steer_angles.data(), n_),
                            float_tuple(s.steer_rates.data(), n_),
                            vec3_tuple(s.twist),
                            w(s.drive_rates),
                            vec3_tuple(s.last_command),
                            PyFloat_FromDouble(s.command_age),
                            w(s.steer_accels),
                            w(s.raw_steer_angles),
                            w(s.unseen_travel),
                            PyFloat_FromDouble(s.fault_age),
                            PyFloat_FromDouble(s.stall_age),
                            w(s.sync_error)};
    fill(o, state_slots_, values);
    return o;
  }

  void set_state(nb::handle st) {
    swmr::ControllerState& s = ctrl_.mutable_state();
    auto read = [&](const char* name, double* out, bool allow_empty) -> std::size_t {
      std::vector<double> v = nb::cast<std::vector<double>>(nb::getattr(st, name));
      if (v.size() != n_ && !(allow_empty && v.empty())) {
        throw nb::value_error(("ControllerState." + std::string(name) + " has " +
                               std::to_string(v.size()) + " entries: the robot has " +
                               std::to_string(n_) + " wheels")
                                  .c_str());
      }
      for (std::size_t i = 0; i < v.size(); ++i) out[i] = v[i];
      return v.size();
    };
    auto vec = [&](const char* name) {
      std::vector<double> v = nb::cast<std::vector<double>>(nb::getattr(st, name));
      if (v.size() != 3) throw nb::value_error("ControllerState twist fields hold 3 values");
      return Vec3{v[0], v[1], v[2]};
    };
    read("steer_angles", s.steer_angles.data(), false);
    read("steer_rates", s.steer_rates.data(), false);
    s.twist = vec("twist");
    s.drive_rates.size = read("drive_rates", s.drive_rates.values.data(), true);
    s.last_command = vec("last_command");
    s.command_age = attr_float(st, "command_age");
    s.steer_accels.size = read("steer_accels", s.steer_accels.values.data(), true);
    s.raw_steer_angles.size = read("raw_steer_angles", s.raw_steer_angles.values.data(), true);
    s.unseen_travel.size = read("unseen_travel", s.unseen_travel.values.data(), true);
    s.fault_age = attr_float(st, "fault_age");
    s.stall_age = attr_float(st, "stall_age");
    s.sync_error.size = read("sync_error", s.sync_error.values.data(), true);
  }

  std::size_t num_wheels() const { return n_; }

  // The C++ step alone, for benchmarks/run.py: run (twist_des, twist_acc_des) pairs with
  // perfect tracking from the current state; per-step wall time [us] (steady_clock around
  // each Controller::step; the commands are converted before timing).
  std::vector<double> time_steps(const std::vector<std::pair<std::vector<double>, std::vector<double>>>& cmds) {
    std::vector<Vec3> c(cmds.size()), a(cmds.size());
    for (std::size_t k = 0; k < cmds.size(); ++k) {
      for (int j = 0; j < 3; ++j) {
        c[k][j] = cmds[k].first.at(j);
        a[k][j] = cmds[k].second.at(j);
      }
    }
    std::vector<double> out(cmds.size());
    const swmr::Measurement from_state;
    for (std::size_t k = 0; k < cmds.size(); ++k) {
      const auto t0 = std::chrono::steady_clock::now();
      ctrl_.step(swmr::Command::given, c[k], a[k], from_state);
      const auto t1 = std::chrono::steady_clock::now();
      out[k] = std::chrono::duration<double, std::micro>(t1 - t0).count();
    }
    return out;
  }

 protected:  // FrcController (below) extends it
  bool vec3(nb::handle o, Vec3& out) {
    if (read_exact_floats(o.ptr(), 3, out.data())) return true;
    nb::object v = as_vec3_(o);
    if (v.is_none()) return false;
    nb::tuple t = nb::borrow<nb::tuple>(v);
    for (int k = 0; k < 3; ++k) out[k] = PyFloat_AS_DOUBLE(t[k].ptr());
    return true;
  }

  bool floats(nb::handle o, double* out) {
    if (read_exact_floats(o.ptr(), n_, out)) return true;
    nb::object v = as_floats_(o, n_);
    if (v.is_none()) return false;
    nb::tuple t = nb::borrow<nb::tuple>(v);
    for (std::size_t k = 0; k < n_; ++k) out[k] = PyFloat_AS_DOUBLE(t[k].ptr());
    return true;
  }

  nb::object status(swmr::Status bits) {
    PyObject* key = PyLong_FromUnsignedLong(bits);
    PyObject* hit = PyDict_GetItem(status_cache_.ptr(), key);  // borrowed
    if (hit != nullptr) {
      Py_DECREF(key);
      return nb::borrow(hit);
    }
    nb::object s = status_type_(nb::steal(key));
    status_cache_[nb::int_(bits)] = s;
    return s;
  }

  // Fill a frozen slots dataclass instance through its slot descriptors (steals values).
  static void fill(nb::handle obj, const std::vector<nb::object>& slots, PyObject** values) {
    for (std::size_t k = 0; k < slots.size(); ++k) {
      PyObject* d = slots[k].ptr();
      const int rc = Py_TYPE(d)->tp_descr_set(d, obj.ptr(), values[k]);
      Py_DECREF(values[k]);
      if (rc != 0) throw nb::python_error();
    }
  }

  nb::object output(const swmr::StepOutput& r) {
    const swmr::ControllerState& s = ctrl_.state();
    PyTypeObject* tp = reinterpret_cast<PyTypeObject*>(step_output_.ptr());
    PyObject* obj = tp->tp_alloc(tp, 0);
    if (obj == nullptr) throw nb::python_error();
    nb::object o = nb::steal(obj);
    PyObject* values[10] = {float_tuple(s.steer_rates.data(), n_),
                            float_tuple(s.drive_rates.values.data(), n_),
                            float_tuple(s.steer_angles.data(), n_),
                            vec3_tuple(r.twist),
                            pair_tuple(r.icr_ref),
                            pair_tuple(r.icr_next),
                            status(r.status).release().ptr(),
                            pair_tuple(r.icr_desired),
                            pair_tuple(r.icr_current),
                            vec3_tuple(r.twist_measured)};
    fill(o, out_slots_, values);
    return o;
  }

  swmr::Controller ctrl_;
  std::size_t n_;
  nb::object step_output_, state_type_, status_type_, as_vec3_, as_floats_, not_measured_;
  std::vector<nb::object> out_slots_, state_slots_;
  nb::dict status_cache_;
  std::vector<double> buf_;
};


// swmr._core.FrcController: swmr.frc.frc_step (src/swmr/frc.py) on wpimath's own objects, for
// SwerveController.calculate, through their public interfaces only: the ChassisSpeeds by its
// properties vx, vy, omega; the list of SwerveModuleState by its WPILib struct serialisation
// (wpiutil.wpistruct.packArray: one call, the layout "double speed;Rotation2d angle" with
// Rotation2d "double value", checked by swmr.frc before it builds this), and the returned states
// are made by one unpackArray. Measured (callgrind, N = 4): three properties cost less than
// wpistruct.pack, while state.speed + state.angle.radians() per module cost 3.7 x packArray and
// the constructors SwerveModuleState(speed, Rotation2d(angle)) 2 x unpackArray.
// Everything else is frc_step's arithmetic, in its order (the two are compared bit for bit in
// tests/test_frc.py).
class FrcController : public PyController {
 public:
  FrcController(nb::handle model, nb::handle params, nb::handle wpi, nb::handle clock, double gap)
      : PyController(model, params), clock_(nb::borrow(clock)), gap_(gap) {
    pack_array_ = wpi.attr("packArray");
    unpack_type_ = wpi.attr("unpack_type");
    unpack_array_ = wpi.attr("unpackArray");
    speeds_type_ = wpi.attr("ChassisSpeeds");
    module_type_ = wpi.attr("SwerveModuleState");
    vx_ = nb::steal(PyUnicode_InternFromString("vx"));
    vy_ = nb::steal(PyUnicode_InternFromString("vy"));
    omega_ = nb::steal(PyUnicode_InternFromString("omega"));
    const swmr::RobotModel& m = ctrl_.model();
    hips_ = m.hip_positions;
    rw_ = m.wheel_radius;
    accel_step_ = m.steer_accel_max * ctrl_.params().dt;
    turns_.assign(n_, 0.0);
    angles_.assign(n_, 0.0);
    drives_.assign(n_, 0.0);
    zeros_.assign(n_, 0.0);
    out_.assign(2 * n_, 0.0);
  }

  // SwerveController.calculate: (states, steer_rates) when the call continues from the state (at
  // most gap seconds of clock() since the last) with a ChassisSpeeds and a list or tuple of N
  // SwerveModuleState; otherwise what fallback(speeds, measured) returns (swmr.frc re-synchronises
  // there, or raises the error naming what is wrong).
  nb::object calculate(nb::handle speeds, nb::handle measured, nb::handle accel) {
    if (!clock_.is_valid() || !fallback_.is_valid()) throw nb::type_error("FrcController: cleared");
    PyObject* t = PyObject_CallNoArgs(clock_.ptr());
    if (t == nullptr) throw nb::python_error();
    const double now = PyFloat_AsDouble(t);
    Py_DECREF(t);
    if (now == -1.0 && PyErr_Occurred()) throw nb::python_error();
    if (now - last_call_ <= gap_) {
      nb::object out = calculate_now(speeds, measured, accel);
      if (!out.is_none()) {
        last_call_ = now;
        return out;
      }
    }
    return accel.is_none() ? fallback_(speeds, measured) : fallback_(speeds, measured, accel);
  }

  // frc_step on (speeds, measured, accel), without the clock: None when they are not exactly the
  // types it reads (accel: None, or a ChassisSpeeds; its use checked by swmr.frc's fallback).
  nb::object calculate_now(nb::handle speeds, nb::handle measured, nb::handle accel) {
    PyTypeObject* st = reinterpret_cast<PyTypeObject*>(speeds_type_.ptr());
    if (!PyObject_TypeCheck(speeds.ptr(), st)) return nb::none();
    Vec3 acc{0.0, 0.0, 0.0};
    if (!accel.is_none()) {
      if (!accel_ok_ || !PyObject_TypeCheck(accel.ptr(), st)) return nb::none();
      read_speeds(accel, acc);
    }
    PyObject* seq = measured.ptr();
    if (!PyList_Check(seq) && !PyTuple_Check(seq)) return nb::none();
    PyObject** items = PySequence_Fast_ITEMS(seq);
    const Py_ssize_t len = PySequence_Fast_GET_SIZE(seq);
    if (len != static_cast<Py_ssize_t>(n_)) return nb::none();
    PyTypeObject* mt = reinterpret_cast<PyTypeObject*>(module_type_.ptr());
    for (Py_ssize_t i = 0; i < len; ++i) {
      if (!PyObject_TypeCheck(items[i], mt)) return nb::none();
    }
    Vec3 cmd;
    read_speeds(speeds, cmd);
    read_doubles(pack_array_(measured), 2 * n_, out_.data());  // (speed, angle) per module
    step(cmd, acc);
    nb::object bytes = nb::steal(PyBytes_FromStringAndSize(reinterpret_cast<const char*>(out_.data()),
                                                           static_cast<Py_ssize_t>(2 * n_ * sizeof(double))));
    nb::object states = unpack_array_(unpack_type_, bytes);
    const swmr::ControllerState& s = ctrl_.state();
    PyObject* rates = PyList_New(static_cast<Py_ssize_t>(n_));
    for (std::size_t i = 0; i < n_; ++i) {
      PyList_SET_ITEM(rates, i, PyFloat_FromDouble(s.steer_rates[i]));
    }
    PyObject* pair = PyTuple_New(2);
    PyTuple_SET_ITEM(pair, 0, states.release().ptr());
    PyTuple_SET_ITEM(pair, 1, rates);
    ++steps_;
    return nb::steal(pair);
  }

  nb::object last_output() {
    if (held_) return output(held_result_);
    swmr::StepOutput r = ctrl_.result();
    r.status = r.status | zone_status_;
    return output(r);
  }
  nb::object last_status() { return status(held_ ? held_result_.status : (ctrl_.result().status | zone_status_)); }

  std::vector<double> turns() const { return turns_; }
  void set_turns(const std::vector<double>& t) {
    if (t.size() != n_) throw nb::value_error("FrcController.turns: one value per module");
    turns_ = t;
  }

 private:
  // (vx, vy, omega) of a ChassisSpeeds, by its properties (what swmr.frc reads; three property
  // reads cost less than one wpistruct.pack call).
  void read_speeds(nb::handle speeds, Vec3& out) {
    PyObject* const names[3] = {vx_.ptr(), vy_.ptr(), omega_.ptr()};
    for (int k = 0; k < 3; ++k) {
      PyObject* v = PyObject_GetAttr(speeds.ptr(), names[k]);
      if (v == nullptr) throw nb::python_error();
      out[k] = PyFloat_AsDouble(v);
      Py_DECREF(v);
      if (out[k] == -1.0 && PyErr_Occurred()) throw nb::python_error();
    }
  }

  static void read_doubles(const nb::object& b, std::size_t n, double* out) {
    if (!PyBytes_Check(b.ptr()) || PyBytes_GET_SIZE(b.ptr()) != static_cast<Py_ssize_t>(n * sizeof(double))) {
      throw nb::type_error("swmr.frc: unexpected wpistruct size");
    }
    std::memcpy(out, PyBytes_AS_STRING(b.ptr()), n * sizeof(double));
  }

  // frc_step on out_ = (speed, raw angle) per module and cmd; leaves (speed, wrapped angle).
  void step(const Vec3& cmd, const Vec3& acc) {
    using swmr::geometry::PI;
    using swmr::geometry::TWO_PI;
    const swmr::ControllerState& s0 = ctrl_.state();
    bool finite_meas = true;
    const double nan = std::nan("");
    for (std::size_t i = 0; i < n_; ++i) {  // unwrap
      double a = out_[2 * i + 1];
      if (std::fabs(a) <= ANGLE_MAX) {
        double u = a + turns_[i];
        const double ref = s0.steer_angles[i];
        if (!(std::fabs(u - ref) <= PI)) {
          turns_[i] = swmr::pymath::py_round((ref - a) / TWO_PI) * TWO_PI;
          u = a + turns_[i];
        }
        a = u;
      } else {
        a = nan;
        finite_meas = false;
      }
      angles_[i] = a;
      // eq. (15)'s measured twist from the controller's own drive rates (frc_step)
      drives_[i] = std::fabs(out_[2 * i]) <= SPEED_MAX ? s0.drive_rates.values[i] : nan;
      if (!std::isfinite(drives_[i])) finite_meas = false;
    }
    const bool zero = cmd[0] == 0.0 && cmd[1] == 0.0 && cmd[2] == 0.0 && acc[0] == 0.0 && acc[1] == 0.0 &&
                      acc[2] == 0.0;
    if (zero && at_rest_) {
      hold(finite_meas);
    } else {
      const bool finite = std::isfinite(cmd[0]) && std::isfinite(cmd[1]) && std::isfinite(cmd[2]) &&
                          std::isfinite(acc[0]) && std::isfinite(acc[1]) && std::isfinite(acc[2]);
      const Vec3 twist = zero && ctrl_.params().icr_space == swmr::IcrSpace::planar ? hold_twist() : cmd;
      swmr::Measurement meas;
      // What swmr.guards.as_floats decides: N finite floats per field, else malformed.
      meas.kind = finite_meas ? swmr::Measurement::Kind::given : swmr::Measurement::Kind::malformed;
      meas.steer_angles = {angles_.data(), n_};
      meas.steer_rates = {zeros_.data(), n_};
      meas.drive_rates = {drives_.data(), n_};
      ctrl_.step(finite ? swmr::Command::given : swmr::Command::rejected, twist, acc, meas);
      held_ = false;
      zone_status_ = settled_in_zone() ? swmr::status::SINGULAR_ZONE : swmr::Status{0};
      speeds_of_drives();
      bool rest = true;
      for (std::size_t i = 0; i < n_; ++i) {
        if (!(std::fabs(out_[2 * i]) <= REST_SPEED)) rest = false;
      }
      at_rest_ = rest;
    }
  }

  // frc.settled_in_zone: ICR* inside a hip's singular zone, ICR_next held elsewhere (settle mode).
  bool settled_in_zone() const {
    const swmr::ControllerParams& p = ctrl_.params();
    if (p.singular_mode != swmr::SingularMode::settle) return false;
    const swmr::StepOutput& r = ctrl_.result();
    const double x = r.icr_desired.x, y = r.icr_desired.y;
    if ((r.icr_next.x == x && r.icr_next.y == y) || !(std::isfinite(x) && std::isfinite(y))) return false;
    for (const Point& h : hips_) {
      if (swmr::pymath::py_hypot(x - h.x, y - h.y) < p.singular_zone_radius) return true;
    }
    return false;
  }

  // frc._held: every module keeps its angle, a turning steer motor braked toward 0 (eq. 12).
  void hold(bool finite_meas) {
    swmr::ControllerState& s = ctrl_.mutable_state();
    const double dt = ctrl_.params().dt;
    const double inv_dt = 1.0 / dt;
    bool sync = true;  // every steer rate 0, every module measured at rest, one turned: hold the measured angles
    bool turned = false;
    for (std::size_t i = 0; i < n_; ++i) {
      const double r = s.steer_rates[i];
      const double nr = std::min(std::max(0.0, r - accel_step_), r + accel_step_);
      s.steer_angles[i] = s.steer_angles[i] + dt * nr;
      s.steer_rates[i] = nr;
      s.steer_accels.values[i] = (nr - r) * inv_dt;
      s.drive_rates.values[i] = 0.0;
      if (!(nr == 0.0 && std::fabs(out_[2 * i]) <= REST_SPEED && std::isfinite(angles_[i]))) sync = false;
      if (std::fabs(angles_[i] - s.steer_angles[i]) > HOLD_SYNC_ANGLE) turned = true;
    }
    if (sync && turned) {
      for (std::size_t i = 0; i < n_; ++i) s.steer_angles[i] = angles_[i];
    }
    s.steer_accels.size = n_;
    s.drive_rates.size = n_;
    s.twist = Vec3{0.0, 0.0, 0.0};
    s.last_command = Vec3{0.0, 0.0, 0.0};
    s.command_age = 0.0;
    held_result_ = swmr::StepOutput{};
    held_result_.status = finite_meas ? swmr::status::UNCONSTRAINED
                                      : (swmr::status::UNCONSTRAINED | swmr::status::MEASUREMENT_FAULT);
    held_ = true;
    speeds_of(held_result_.twist);
  }

  // frc.module_speeds and the wrapped angles into out_.
  void speeds_of(const Vec3& t) {
    const swmr::ControllerState& s = ctrl_.state();
    for (std::size_t i = 0; i < n_; ++i) {
      const double b = s.steer_angles[i];
      const Vec3 f = swmr::kinematics::f_row(hips_[i], 0.0, b);
      out_[2 * i] = f[0] * t[0] + f[1] * t[1] + f[2] * t[2];
      out_[2 * i + 1] = swmr::geometry::wrap_to_pi(b);
    }
  }

  // frc.frc_step's speeds: the step's drive rates (within the drive limits) times r_w, and
  // the wrapped angles.
  void speeds_of_drives() {
    const swmr::ControllerState& s = ctrl_.state();
    for (std::size_t i = 0; i < n_; ++i) {
      out_[2 * i] = s.drive_rates.values[i] * rw_;
      out_[2 * i + 1] = swmr::geometry::wrap_to_pi(s.steer_angles[i]);
    }
  }

  // frc.hold_twist: a HOLD_SPEED twist whose eq. (7) ICR* is eq. (9)'s ICR of the state's angles.
  Vec3 hold_twist() const {
    const swmr::ControllerParams& p = ctrl_.params();
    const swmr::ControllerState& s = ctrl_.state();
    const swmr::Span<const Point> hips(hips_.data(), hips_.size());
    const swmr::Span<const double> angles(s.steer_angles.data(), s.steer_angles.size());
    const Point c = p.icr_least_squares
                        ? swmr::icr::least_squares_icr(hips, angles, p.parallel_threshold, p.icr_radius_max)
                        : swmr::icr::current_icr(hips, angles, p.parallel_threshold, p.icr_radius_max);
    double x = c.x, y = c.y;
    const double r = p.icr_radius_max;
    const double d = swmr::pymath::py_hypot(x, y);
    if (d >= swmr::icr::TRANSLATION_RADIUS_FRACTION * r) {
      const double k = HOLD_SPEED / d;
      return Vec3{k * y, -k * x, 0.0};
    }
    if (p.icr_saturation == swmr::Saturation::norm) {
      if (d > 0.0) {
        const double g = r * std::atanh(d / r) / d;
        x = g * x;
        y = g * y;
      }
    } else {
      x = r * std::atanh(x / r);
      y = r * std::atanh(y / r);
    }
    const double w = HOLD_SPEED / (1.0 + swmr::pymath::py_hypot(x, y));
    const double k = w + p.icr_eps;
    return Vec3{k * y, -k * x, w};
  }

 public:
  static constexpr double REST_SPEED = 1e-3;  // swmr.frc.REST_SPEED [m/s]
  static constexpr double HOLD_SPEED = 1e-4;  // swmr.frc.HOLD_SPEED [m/s, rad/s]
  static constexpr double HOLD_SYNC_ANGLE = 0.05;  // swmr.frc.HOLD_SYNC_ANGLE [rad]
  static constexpr double ANGLE_MAX = 1e9;    // swmr.frc.MEASURED_ANGLE_MAX [rad]
  static constexpr double SPEED_MAX = 1e6;    // swmr.frc.MEASURED_SPEED_MAX [m/s]
  bool accel_ok_ = false;  // params.twist_feedforward: calculate may take an acceleration
  bool at_rest_ = true;
  double last_call_ = std::nan("");  // clock() at the last period [s] (nan: none yet)
  long long steps_ = 0;              // periods stepped
  nb::object clock_;                 // the time source [s] (visited by the GC: it may refer back)
  nb::object fallback_;              // SwerveController's Python path (visited by the GC)

 private:
  double gap_;
  bool held_ = false;
  swmr::Status zone_status_ = 0;  // SINGULAR_ZONE when settled_in_zone() (or'ed into the step's status)
  swmr::StepOutput held_result_;
  nb::object pack_array_, unpack_array_, unpack_type_, speeds_type_, module_type_;
  nb::object vx_, vy_, omega_;  // interned attribute names
  std::vector<Point> hips_;
  double rw_ = 0.0, accel_step_ = 0.0;
  std::vector<double> turns_, angles_, drives_, zeros_, out_;
};

// The fallback is a method of the SwerveController that owns this object (and the clock may
// refer to it too): reference cycles only the GC can break, so the type takes part in it.
int frc_traverse(PyObject* self, visitproc visit, void* arg) {
  Py_VISIT(Py_TYPE(self));
  if (!nb::inst_ready(self)) return 0;
  FrcController* c = nb::inst_ptr<FrcController>(self);
  Py_VISIT(c->clock_.ptr());
  Py_VISIT(c->fallback_.ptr());
  return 0;
}
int frc_clear(PyObject* self) {
  FrcController* c = nb::inst_ptr<FrcController>(self);
  c->clock_.reset();
  c->fallback_.reset();
  return 0;
}
PyType_Slot frc_slots[] = {{Py_tp_traverse, reinterpret_cast<void*>(frc_traverse)},
                           {Py_tp_clear, reinterpret_cast<void*>(frc_clear)},
                           {0, nullptr}};

}  // namespace

// The fields the compiled step reads (the step does not read a RobotModel's names): a
// ControllerParams or RobotModel with any other field is a configuration the core does not
// implement (swmr.core.native refuses it rather than ignore it). The ControllerParams fields are
// the schema's (swmr/param_ranges.hpp, generated from the Python).
const char* const ROBOT_MODEL_FIELDS[] = {
    "hip_positions", "steer_offset", "wheel_radius", "steer_rate_max", "steer_accel_max",
    "drive_rate_max", "drive_accel_max", "steer_jerk_max", "steer_angle_min", "steer_angle_max",
    "name", "steer_joint_names", "drive_joint_names"};

static void bind_controller(nb::module_& m) {
  nb::list mf;
  for (const char* f : ROBOT_MODEL_FIELDS) mf.append(f);
  m.attr("CONTROLLER_PARAMS_FIELDS") = swmr_py::params_fields();
  m.attr("ROBOT_MODEL_FIELDS") = nb::tuple(mf);
  nb::list kinds;  // the limit classes the core has (swmr.core.limits.Limit.KINDS it mirrors)
  for (const std::string& k : swmr::limits::limit_kinds()) kinds.append(k);
  m.attr("LIMIT_KINDS") = nb::tuple(kinds);
  // The C++ presets (swmr::ControllerParams{} and ::robust()) as {field: value}.
  m.attr("PAPER_PARAMS") = swmr_py::params_dict(swmr::ControllerParams{});
  m.attr("ROBUST_PARAMS") = swmr_py::params_dict(swmr::ControllerParams::robust());
  nb::class_<PyController>(m, "Controller",
                           "The compiled control step for one robot (see swmr.core.native).")
      .def(nb::init<nb::handle, nb::handle>(), "model"_a, "params"_a)
      .def("reset", &PyController::reset, "steer_angles"_a)
      .def("step", &PyController::step, "twist_des"_a.none(), "twist_acc_des"_a.none(),
           "measured"_a.none())
      .def_prop_rw("state", &PyController::state, &PyController::set_state)
      .def_prop_ro("num_wheels", &PyController::num_wheels)
      .def("time_steps", &PyController::time_steps, "commands"_a);
  nb::class_<FrcController, PyController>(m, "FrcController",
                                          "swmr.frc.frc_step on wpimath's objects (see swmr.frc).",
                                          nb::type_slots(frc_slots))
      .def(nb::init<nb::handle, nb::handle, nb::handle, nb::handle, double>(), "model"_a, "params"_a,
           "wpi"_a, "clock"_a, "gap"_a)
      .def("calculate", &FrcController::calculate, "speeds"_a.none(), "measured"_a.none(),
           "accel"_a.none() = nb::none(),
           "SwerveController.calculate(speeds, measured, accel=None) -> (states, steer_rates); see swmr.frc.")
      .def("calculate_now", &FrcController::calculate_now, "speeds"_a.none(), "measured"_a.none(),
           "accel"_a.none() = nb::none())
      .def_rw("accel_ok", &FrcController::accel_ok_)
      .def_rw("fallback", &FrcController::fallback_)
      .def("last_output", &FrcController::last_output)
      .def("last_status", &FrcController::last_status)
      .def_prop_rw("turns", &FrcController::turns, &FrcController::set_turns)
      .def_rw("at_rest", &FrcController::at_rest_)
      .def_rw("last_call", &FrcController::last_call_)
      .def_rw("steps", &FrcController::steps_);
}

// swmr._core: what swmr ships (the test-only leaf and stage bindings are swmr._core_testing,
// built with -DSWMR_TEST_BINDINGS=ON). A model or parameters swmr::validate refuses raise
// ValueError with its message (swmr::InvalidArgument is a std::invalid_argument).
NB_MODULE(_core, m) {
  m.doc() = "The compiled control step of swmr (C++17), behind swmr.Controller and swmr.frc.";
  m.attr("CPYTHON_HYPOT") = SWMR_CPYTHON_HYPOT;
  m.attr("CPYTHON_SUM") = SWMR_CPYTHON_SUM;
  bind_controller(m);
}
