// Cartesian-space kinematics of an SWMR (paper section II); mirror of src/swmr/core/kinematics.py.
// Twists are twist_base_in_base = (x_dot [m/s], y_dot [m/s], theta_dot [rad/s]); one row per
// wheel, in model order. Sequences of per-wheel values are zipped: the shortest one decides.
#pragma once

#include <utility>

#include "swmr/model.hpp"
#include "swmr/types.hpp"

namespace swmr {
namespace kinematics {

/// f(beta_i) of eq. (1): [cos beta, sin beta, d - h_y cos beta + h_x sin beta].
Vec3 f_row(Point hip, double steer_offset, double beta) noexcept;

/// g(beta_i) of eq. (2): [-sin beta, cos beta, h_x cos beta + h_y sin beta].
Vec3 g_row(Point hip, double beta) noexcept;

/// x = (A^T A + delta^2 I)^-1 A^T b for the N x 3 matrix A given by rows (damped
/// pseudo-inverse, eq. 6), by Cholesky of the 3 x 3 normal matrix.
Vec3 damped_least_squares(Span<const Vec3> rows, Span<const double> rhs, double damping) noexcept;

/// Solve (A + reg I) x = b for symmetric positive semi-definite A (upper triangle), reg > 0.
Vec3 _solve_spd3(double a00, double a01, double a02, double a11, double a12, double a22,
                 double b0, double b1, double b2, double reg) noexcept;

/// Eq. (16): xi_ref = (I - G_(d)^+ G) xi_init, with the damped pseudo-inverse of G.
Vec3 project_to_null_space(Span<const Vec3> constraint_rows, const Vec3& twist,
                           double damping) noexcept;

/// Drive rates phi_dot [rad/s] of eq. (5): (f(beta_i) xi_dot + d beta_dot_i) / r_w, written to
/// out[0 .. n) for n = min of the input sizes (out must hold n).
void drive_rates(Span<const Point> hips, double steer_offset, double wheel_radius,
                 Span<const double> steer_angles, Span<const double> steer_rates,
                 const Vec3& twist, Span<double> out) noexcept;

/// Base twist from measured joints (eq. 6): F_(d)^+(beta) (r_w phi_dot - d beta_dot).
Vec3 odometry(Span<const Point> hips, double steer_offset, double wheel_radius,
              Span<const double> steer_angles, Span<const double> steer_rates,
              Span<const double> drive_rates, double damping = 1e-3) noexcept;

/// Eq. (6) given the rows f_i of F (wheel_rows): F_(d)^+ (r_w phi_dot - d beta_dot).
Vec3 odometry_from_rows(Span<const Vec3> rolling_rows, Span<const double> steer_rates,
                        Span<const double> drive_rates, double steer_offset, double wheel_radius,
                        double damping) noexcept;


/// (F rows, G rows) of eqs. (1), (2) for every wheel, sharing each wheel's cos and sin; written
/// to f_rows[0 .. n), g_rows[0 .. n), n = min(model's hips, steer_angles).
void wheel_rows(const RobotModel& model, Span<const double> steer_angles, Span<Vec3> f_rows,
                Span<Vec3> g_rows) noexcept;

/// Drive rates of eq. (5) from the rows f_i of F: (f_i xi_dot + d beta_dot_i) / r_w.
void drive_rates_from_rows(Span<const Vec3> rolling_rows, Span<const double> steer_rates,
                           const Vec3& twist, double steer_offset, double wheel_radius,
                           Span<double> out) noexcept;

/// The twist controller before projection (eq. 15): xi_ref(k-1) + t_s K_p (xi_dot* - xi_dot),
/// with feed-forward (beyond the paper) xi_ref(k-1) + t_s (xi_ddot* + K_p (xi_dot* - xi_dot)).
Vec3 twist_init(const Vec3& twist_prev, const Vec3& twist_des, const Vec3& twist_measured,
                double gain, double dt, const Vec3* twist_acc_des = nullptr) noexcept;

/// Anti-windup of eq. (15) (beyond the paper): (the twist, whether it was held). Each component
/// may lie beyond xi_dot* by at most D = share max(|v*|, L |theta_dot*|) (D / L for
/// theta_dot): beyond that band it may still move toward xi_dot*, never further out than the
/// band's edge or the last command.
std::pair<Vec3, bool> bound_twist_correction(const Vec3& twist_init, const Vec3& twist_prev,
                                             const Vec3& twist_des, double share,
                                             double length) noexcept;
/// A twist faster than (1 + share) |xi_dot*| scaled down toward it by at least `pull` [m/s] a
/// period below the previous twist's speed (kinematics.pull_to_band).
Vec3 pull_to_band(const Vec3& twist, const Vec3& twist_prev, const Vec3& twist_des, double share,
                  double length, double pull) noexcept;

/// The speed measure max(|v|, L |theta_dot|) [m/s] (kinematics.twist_speed).
double twist_speed(const Vec3& twist, double length) noexcept;

inline constexpr double CREEP_SHARE = 1e-6;  // of the command's speed: a braking base's creep
inline constexpr double STALL_SPEED_MIN = 0.05;  // [m/s] slower commands are not judged
/// Whether a bounded eq. (15) correction counts toward TWIST_STALLED (kinematics.stall_judged).
bool stall_judged(const Vec3& twist_des, double length) noexcept;

}  // namespace kinematics
}  // namespace swmr
