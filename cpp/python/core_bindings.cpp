// swmr._core_testing: the C++17 core's leaf functions, one submodule per Python module
// (swmr._core_testing.geometry.wrap_to_pi mirrors swmr.geometry.wrap_to_pi, ...), the stage
// functions (stage_bindings.cpp) and swmr::validate. Points are (x, y) tuples, half-planes
// (a_x, a_y, b) tuples, None where the Python returns None. These bindings exist so
// tests/test_native.py can check each leaf bit for bit against the Python; they are built only
// with -DSWMR_TEST_BINDINGS=ON (`pip install ".[test]" -C cmake.define.SWMR_TEST_BINDINGS=ON`),
// never into the shipped swmr._core.
#include <nanobind/nanobind.h>
#include <nanobind/stl/array.h>
#include <nanobind/stl/function.h>
#include <nanobind/stl/optional.h>
#include <nanobind/stl/pair.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/tuple.h>
#include <nanobind/stl/vector.h>

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <tuple>
#include <vector>

#include "convert.hpp"
#include "swmr/geometry.hpp"
#include "swmr/icr.hpp"
#include "swmr/kinematics.hpp"
#include "swmr/limits.hpp"
#include "swmr/projective.hpp"
#include "swmr/pymath.hpp"
#include "swmr/qp.hpp"
#include "swmr/validate.hpp"
#include "swmr/wedges.hpp"

namespace nb = nanobind;
using namespace nb::literals;

namespace {

using namespace swmr_py;

std::vector<HalfPlane> halfplanes(const std::vector<Triple>& hs) {
  std::vector<HalfPlane> out;
  out.reserve(hs.size());
  for (const Triple& h : hs) out.push_back({std::get<0>(h), std::get<1>(h), std::get<2>(h)});
  return out;
}
Triple htup(const HalfPlane& h) { return {h.ax, h.ay, h.b}; }
swmr::Saturation saturation(const std::string& s) {
  // The Python tests `saturation == "component"` and takes the norm otherwise.
  return s == "component" ? swmr::Saturation::component : swmr::Saturation::norm;
}
using ChartT = std::tuple<Triple, Triple, Triple>;
swmr::projective::Chart chart(const ChartT& c) {
  return {sp(std::get<0>(c)), sp(std::get<1>(c)), sp(std::get<2>(c))};
}
ChartT ctup(const swmr::projective::Chart& c) { return {stup(c.centre), stup(c.e1), stup(c.e2)}; }
std::vector<Triple> wedge_tuple(const swmr::Wedge& w) {
  std::vector<Triple> out;
  for (int k = 0; k < w.count; ++k) out.push_back(htup(w.halfplanes[static_cast<std::size_t>(k)]));
  return out;
}

}  // namespace

void bind_stages(nb::module_& m);

NB_MODULE(_core_testing, m) {
  m.doc() = "The compiled core's leaf and stage functions, for the tests (SWMR_TEST_BINDINGS).";
  m.attr("CPYTHON_HYPOT") = SWMR_CPYTHON_HYPOT;
  m.attr("CPYTHON_SUM") = SWMR_CPYTHON_SUM;

  // swmr::validate on the C++ structs converted from Python objects with the fields of
  // RobotModel and ControllerParams (any object: a SimpleNamespace can hold values the Python
  // classes refuse); "" when valid.
  m.def("validation_error", [](nb::handle model, nb::handle params) {
    return swmr::validation_error(model_from(model), params_from(params));
  }, "model"_a, "params"_a);
  m.def("model_error", [](nb::handle model) { return swmr::validation_error(model_from(model)); });
  m.def("params_error", [](nb::handle params) {
    return swmr::validation_error(params_from(params));
  });
  m.def("py_repr", &swmr::py_repr, "x"_a);

  nb::module_ pm = m.def_submodule("pymath", "CPython float semantics used by the core.");
  pm.def("hypot", &swmr::pymath::py_hypot, "x"_a, "y"_a);
  pm.def("remainder", &swmr::pymath::py_remainder, "x"_a, "y"_a);
  pm.def("atan2", &swmr::pymath::py_atan2, "y"_a, "x"_a);
  pm.def("square", &swmr::pymath::py_square, "x"_a);
  pm.def("pow", &swmr::pymath::py_pow, "x"_a, "y"_a);
  pm.def("round", &swmr::pymath::py_round, "x"_a);
  pm.def("fmod", &swmr::pymath::py_fmod, "x"_a, "y"_a);
  pm.def("max", &swmr::pymath::py_max, "a"_a, "b"_a);
  pm.def("sum", [](const std::vector<double>& v) { return swmr::pymath::py_sum(v.data(), v.size()); });
  pm.def("min", &swmr::pymath::py_min, "a"_a, "b"_a);

  nb::module_ ge = m.def_submodule("geometry");
  ge.def("wrap_to_pi", &swmr::geometry::wrap_to_pi, "angle"_a);
  ge.def("pi_turns", [](double a) -> nb::object {
    const double k = swmr::geometry::pi_turns(a);  // an int in Python (a float if not finite)
    if (!std::isfinite(k)) return nb::float_(k);
    return nb::steal(PyLong_FromDouble(k));
  }, "angle"_a);
  ge.def("reduce_mod_pi", [](double a, std::optional<double> turns) {
    return turns ? swmr::geometry::reduce_mod_pi(a, *turns) : swmr::geometry::reduce_mod_pi(a);
  }, "angle"_a, "turns"_a = nb::none());
  ge.def("sign", &swmr::geometry::sign, "x"_a);

  nb::module_ ki = m.def_submodule("kinematics");
  ki.def("f_row", [](const Pair& hip, double d, double beta) {
    return tup3(swmr::kinematics::f_row(pt(hip), d, beta));
  });
  ki.def("g_row", [](const Pair& hip, double beta) {
    return tup3(swmr::kinematics::g_row(pt(hip), beta));
  });
  ki.def("damped_least_squares",
         [](const std::vector<Triple>& rows, const std::vector<double>& rhs, double damping) {
           const std::vector<Vec3> r = rows3(rows);
           return tup3(swmr::kinematics::damped_least_squares(cs(r), cs(rhs), damping));
         });
  ki.def("_solve_spd3", [](const std::vector<double>& a, const Triple& b, double reg) {
    if (a.size() != 6) throw nb::value_error("_solve_spd3: a holds the 6 upper-triangle entries");
    return tup3(swmr::kinematics::_solve_spd3(a[0], a[1], a[2], a[3], a[4], a[5], std::get<0>(b),
                                              std::get<1>(b), std::get<2>(b), reg));
  });
  ki.def("project_to_null_space",
         [](const std::vector<Triple>& rows, const Triple& twist, double damping) {
           const std::vector<Vec3> r = rows3(rows);
           return tup3(swmr::kinematics::project_to_null_space(cs(r), v3(twist), damping));
         });
  ki.def("drive_rates", [](const std::vector<Pair>& hips, double d, double rw,
                           const std::vector<double>& angles, const std::vector<double>& rates,
                           const Triple& twist) {
    const std::vector<Point> h = points(hips);
    std::vector<double> out(std::min({h.size(), angles.size(), rates.size()}));
    swmr::kinematics::drive_rates(cs(h), d, rw, cs(angles), cs(rates), v3(twist),
                                  {out.data(), out.size()});
    return out;
  });
  ki.def("odometry", [](const std::vector<Pair>& hips, double d, double rw,
                        const std::vector<double>& angles, const std::vector<double>& rates,
                        const std::vector<double>& drive, double damping) {
    const std::vector<Point> h = points(hips);
    return tup3(swmr::kinematics::odometry(cs(h), d, rw, cs(angles), cs(rates),
                                           cs(drive), damping));
  });

  nb::module_ ic = m.def_submodule("icr");
  ic.def("_saturate", &swmr::icr::_saturate);
  ic.def("_saturate_norm", [](double x, double y, double limit) {
    return tup(swmr::icr::_saturate_norm(x, y, limit));
  });
  ic.def("desired_icr", [](const Triple& twist, double r, double eps, const std::string& s) {
    return tup(swmr::icr::desired_icr(v3(twist), r, eps, saturation(s)));
  }, "twist"_a, "icr_radius_max"_a, "icr_eps"_a, "saturation"_a = "component");
  ic.def("desired_icr_rate", [](const Triple& twist, const Triple& acc, double vmax, double eps,
                                const std::string& s) {
    return tup(swmr::icr::desired_icr_rate(v3(twist), v3(acc), vmax, eps, saturation(s)));
  }, "twist"_a, "twist_acc"_a, "icr_rate_max"_a, "icr_eps"_a, "saturation"_a = "component");
  ic.def("axle_intersection", [](const Pair& hi, double bi, const Pair& hj, double bj) {
    return opt(swmr::icr::axle_intersection(pt(hi), bi, pt(hj), bj));
  });
  ic.def("current_icr", [](const std::vector<Pair>& hips, const std::vector<double>& angles,
                           double threshold, double rmax) {
    const std::vector<Point> h = points(hips);
    return tup(swmr::icr::current_icr(cs(h), cs(angles), threshold, rmax));
  });
  ic.def("side_of_axle", [](const Pair& hip, double beta, const Pair& p) {
    return swmr::icr::side_of_axle(pt(hip), beta, pt(p));
  });
  ic.def("singularity_push", [](const Pair& c, const Pair& hip, double beta, double zone) {
    return tup(swmr::icr::singularity_push(pt(c), pt(hip), beta, zone));
  });
  ic.def("steer_angle_to_icr", [](const Pair& hip, const Pair& p) {
    return swmr::icr::steer_angle_to_icr(pt(hip), pt(p));
  });

  nb::module_ q = m.def_submodule("qp");
  q.attr("FEASIBILITY_TOL") = swmr::qp::FEASIBILITY_TOL;
  q.def("project_onto_polygon", [](const Pair& p, const std::vector<Triple>& hps, double tol) {
    const std::vector<HalfPlane> h = halfplanes(hps);
    std::vector<swmr::qp::Violation> scratch(h.size());
    return opt(swmr::qp::project_onto_polygon(pt(p), cs(h), tol,
                                              {scratch.data(), scratch.size()}));
  }, "point"_a, "halfplanes"_a, "tol"_a = swmr::qp::FEASIBILITY_TOL);
  q.def("_empties", [](const std::vector<Triple>& hps, const std::vector<int>& lines, int i,
                       const Pair& a, const Pair& q, double tol) {
    const double ax = std::get<0>(a), ay = std::get<1>(a), qx = std::get<0>(q), qy = std::get<1>(q);
    const std::vector<HalfPlane> h = halfplanes(hps);
    return swmr::qp::_empties(cs(h), lines.data(), static_cast<int>(lines.size()), i, ax, ay,
                              qx, qy, tol);
  });
  q.def("_nearest_feasible_vertex", [](const Pair& p, const std::vector<Triple>& hps, double tol) {
    const std::vector<HalfPlane> h = halfplanes(hps);
    return opt(swmr::qp::_nearest_feasible_vertex(pt(p), cs(h), tol));
  });
  q.def("least_violation_point", [](const Pair& p, const std::vector<Triple>& hps) {
    const std::vector<HalfPlane> h = halfplanes(hps);
    const auto r = swmr::qp::least_violation_point(pt(p), cs(h));
    return std::make_tuple(tup(r.first), r.second);
  });
  q.def("_midline_candidate", [](const Pair& p, const std::vector<Triple>& hps, int i, int j) {
    const std::vector<HalfPlane> h = halfplanes(hps);
    return opt(swmr::qp::_midline_candidate(pt(p), cs(h), i, j));
  });

  nb::module_ we = m.def_submodule("wedges");
  we.def("wedge_halfplanes", [](const Pair& hip, double lo, double hi, double side) {
    const auto w = swmr::wedges::wedge_halfplanes(pt(hip), lo, hi, side);
    return std::make_tuple(htup(w[0]), htup(w[1]));
  });

  namespace pj = swmr::projective;
  nb::module_ pr = m.def_submodule("projective");
  pr.attr("ORIGIN") = stup(pj::ORIGIN);
  pr.attr("ARC_STEP_MAX") = pj::ARC_STEP_MAX;
  pr.attr("REPORT_RADIUS") = pj::REPORT_RADIUS;
  pr.attr("AT_INFINITY_TOL") = pj::AT_INFINITY_TOL;
  pr.attr("ICR_AT_HIP_TOL") = pj::ICR_AT_HIP_TOL;
  pr.attr("ARC_PLAN") = pj::ARC_PLAN;
  pr.def("sphere_length", [](const std::vector<Pair>& hips) {
    const std::vector<Point> h = points(hips);
    return pj::sphere_length(cs(h));
  });
  pr.def("_dot", [](const Triple& a, const Triple& b) { return pj::_dot(sp(a), sp(b)); });
  pr.def("_cross", [](const Triple& a, const Triple& b) { return stup(pj::_cross(sp(a), sp(b))); });
  pr.def("normalized", [](double x, double y, double w) -> std::optional<Triple> {
    const auto s = pj::normalized(x, y, w);
    if (!s) return std::nullopt;
    return stup(*s);
  });
  pr.def("from_planar", [](const Pair& p, double length) { return stup(pj::from_planar(pt(p), length)); });
  pr.def("to_planar", [](const Triple& s, double length) { return opt(pj::to_planar(sp(s), length)); });
  pr.def("reported", [](const Triple& s, double length) { return tup(pj::reported(sp(s), length)); });
  pr.def("desired_icr", [](const Triple& twist, double length, const Triple& hold) {
    return stup(pj::desired_icr(v3(twist), length, sp(hold)));
  });
  pr.def("desired_icr_rate", [](const Triple& twist, const Triple& acc, double length,
                                const Triple& want) {
    return stup(pj::desired_icr_rate(v3(twist), v3(acc), length, sp(want)));
  });
  pr.def("axle_normal", [](const Pair& hip, double beta, double length) {
    return stup(pj::axle_normal(pt(hip), beta, length));
  });
  pr.def("current_icr", [](const std::vector<Pair>& hips, const std::vector<double>& angles,
                           double length) {
    const std::vector<Point> h = points(hips);
    return stup(pj::current_icr(cs(h), cs(angles), length));
  });
  pr.def("arc_toward", [](const Triple& c, const Triple& target) {
    const auto r = pj::arc_toward(sp(c), sp(target));
    return std::make_tuple(stup(r.first), r.second);
  });
  pr.def("steer_sensitivity", [](const Pair& hip, const Triple& s, const Triple& t, double length) {
    return pj::steer_sensitivity(pt(hip), sp(s), sp(t), length);
  });
  pr.def("stopping_rate", &pj::stopping_rate, "distance"_a, "accel_max"_a, "jerk_max"_a);
  pr.def("braking_arc_rate", [](const std::vector<Pair>& hips, const Triple& s, const Triple& t,
                                double arc, double amax, double jmax, double length) {
    const std::vector<Point> h = points(hips);
    return pj::braking_arc_rate(cs(h), sp(s), sp(t), arc, amax, jmax, length);
  });
  pr.def("grip_arc_rate", [](const std::vector<Pair>& hips, const Triple& s, const Triple& t,
                             const std::vector<double>& drive_rates, double rw, double amax,
                             double length) {
    const std::vector<Point> h = points(hips);
    return pj::grip_arc_rate(cs(h), sp(s), sp(t), cs(drive_rates), rw, amax, length);
  });
  pr.def("arc_rate", [](const std::vector<Pair>& hips, const Triple& s, const Triple& t, double arc,
                        const std::vector<double>& steer_rates, nb::handle joint, nb::handle plan) {
    const auto f = [](nb::handle o, const char* name) { return nb::cast<double>(o.attr(name)); };
    const double rate_max = f(joint, "rate_max"), accel_max = f(joint, "accel_max");
    const double jerk_max = f(joint, "jerk_max"), dt = f(joint, "dt");
    const double gain = f(plan, "gain"), length = f(plan, "length");
    std::vector<int> exclude;
    for (nb::handle i : plan.attr("exclude")) exclude.push_back(nb::cast<int>(i));
    const std::vector<Point> h = points(hips);
    return pj::arc_rate(cs(h), sp(s), sp(t), arc, cs(steer_rates), rate_max, accel_max,
                        jerk_max, gain, dt, length, cs(exclude));
  }, "hips"_a, "s"_a, "tangent"_a, "arc"_a, "steer_rates"_a, "joint"_a, "plan"_a);
  pr.def("icr_velocity_step", [](const Triple& c, const Triple& want, const Triple& rate,
                                 const Pair& speed, double dt,
                                 double rate_max, double length) {
    const double arc_rate = std::get<0>(speed), braking_rate = std::get<1>(speed);
    return stup(pj::icr_velocity_step(sp(c), sp(want), sp(rate), arc_rate, dt, rate_max, length,
                                      braking_rate));
  }, "icr_current"_a, "icr_desired"_a, "icr_rate_desired"_a, "speed"_a, "dt"_a, "rate_max"_a,
     "length"_a);
  pr.def("side_of_axle", [](const Pair& hip, double beta, const Triple& s, double length) {
    return pj::side_of_axle(pt(hip), beta, sp(s), length);
  });
  pr.def("steer_angle_to_icr", [](const Pair& hip, const Triple& s, double length, double tol) {
    return pj::steer_angle_to_icr(pt(hip), sp(s), length, tol);
  }, "hip"_a, "s"_a, "length"_a, "tol"_a = pj::ICR_AT_HIP_TOL);
  pr.def("steer_angles_to_icr", [](const std::vector<Pair>& hips, const Triple& s, double length) {
    const std::vector<Point> h = points(hips);
    std::vector<double> out(h.size());
    std::unique_ptr<bool[]> valid(new bool[h.size()]());
    pj::steer_angles_to_icr(cs(h), sp(s), length, {out.data(), out.size()},
                            {valid.get(), h.size()});
    std::vector<std::optional<double>> r;
    for (std::size_t i = 0; i < h.size(); ++i) {
      r.push_back(valid[i] ? std::optional<double>(out[i]) : std::nullopt);
    }
    return r;
  });
  pr.def("chart_at", [](const Triple& c) { return ctup(pj::chart_at(sp(c))); });
  pr.def("chart_coords", [](const ChartT& c, const Triple& s) {
    return tup(pj::chart_coords(chart(c), sp(s)));
  });
  pr.def("chart_point", [](const ChartT& c, const Pair& p) {
    return stup(pj::chart_point(chart(c), pt(p)));
  });
  pr.def("_chart_halfplane", [](const ChartT& c, const Triple& m, double sgn) {
    return wedge_tuple(pj::_chart_halfplane(chart(c), sp(m), sgn));
  });
  pr.def("wedge_halfplanes", [](const ChartT& c, const Pair& hip, double lo, double hi,
                                double side, double length) {
    return wedge_tuple(pj::wedge_halfplanes(chart(c), pt(hip), lo, hi, side, length));
  });

  nb::module_ li = m.def_submodule("limits");
  li.def("eq12_rate_interval", &swmr::limits::eq12_rate_interval);
  li.def("_rise_after", &swmr::limits::_rise_after);
  li.def("jerk_rate_interval", [](double prev, double acc, double vmax, double amax, double jmax,
                                  double dt, std::optional<double> plan) {
    return swmr::limits::jerk_rate_interval(prev, acc, vmax, amax, jmax, dt,
                                            plan ? &*plan : nullptr);
  }, "prev_rate"_a, "prev_accel"_a, "rate_max"_a, "accel_max"_a, "jerk_max"_a, "dt"_a,
     "plan_jerk"_a = nb::none());
  li.def("_bisect_last", [](const std::function<double(double)>& fn, double bound, double lo,
                            double hi) { return swmr::limits::_bisect_last(fn, bound, lo, hi); });
  // braking_rate(steer_limits_of(values), ...): the dead-end chain from limit values.
  li.def("braking_rate_of", [](double angle, double prev, double acc, double vmax, double amax,
                               double dt, double jmax, double amin_, double amax_,
                               std::optional<double> plan) {
    namespace lm = swmr::limits;
    return lm::braking_rate(lm::steer_limits_of(vmax, amax, dt, jmax, amin_, amax_,
                                                plan ? &*plan : nullptr),
                            angle, prev, acc);
  }, "angle"_a, "prev_rate"_a, "prev_accel"_a, "rate_max"_a, "accel_max"_a, "dt"_a,
     "jerk_max"_a = swmr::pymath::inf, "angle_min"_a = -swmr::pymath::inf,
     "angle_max"_a = swmr::pymath::inf, "plan_jerk"_a = nb::none());
  li.def("braking_travel", &swmr::limits::braking_travel);
  li.def("range_rate_interval", [](double angle, double prev, double lo, double hi,
                                   const std::pair<double, double>& stops, nb::handle joint) {
    const auto f = [&](const char* name) { return nb::cast<double>(joint.attr(name)); };
    return swmr::limits::range_rate_interval(angle, prev, lo, hi, stops.first, stops.second,
                                             f("accel_max"), f("jerk_max"), f("dt"));
  }, "angle"_a, "prev_rate"_a, "lo"_a, "hi"_a, "stops"_a, "joint"_a);
  bind_stages(m);

  li.def("drive_scale", [](const std::vector<double>& f, const std::vector<double>& c,
                           const std::vector<double>& p, double vmax, double amax, double dt,
                           bool brake) {
    return swmr::limits::drive_scale(cs(f), cs(c), cs(p), vmax, amax, dt, brake);
  }, "free"_a, "coupled"_a, "prev"_a, "rate_max"_a, "accel_max"_a, "dt"_a, "brake"_a = false);
}
