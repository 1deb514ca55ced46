// The instantaneous centre of rotation in the base frame (paper section III-A/B); mirror of
// src/swmr/core/icr.py. Points are icr_in_base = (X [m], Y [m]).
#pragma once

#include <optional>
#include <utility>

#include "swmr/model.hpp"
#include "swmr/types.hpp"

namespace swmr {
namespace icr {

/// limit tanh(x / limit).
double _saturate(double x, double limit) noexcept;

/// (x, y) scaled so that its length r becomes limit tanh(r / limit), direction kept.
Point _saturate_norm(double x, double y, double limit) noexcept;

/// Desired ICR* from the desired twist (eq. 7).
Point desired_icr(const Vec3& twist, double icr_radius_max, double icr_eps,
                  Saturation saturation = Saturation::component) noexcept;

/// Desired ICR velocity from the desired twist and its derivative (eq. 8) [m/s].
Point desired_icr_rate(const Vec3& twist, const Vec3& twist_acc, double icr_rate_max,
                       double icr_eps, Saturation saturation = Saturation::component) noexcept;

/// Intersection of two axle lines in normal form t(beta) . (P - h) = 0 (corrected eq. 9);
/// nullopt for parallel lines.
std::optional<Point> axle_intersection(Point hip_i, double beta_i, Point hip_j,
                                       double beta_j) noexcept;

/// Current ICR from steer angles (eq. 9, corrected: docs/concepts/pipeline.md). n = steer_angles.size()
/// >= 1; hips must hold n points.
Point current_icr(Span<const Point> hips, Span<const double> steer_angles,
                  double parallel_threshold, double icr_radius_max) noexcept;

/// epsilon_i = sign(n(beta_i) . (ICR - h_i)): +1 if the ICR is on the positive axle ray.
double side_of_axle(Point hip, double beta, Point icr) noexcept;

/// ICR_ref when ICR_curr is inside a hip's singular zone (eq. 11, corrected).
Point singularity_push(Point icr_curr, Point hip, double beta_s, double zone_radius) noexcept;

inline constexpr double ICR_AT_HIP_TOL = 1e-9;  // [m] an ICR this close to a hip is on it (eq. 13)
inline constexpr double SETTLE_ON_HIP_TOL = 1e-12;  // [m] ICR_curr this close has no direction
inline constexpr double TRANSLATION_RADIUS_FRACTION = 0.999;  // ICR_curr beyond: wheels parallel

/// Steer angle putting icr on the positive axle ray (eq. 13); nullopt on the hip (within tol
/// per coordinate).
std::optional<double> steer_angle_to_icr(Point hip, Point icr,
                                         double tol = ICR_AT_HIP_TOL) noexcept;

/// One (distance [m], index) entry of hips_by_distance.
struct HipDistance {
  double distance = 0.0;
  int index = 0;
};

/// (distance, index) of every hip from icr, nearest first (ties: lower index), into out.
void hips_by_distance(Span<const Point> hips, Point icr, Span<HipDistance> out) noexcept;

/// The settling rule (beyond the paper): ICR* inside hip j's singular zone moved to the zone's
/// boundary on the side of ICR_curr: (that point, j); nullopt when ICR* is in no zone.
std::optional<std::pair<Point, int>> settle_target(Point icr_desired, Point icr_current,
                                                   Span<const Point> hips,
                                                   Span<const double> anchor,
                                                   double zone_radius) noexcept;

/// ICR_ref of the ICR velocity controller (eq. 10, integrated from ICR_curr); bounded (both
/// pointers given) by rate_max as a whole and kept within radius_max of the base.
Point icr_velocity_step(Point icr_current, Point icr_desired, Point icr_rate_desired,
                        double gain, double dt, const double* rate_max = nullptr,
                        const double* radius_max = nullptr) noexcept;

/// What the singular zones decide of ICR_ref: (ICR_ref by eq. 11 or the settling rule, or
/// nullopt for eq. 10; the settled ICR* eq. 10 then aims at with zero velocity, or nullopt).
std::pair<std::optional<Point>, std::optional<Point>> zone_reference(
    Point icr_current, Point icr_desired, Span<const Point> hips, Span<const double> anchor,
    HipDistance nearest, double zone_radius, bool settle = false,
    bool settle_own_hip = false) noexcept;

/// ICR_ref and whether a singular zone decided it: eq. (10), or eq. (11) when ICR_curr is in
/// a zone; with settle, the settling rule first.
std::pair<Point, bool> icr_reference(Point icr_current, Point icr_desired, Point icr_rate_desired,
                                     Span<const Point> hips, Span<const double> anchor,
                                     HipDistance nearest, double gain, double dt,
                                     double zone_radius, bool settle = false,
                                     bool settle_own_hip = false,
                                     const double* rate_max = nullptr,
                                     const double* radius_max = nullptr) noexcept;

/// Eq. (14) from eq. (13)'s angles (angle_valid[i] false: None, the ICR on the hip):
/// reduce_mod_pi(angles[i] - anchor_i) / t_s into out[i] (valid[i] false where None); a wheel
/// with has_target[i] (may be empty: none) aims at target[i] without the pi-flip. out and
/// valid may be angles and angle_valid themselves.
void rates_toward_angles(Span<const double> angles, Span<const bool> angle_valid,
                         Span<const double> anchor, double inv_dt, Span<const bool> has_target,
                         Span<const double> target, Span<double> out,
                         Span<bool> valid) noexcept;

/// Steer rates toward icr (eqs. 13, 14): reduce_mod_pi(beta_i - anchor_i) / t_s into out[i],
/// valid[i] = false where the hip is on icr (eq. 13 undefined). A wheel with has_target[i]
/// (may be empty: none) aims at target[i] without the pi-flip.
void steer_rates_toward(Point icr, Span<const Point> hips, Span<const double> anchor,
                        double inv_dt, Span<const bool> has_target, Span<const double> target,
                        Span<double> out, Span<bool> valid) noexcept;

/// Whether the command is a pure translation: theta_dot* = 0 and v* != 0.
bool is_pure_translation(const Vec3& twist_des) noexcept;

/// Current ICR as the point nearest to all axle lines (eq. 9 generalised); eq. (9)
/// itself when the lines are parallel within beta_th.
Point least_squares_icr(Span<const Point> hips, Span<const double> steer_angles,
                        double parallel_threshold, double icr_radius_max) noexcept;

/// Whether a pure translation is commanded while ICR_curr is at the R_inf bound.
bool is_exact_translation(const Vec3& twist_des, Point icr_current,
                          double icr_radius_max) noexcept;

}  // namespace icr
}  // namespace swmr
