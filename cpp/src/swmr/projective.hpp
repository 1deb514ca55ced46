// The ICR on the projective plane (icr_space = projective, beyond the paper); mirror of
// src/swmr/core/projective.py, function for function, in the Python's operation order.
//
// A sphere point s = (s_x, s_y, s_w) is a unit vector, one of two antipodal representatives:
// the planar ICR L (s_x, s_y) / s_w [m], or for s_w = 0 the point at infinity of a translation.
// L [m] (sphere_length) is the largest hip distance from the base origin.
#pragma once

#include <array>
#include <optional>
#include <utility>

#include "swmr/pymath.hpp"
#include "swmr/types.hpp"

namespace swmr {
namespace projective {

/// A unit vector of the sphere (one of the two antipodal representatives of an ICR).
using Sphere = std::array<double, 3>;

inline constexpr Sphere ORIGIN{0.0, 0.0, 1.0};  // the ICR at the base origin (a pure rotation)
inline constexpr double ARC_STEP_MAX = 0.5;     // [rad] ICR_ref moves at most this per period
inline constexpr double ARC_FLIP_TOL = 0.05;    // ICR*'s antipode only when nearer by more
inline constexpr double REPORT_RADIUS = 1e9;    // [m] a planar ICR beyond is reported this far
inline constexpr double AT_INFINITY_TOL = 1e-12;  // |s_w| at most this: at infinity (TRANSLATION)
inline constexpr double RANK_TOL = 1e-12;  // eq. (9): minors below this share of trace^2: one line
inline constexpr double ICR_AT_HIP_TOL = 1e-9;  // [m] an ICR this close to a hip is on it (eq. 13)
inline constexpr double ARC_PLAN = 0.15;        // [rad] within this of ICR* arc_rate plans

/// L [m]: the largest hip distance from the base origin (hips not empty).
double sphere_length(Span<const Point> hips) noexcept;

double _dot(const Sphere& a, const Sphere& b) noexcept;
Sphere _cross(const Sphere& a, const Sphere& b) noexcept;

/// (x, y, w) scaled to unit length (by its largest component first); nullopt for the zero
/// vector (or a non-finite largest component).
std::optional<Sphere> normalized(double x, double y, double w) noexcept;

/// The sphere point of a planar ICR (X, Y) [m]: (X, Y, L) normalised.
Sphere from_planar(Point icr, double length) noexcept;

/// The planar ICR L (s_x, s_y) / s_w [m]; nullopt at infinity (or beyond a double's range).
std::optional<Point> to_planar(const Sphere& s, double length) noexcept;

/// The planar ICR as StepOutput reports it: exact within REPORT_RADIUS, else that far along
/// its direction.
Point reported(const Sphere& s, double length) noexcept;

/// ICR* of the desired twist (eq. 7 on the projective plane): (-y_dot, x_dot, L theta_dot)
/// normalised; a zero twist gives hold (ICR_curr).
Sphere desired_icr(const Vec3& twist, double length, const Sphere& hold) noexcept;

/// The velocity of ICR* on the sphere (eq. 8 on the projective plane) [rad/s].
Sphere desired_icr_rate(const Vec3& twist, const Vec3& twist_acc, double length,
                        const Sphere& icr_desired) noexcept;

/// m(beta): the great circle m . s = 0 of wheel i's axle line at steer angle beta (eq. 9).
Sphere axle_normal(Point hip, double beta, double length) noexcept;

/// ICR_curr (eq. 9 on the projective plane): the unit s minimising sum_i (m(beta_i) . s)^2,
/// by Smith's closed-form smallest eigenvalue (hips and steer_angles zipped, not empty).
Sphere current_icr(Span<const Point> hips, Span<const double> steer_angles,
                   double length) noexcept;

/// The representative of s on the side of the twist's own ICR (-y_dot, x_dot, L theta_dot): the
/// wheels' drive direction, kept by eq. (10) on a tie between the two arcs.
Sphere oriented(const Sphere& s, const Vec3& twist, double length) noexcept;

/// (unit tangent at c toward target's nearer representative, the arc [rad] in [0, pi/2]).
/// Whether eq. (10) heads for target's antipode from the oriented c (c . target < -ARC_FLIP_TOL).
bool flips_toward(const Sphere& c, const Sphere& target) noexcept;
std::pair<Sphere, double> arc_toward(const Sphere& c, const Sphere& target) noexcept;

/// d beta_i / d arc [rad/rad] of wheel i's eq. (13) angle along tangent from s; inf on the hip.
double steer_sensitivity(Point hip, const Sphere& s, const Sphere& tangent,
                         double length) noexcept;

/// The largest rate [/s] from which a joint at zero acceleration stops within distance
/// under |accel| <= accel_max and |jerk| <= jerk_max.
double stopping_rate(double distance, double accel_max, double jerk_max) noexcept;

/// The fastest arc rate [rad/s] from which every wheel can still stop its eq. (13) motion
/// within the remaining arc toward ICR*.
double braking_arc_rate(Span<const Point> hips, const Sphere& s, const Sphere& tangent,
                        double arc, double accel_max, double jerk_max, double length) noexcept;

/// The fastest arc rate [rad/s] at which the ICR turns no moving wheel faster than its
/// contact's grip allows: accel_max / max_i |r_w phi_dot_i k_i| (inf with every wheel at rest).
/// d ln|v_i| / d arc: wheel i's relative speed change as the ICR moves (inf on the hip).
double speed_sensitivity(Point hip, const Sphere& s, const Sphere& tangent,
                         double length) noexcept;
/// The share of drive_accel_max the ICR's motion may use: 1 - u / 2 for the wheels' rate use u.
double drive_arc_share(Span<const double> drive_rates, double rate_max) noexcept;
/// The fastest arc rate at which the ICR changes no moving wheel's drive rate faster than
/// accel_max [rad/s^2], the base's speed along the ICR held.
double drive_arc_rate(Span<const Point> hips, const Sphere& s, const Sphere& tangent,
                      Span<const double> drive_rates, double accel_max, double length) noexcept;
/// Whether twist's translation opposes every non-zero translation among twist_prev's and
/// twist_des's (projective.against).
bool against(const Vec3& twist, const Vec3& twist_prev, const Vec3& twist_des) noexcept;
double grip_arc_rate(Span<const Point> hips, const Sphere& s, const Sphere& tangent,
                     Span<const double> drive_rates, double wheel_radius, double accel_max,
                     double length) noexcept;

/// The ICR's speed along the great circle toward ICR* [rad/s]: eq. (10)'s lambda x arc, made
/// braking-aware. steer_rates holds one rate per hip; the wheels listed in exclude are left out.
double arc_rate(Span<const Point> hips, const Sphere& s, const Sphere& tangent, double arc,
                Span<const double> steer_rates, double rate_max, double accel_max,
                double jerk_max, double gain, double dt, double length,
                Span<const int> exclude = {}) noexcept;

/// ICR_ref of the ICR velocity controller on the sphere (eq. 10, integrated from ICR_curr).
Sphere icr_velocity_step(const Sphere& icr_current, const Sphere& icr_desired,
                         const Sphere& icr_rate_desired, double arc_rate, double dt,
                         double rate_max, double length,
                         double braking_rate = pymath::inf) noexcept;

/// sigma_i = sign(k(beta_i) . s): the wedge side of wheel i for the representative s.
double side_of_axle(Point hip, double beta, const Sphere& s, double length) noexcept;

/// Steer angle whose axle line through hip passes through s (eq. 13, homogeneous); nullopt
/// when the ICR is on the hip (within tol [m] per coordinate).
std::optional<double> steer_angle_to_icr(Point hip, const Sphere& s, double length,
                                         double tol = ICR_AT_HIP_TOL) noexcept;

/// steer_angle_to_icr for every wheel: out[i], valid[i] = false where it is None.
void steer_angles_to_icr(Span<const Point> hips, const Sphere& s, double length,
                         Span<double> out, Span<bool> valid) noexcept;

/// The gnomonic chart centred at centre: s ~ centre + x e1 + y e2 (s . centre > 0).
struct Chart {
  Sphere centre, e1, e2;
};

/// The gnomonic chart centred at centre with an orthonormal tangent basis.
Chart chart_at(const Sphere& centre) noexcept;

/// (x, y) of s in the chart (s . centre > 0 required).
Point chart_coords(const Chart& chart, const Sphere& s) noexcept;

/// The sphere point of chart coordinates p.
Sphere chart_point(const Chart& chart, Point p) noexcept;

/// sgn m . s >= 0 in chart coordinates as 0, 1 or 2 half-planes a . p <= b (unit normals):
/// none when the great circle is the chart's line at infinity on the allowed side, an empty
/// pair on the other.
Wedge _chart_halfplane(const Chart& chart, const Sphere& m, double sgn) noexcept;

/// The wedge of ICRs reachable by wheel i with beta in [beta_lo, beta_hi] on side sigma, in
/// the chart: sigma m(beta_hi) . s >= 0 and sigma m(beta_lo) . s <= 0 (0 to 4 half-planes).
Wedge wedge_halfplanes(const Chart& chart, Point hip, double beta_lo, double beta_hi,
                       double side, double length) noexcept;

}  // namespace projective
}  // namespace swmr
