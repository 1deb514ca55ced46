// Canonical cases of the C++ leaf functions (their bit-identity with the Python reference on
// random inputs is tests/test_native.py; these hold without Python).
#include <array>
#include <cmath>
#include <vector>

#include "check.hpp"
#include "swmr/braking.hpp"
#include "swmr/controller.hpp"
#include "swmr/geometry.hpp"
#include "swmr/icr.hpp"
#include "swmr/kinematics.hpp"
#include "swmr/limits.hpp"
#include "swmr/projective.hpp"
#include "swmr/pymath.hpp"
#include "swmr/qp.hpp"
#include "swmr/wedges.hpp"

using namespace swmr;

static void test_pymath() {
  using namespace swmr::pymath;
  CHECK_BITS(py_round(0.5), 0.0);
  CHECK_BITS(py_round(1.5), 2.0);
  CHECK_BITS(py_round(2.5), 2.0);
  CHECK_BITS(py_round(-0.5), 0.0);  // Python: round(-0.5) is the int 0 (no -0.0)
  CHECK_BITS(py_hypot(3.0, 4.0), 5.0);
  CHECK_BITS(py_hypot(-0.0, 0.0), 0.0);
  CHECK_BITS(py_hypot(qnan, inf), inf);
  CHECK(std::isnan(py_hypot(qnan, 1.0)));
  CHECK_BITS(py_hypot(1e300, 1e300), 1.4142135623730952e300);  // no overflow (scaled)
  CHECK_BITS(py_hypot(3e-320, 4e-320), 5e-320);                 // subnormals
  CHECK_BITS(py_remainder(5.0, 2.0), 1.0);  // 5 = 2*2 + 1
  CHECK_BITS(py_remainder(3.0, 2.0), -1.0);  // tie 1.5 -> n = 2 (even)
  CHECK_BITS(py_remainder(-3.0, 2.0), 1.0);
  CHECK_BITS(py_max(-0.0, 0.0), -0.0);  // the first of equals
  CHECK_BITS(py_max(0.0, -0.0), 0.0);
  CHECK(std::isnan(py_max(qnan, 1.0)));
  CHECK_BITS(py_max(1.0, qnan), 1.0);
  CHECK_BITS(py_min(1.0, qnan), 1.0);
  CHECK_BITS(py_atan2(0.0, -0.0), 3.141592653589793);
  CHECK_BITS(py_atan2(-0.0, -1.0), -3.141592653589793);
  CHECK_BITS(py_square(-3.0), 9.0);
  CHECK_BITS(py_fmod(1.5, inf), 1.5);
  // sum(): [1e16, 1.0, -1e16] is 1.0 compensated (CPython 3.12+), 0.0 left to right (3.11).
  const double vals[3] = {1e16, 1.0, -1e16};
  CHECK_BITS(py_sum(vals, 3), SWMR_CPYTHON_SUM >= 312 ? 1.0 : 0.0);
  PySum acc;
  for (const double v : vals) acc.add(v);
  CHECK_BITS(acc.value(), py_sum(vals, 3));
  CHECK_BITS(PySum().value(), 0.0);
  const double neg[1] = {-0.0};
  CHECK_BITS(py_sum(neg, 1), 0.0);  // the int start: 0 + -0.0 is 0.0
}

static void test_geometry() {
  using geometry::PI;
  CHECK_BITS(geometry::wrap_to_pi(PI), PI);        // (-pi, pi]
  CHECK_BITS(geometry::wrap_to_pi(-PI), PI);
  CHECK_NEAR(geometry::wrap_to_pi(3.0 * PI + 0.25), -PI + 0.25, 1e-12);
  CHECK_BITS(geometry::reduce_mod_pi(0.0), 0.0);
  CHECK_NEAR(geometry::reduce_mod_pi(PI - 0.1), -0.1, 1e-15);
  CHECK_BITS(geometry::sign(0.0), 1.0);
  CHECK_BITS(geometry::sign(-0.0), 1.0);
  CHECK_BITS(geometry::sign(-1e-300), -1.0);
}

static void test_kinematics() {
  // Spin in place of a square robot, wheels tangent: odometry recovers the twist.
  const std::array<Point, 4> hips{{{0.2, 0.2}, {-0.2, 0.2}, {-0.2, -0.2}, {0.2, -0.2}}};
  const double d = 0.05, rw = 0.1;
  const Vec3 twist{0.0, 0.0, 1.0};
  std::array<double, 4> beta{}, rates{}, drive{};
  for (int i = 0; i < 4; ++i) beta[i] = std::atan2(hips[i].x, -hips[i].y);  // along the hip velocity
  kinematics::drive_rates(hips, d, rw, beta, rates, twist, drive);
  const Vec3 est = kinematics::odometry(hips, d, rw, beta, rates, drive, 1e-6);
  CHECK_NEAR(est[0], 0.0, 1e-9);
  CHECK_NEAR(est[1], 0.0, 1e-9);
  CHECK_NEAR(est[2], 1.0, 1e-9);
  // No-skid: the twist is already in the null space of G(beta).
  std::array<Vec3, 4> g{};
  for (int i = 0; i < 4; ++i) g[i] = kinematics::g_row(hips[i], beta[i]);
  const Vec3 proj = kinematics::project_to_null_space(g, twist, 1e-3);
  CHECK_NEAR(proj[2], 1.0, 1e-12);
  // A lateral twist is removed entirely by wheels all heading along x.
  std::array<Vec3, 4> gx{};
  for (int i = 0; i < 4; ++i) gx[i] = kinematics::g_row(hips[i], 0.0);
  const Vec3 lat = kinematics::project_to_null_space(gx, Vec3{0.0, 1.0, 0.0}, 1e-3);
  CHECK_NEAR(lat[1], 0.0, 1e-5);
}

static void test_icr() {
  // Two wheels at +-pi/2 around hips (0, +-1): their axles are the lines y = +-1, parallel;
  // a pair at 0 and pi/2 on hips (1, 0), (0, 1) meets at the origin.
  const std::array<Point, 2> hips{{{1.0, 0.0}, {0.0, 1.0}}};
  const std::array<double, 2> beta{{0.0, 0.5 * geometry::PI}};
  const auto p = icr::axle_intersection(hips[0], beta[0], hips[1], beta[1]);
  CHECK(p.has_value());
  CHECK_NEAR(p->x, 1.0, 1e-15);
  CHECK_NEAR(p->y, 1.0, 1e-15);
  const Point c = icr::current_icr(hips, beta, 0.005, 10.0);
  CHECK_NEAR(c.x, 1.0, 1e-15);
  CHECK(!icr::axle_intersection(hips[0], 0.0, hips[1], 0.0).has_value());
  CHECK(!icr::steer_angle_to_icr({1.0, 1.0}, {1.0, 1.0}).has_value());
  CHECK_NEAR(*icr::steer_angle_to_icr({0.0, 0.0}, {0.0, 1.0}), 0.0, 1e-15);
  const Point ic = icr::desired_icr(Vec3{0.0, 0.0, 1.0}, 10.0, 1e-9);
  CHECK_BITS(ic.x, -0.0);
  CHECK_BITS(ic.y, 0.0);
  const Point far = icr::desired_icr(Vec3{1.0, 0.0, 0.0}, 10.0, 1e-9);
  CHECK_NEAR(far.y, 10.0, 1e-12);  // pure translation: the corner R_inf (eq. 7)
  const Point n = icr::_saturate_norm(pymath::inf, -pymath::inf, 10.0);
  CHECK_NEAR(n.x, 10.0 / std::sqrt(2.0), 1e-12);
  CHECK_BITS(icr::side_of_axle({0.0, 0.0}, 0.0, {0.0, 2.0}), 1.0);
  const Point pushed = icr::singularity_push({0.01, 0.0}, {0.0, 0.0}, 0.5 * geometry::PI, 0.015);
  CHECK_NEAR(pushed.x, -0.02, 1e-15);
}

static void test_qp() {
  // The unit square [0, 1]^2.
  const std::array<HalfPlane, 4> sq{{{1, 0, 1}, {-1, 0, 0}, {0, 1, 1}, {0, -1, 0}}};
  std::array<qp::Violation, 4> scratch{};
  auto p = qp::project_onto_polygon({2.0, 0.5}, sq, qp::FEASIBILITY_TOL, scratch);
  CHECK(p.has_value());
  CHECK_BITS(p->x, 1.0);
  CHECK_BITS(p->y, 0.5);
  p = qp::project_onto_polygon({2.0, 3.0}, sq, qp::FEASIBILITY_TOL, scratch);
  CHECK_BITS(p->x, 1.0);
  CHECK_BITS(p->y, 1.0);
  p = qp::project_onto_polygon({0.25, 0.75}, sq, qp::FEASIBILITY_TOL, scratch);
  CHECK_BITS(p->x, 0.25);
  // An empty strip: x <= 0 and x >= 1; its least violation is the midline x = 0.5 (s = 0.5).
  const std::array<HalfPlane, 2> empty{{{1, 0, 0}, {-1, 0, -1}}};
  std::array<qp::Violation, 2> s2{};
  CHECK(!qp::project_onto_polygon({0.5, 0.0}, empty, qp::FEASIBILITY_TOL, s2).has_value());
  const auto lv = qp::least_violation_point({3.0, 2.0}, empty);
  CHECK_NEAR(lv.first.x, 0.5, 1e-15);
  CHECK_BITS(lv.first.y, 2.0);
  CHECK_NEAR(lv.second, 0.5, 1e-15);
  const auto w = wedges::wedge_halfplanes({0.0, 0.0}, -0.1, 0.1, 1.0);
  // The wedge of ICRs on the positive axle ray for beta in [-0.1, 0.1] holds (0, 1).
  CHECK(w[0].ax * 0.0 + w[0].ay * 1.0 <= w[0].b);
  CHECK(w[1].ax * 0.0 + w[1].ay * 1.0 <= w[1].b);
}

static void test_limits() {
  const auto iv = limits::eq12_rate_interval(1.9, 2.0, 25.0, 0.025);
  CHECK_NEAR(iv.first, 1.9 - 0.625, 1e-15);
  CHECK_BITS(iv.second, 2.0);
  CHECK_BITS(limits::_rise_after(1.0, 2.0), 0.0);
  CHECK_NEAR(limits::_rise_after(3.0, 1.0), 2.0 + 1.0, 1e-15);  // (3-1) + (3-2)
  const auto j = limits::jerk_rate_interval(0.0, 0.0, 2.0, 25.0, 1000.0, 0.025);
  CHECK_NEAR(j.second, 0.025 * 25.0, 1e-12);
  CHECK_BITS(limits::braking_travel(-1.0, 0.0, 25.0, pymath::inf, 0.025), 0.0);
  CHECK_NEAR(limits::braking_travel(1.0, 0.0, 25.0, pymath::inf, 0.025),
             0.025 * 0.375, 1e-15);  // one sample at 0.375 rad/s, then <= 0
  const auto r = limits::range_rate_interval(0.0, 0.0, -2.0, 2.0, -0.01, 0.01, 25.0,
                                             pymath::inf, 0.025);
  CHECK(r.second < 2.0 && r.first > -2.0);
  // A wheel at 1.75 rad, beyond its stop at 1.6, at rest: steered back inside within eq. (12).
  const auto back = limits::braking_rate(
      limits::steer_limits_of(2.0, 25.0, 0.025, pymath::inf, -1.6, 1.6), 1.75, 0.0, 0.0);
  CHECK(back.second && back.first < 0.0 && back.first >= -0.025 * 25.0);
  // The jerk limit's interval missing v_max by round-off: v_max to round-off, not 0 (the jerk
  // limit holds; the rate limit is met to round-off, as the Python's braking_rate).
  const auto edge = limits::braking_rate(
      limits::steer_limits_of(0.001, 2.2206143174550976, 0.01, 0.20726930369603816), 1.79,
      0.0009815044393604803, 0.003922249100912377);
  CHECK(!edge.second);
  CHECK_NEAR(edge.first, 0.001, 1e-18);
  CHECK(edge.first >= 0.001);
  const std::array<double, 2> fr{{10.0, -10.0}}, co{{0.0, 0.0}}, pr{{0.0, 0.0}};
  const auto s = limits::drive_scale(fr, co, pr, 5.0, 1000.0, 0.025);
  CHECK_BITS(*s, 0.5);
}

static void test_projective() {
  namespace pj = projective;
  const std::array<Point, 4> hips{{{0.24, 0.2}, {-0.24, 0.2}, {-0.24, -0.2}, {0.24, -0.2}}};
  const double L = pj::sphere_length(hips);
  CHECK_BITS(L, pymath::py_hypot(0.24, 0.2));
  // Concurrent axle lines (eq. 9): their common point, exactly enough.
  const Point P{1.0, 0.5};
  std::array<double, 4> beta{};
  for (int i = 0; i < 4; ++i) {
    beta[i] = std::atan2(P.y - hips[i].y, P.x - hips[i].x) - 0.5 * geometry::PI;
  }
  beta[2] += geometry::PI;  // a wheel driving the other way: the same axle line
  const pj::Sphere c = pj::current_icr(hips, beta, L);
  const auto cp = pj::to_planar(c, L);
  CHECK(cp.has_value());
  CHECK_NEAR(cp->x, P.x, 1e-12);
  CHECK_NEAR(cp->y, P.y, 1e-12);
  CHECK_NEAR(pj::_dot(c, c), 1.0, 1e-15);
  // Parallel axle lines: the point at infinity (s_w = 0) along the axle, no threshold, no R_inf.
  const std::array<double, 4> par{{0.3, 0.3, 0.3, 0.3}};
  const pj::Sphere inf_pt = pj::current_icr(hips, par, L);
  CHECK_BITS(inf_pt[2], 0.0);
  CHECK(!pj::to_planar(inf_pt, L).has_value());
  CHECK_NEAR(std::fabs(inf_pt[0] * std::cos(0.3) + inf_pt[1] * std::sin(0.3)), 0.0, 1e-15);
  const Point far = pj::reported(inf_pt, L);  // reported finite, REPORT_RADIUS away
  CHECK_NEAR(pymath::py_hypot(far.x, far.y), pj::REPORT_RADIUS, 1e-6);
  // ... and the same through a pi flip (one wheel reversed): s_w ~ 0.
  const std::array<double, 4> flip{{0.3, 0.3 + geometry::PI, 0.3, 0.3}};
  CHECK_NEAR(pj::current_icr(hips, flip, L)[2], 0.0, 1e-15);
  // Every axle line the same line (collinear hips, steered along it): a point of that line.
  const std::array<Point, 3> row{{{-0.3, 0.0}, {0.0, 0.0}, {0.3, 0.0}}};
  const std::array<double, 3> along{{0.5 * geometry::PI, 0.5 * geometry::PI, -0.5 * geometry::PI}};
  const pj::Sphere on = pj::current_icr(row, along, 0.3);
  CHECK_NEAR(pj::_dot(pj::axle_normal(row[0], along[0], 0.3), on), 0.0, 1e-15);
  // ICR* (eq. 7): a spin is the origin, a translation the point at infinity of its axle
  // direction, a zero twist holds ICR_curr.
  const pj::Sphere spin = pj::desired_icr(Vec3{0.0, 0.0, 2.0}, L, c);
  CHECK_BITS(spin[2], 1.0);
  const pj::Sphere tr = pj::desired_icr(Vec3{0.5, 0.0, 0.0}, L, c);
  CHECK_BITS(tr[0], -0.0);
  CHECK_BITS(tr[1], 1.0);
  CHECK_BITS(tr[2], 0.0);
  CHECK_BITS(pj::desired_icr(Vec3{0.0, -0.0, 0.0}, L, c)[0], c[0]);
  // Eq. (13) is continuous through infinity: the angle to a translation's ICR from either side.
  const auto b_plus = pj::steer_angle_to_icr(hips[0], {0.0, 1.0, 1e-12}, L);
  const auto b_minus = pj::steer_angle_to_icr(hips[0], {0.0, -1.0, 1e-12}, L);
  CHECK(b_plus && b_minus);
  CHECK_NEAR(geometry::reduce_mod_pi(*b_plus - *b_minus), 0.0, 1e-9);
  CHECK(!pj::steer_angle_to_icr(hips[1], pj::from_planar(hips[1], L), L).has_value());
  // The side sigma_i is the planar epsilon_i for a finite ICR in front (s_w > 0).
  for (int i = 0; i < 4; ++i) {
    CHECK_BITS(pj::side_of_axle(hips[i], 0.2 * i, c, L), icr::side_of_axle(hips[i], 0.2 * i, P));
  }
  // The gnomonic chart: coordinates and points round-trip; its centre is (0, 0).
  const pj::Chart chart = pj::chart_at(c);
  const Point o = pj::chart_coords(chart, c);
  CHECK_NEAR(o.x, 0.0, 1e-15);
  CHECK_NEAR(o.y, 0.0, 1e-15);
  const Point q = pj::chart_coords(chart, pj::chart_point(chart, {0.3, -0.2}));
  CHECK_NEAR(q.x, 0.3, 1e-15);
  CHECK_NEAR(q.y, -0.2, 1e-15);
  // A great circle that is the chart's line at infinity: no half-plane on its allowed side, an
  // empty pair on the other.
  const pj::Chart at_origin = pj::chart_at(pj::ORIGIN);
  CHECK(pj::_chart_halfplane(at_origin, {0.0, 0.0, 1.0}, 1.0).count == 0);
  CHECK(pj::_chart_halfplane(at_origin, {0.0, 0.0, 1.0}, -1.0).count == 2);
  // A wheel's wedge in the chart holds the ICR its mid angle aims at.
  for (int i = 0; i < 4; ++i) {
    const double s = pj::side_of_axle(hips[i], beta[i], c, L);
    const Wedge w = pj::wedge_halfplanes(chart, hips[i], beta[i] - 0.01, beta[i] + 0.01, s, L);
    CHECK(w.count == 2);
    for (int k = 0; k < w.count; ++k) {
      const HalfPlane& h = w.halfplanes[static_cast<std::size_t>(k)];
      CHECK(h.ax * o.x + h.ay * o.y <= h.b + 1e-12);
    }
  }
  // Eq. (10) on the sphere: a step toward ICR*, at most ARC_STEP_MAX, none once there.
  const auto [tangent, arc] = pj::arc_toward(c, tr);
  CHECK(arc > 0.0 && arc <= 0.5 * geometry::PI);
  const pj::Sphere ref = pj::icr_velocity_step(c, tr, {0.0, 0.0, 0.0}, 1e6, 0.025, 1e9, L);
  CHECK_NEAR(std::acos(pymath::py_min(pj::_dot(ref, c), 1.0)), pj::ARC_STEP_MAX, 1e-12);
  CHECK(pj::arc_toward(ref, tr).second < arc);
  const pj::Sphere still = pj::icr_velocity_step(c, c, {0.0, 0.0, 0.0}, 0.0, 0.025, 30.0, L);
  CHECK_BITS(still[0], c[0]);
  (void)tangent;
  // stopping_rate inverts braking::stop_distance at zero acceleration (both branches).
  for (const double d : {1e-4, 0.01, 0.3, 2.0}) {
    for (const double j : {500.0, 1e4, pymath::inf}) {
      const double v = pj::stopping_rate(d, 25.0, j);
      CHECK_NEAR(braking::stop_distance(v, 0.0, 25.0, j), d, 1e-12 * (1.0 + d));
    }
  }
  CHECK_BITS(pj::stopping_rate(0.0, 25.0, 500.0), 0.0);
  CHECK_BITS(pymath::py_pow(8.0, 1.0 / 3.0), 2.0);
  CHECK_BITS(pymath::py_pow(0.0, 1.0 / 3.0), 0.0);
}

// The whole step with ControllerParams::robust(): a pinned robot (its drives measured at rest)
// does not wind eq. (15)'s command up beyond the 20 % band, and reports TWIST_STALLED once that
// has lasted stall_time; a robot that moves never does.
static void test_twist_stalled() {
  RobotModel model;
  model.hip_positions = {{0.24, 0.2}, {-0.24, 0.2}, {-0.24, -0.2}, {0.24, -0.2}};
  model.steer_offset = 0.0;
  model.wheel_radius = 0.09;
  const ControllerParams params = ControllerParams::robust();
  for (const bool pinned : {true, false}) {
    Controller ctrl(model, params);
    std::array<double, 4> angles{}, rates{}, drives{};
    int first = -1;
    double vmax = 0.0;
    for (int k = 0; k < 60; ++k) {
      Measurement meas;  // perfect tracking, or the drives held at rest
      if (pinned) {
        for (std::size_t i = 0; i < 4; ++i) {
          angles[i] = ctrl.state().steer_angles[i];
          rates[i] = ctrl.state().steer_rates[i];
        }
        meas.kind = Measurement::Kind::given;
        meas.steer_angles = angles;
        meas.steer_rates = rates;
        meas.drive_rates = drives;
      }
      const StepOutput& r = ctrl.step(Command::given, Vec3{0.3, 0.0, 0.0}, Vec3{}, meas);
      if ((r.status & status::TWIST_STALLED) != 0 && first < 0) first = k;
      vmax = pymath::py_max(vmax, r.twist[0]);
    }
    CHECK(vmax <= 0.3 * (1.0 + params.twist_correction_max) + 1e-12);
    if (pinned) {
      // held from the first steps on: stalled after stall_time, not before
      CHECK(first * params.dt > params.stall_time - 1e-9);
      CHECK(first * params.dt < params.stall_time + 0.25);
      CHECK(ctrl.state().stall_age > params.stall_time);
    } else {
      CHECK(first < 0);
      CHECK_BITS(ctrl.state().stall_age, 0.0);
    }
  }
}

int main() {
  test_pymath();
  test_twist_stalled();
  test_projective();
  test_geometry();
  test_kinematics();
  test_icr();
  test_qp();
  test_limits();
  return TEST_MAIN_RESULT();
}
