// The instantaneous centre of rotation in the base frame (paper section III-A/B); mirror of
// src/swmr/icr.py. Points are icr_in_base = (X [m], Y [m]).
#pragma once

#include <optional>
#include <utility>

#include "swmr/types.hpp"

namespace swmr {
namespace icr {

/// Eq. (7)/(8) saturation: the paper's per-component tanh, or the tanh of the norm.
enum class Saturation { component, norm };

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

/// Current ICR from steer angles (eq. 9, corrected as in PAPER_NOTES). n = steer_angles.size()
/// >= 1; hips must hold n points.
Point current_icr(Span<const Point> hips, Span<const double> steer_angles,
                  double parallel_threshold, double icr_radius_max) noexcept;

/// epsilon_i = sign(n(beta_i) . (ICR - h_i)): +1 if the ICR is on the positive axle ray.
double side_of_axle(Point hip, double beta, Point icr) noexcept;

/// Index of the hip nearest to icr and its distance [m] (hips not empty).
std::pair<int, double> nearest_hip(Span<const Point> hips, Point icr) noexcept;

/// ICR_ref when ICR_curr is inside a hip's singular zone (eq. 11, corrected).
Point singularity_push(Point icr_curr, Point hip, double beta_s, double zone_radius) noexcept;

/// Steer angle putting icr on the positive axle ray (eq. 13); nullopt on the hip (1e-9 m).
std::optional<double> steer_angle_to_icr(Point hip, Point icr) noexcept;

}  // namespace icr
}  // namespace swmr
