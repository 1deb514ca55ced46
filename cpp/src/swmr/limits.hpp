// Joint limits beyond the paper: steer jerk, steer range, drive rate and acceleration; mirror
// of src/swmr/core/limits.py. Each narrows a wheel's steer-rate interval (eq. 12) or scales the
// base twist uniformly. The limit components (swmr/model.hpp: Limit, SteerJerk, SteerRange,
// DriveLimits, Grip; SteerRateCap in limits.cpp) yield steer pieces (SteerLimit) with the
// Python classes' names, fields and methods (interval, braking), built once per Controller.
#pragma once

#include <array>
#include <cmath>
#include <cstddef>
#include <limits>
#include <optional>
#include <memory>
#include <utility>
#include <vector>

#include "swmr/braking.hpp"
#include "swmr/model.hpp"
#include "swmr/pymath.hpp"
#include "swmr/types.hpp"

namespace swmr {
namespace limits {

inline constexpr int BISECT_ITERS = 48;          // interval / 2^48
inline constexpr double SLACK = 1e-12;           // relative round-off accepted on a bound
inline constexpr int MAX_BRAKE_STEPS = 100000;   // a guard only

/// Reachable steer-rate interval of one wheel (eq. 12) [rad/s].
std::pair<double, double> eq12_rate_interval(double prev_rate, double rate_max, double accel_max,
                                             double dt) noexcept;

/// Sum over k >= 1 of max(a - k j, 0) for a positive acceleration ramped down by j per sample.
double _rise_after(double accel, double jerk_step) noexcept;

/// Largest x in [lo, hi] with fn(x) <= bound, for fn non-decreasing (48 bisections); a value
/// below lo if even lo is infeasible (beyond the relative slack SLACK).
template <class Fn>
double _bisect_last(Fn&& fn, double bound, double lo, double hi) noexcept {
  const double f_lo = fn(lo);
  if (f_lo > bound) {
    return f_lo <= bound + SLACK * (1.0 + std::fabs(bound)) ? lo : lo - 1.0;
  }
  return braking::largest_true([&](double x) { return fn(x) <= bound; }, lo, hi, BISECT_ITERS);
}

/// Steer-rate interval respecting a jerk limit, viable for the rate limit; lo > hi: none.
/// plan_jerk (nullptr: J): the jerk at which the ramp-down before v_max is planned.
std::pair<double, double> jerk_rate_interval(double prev_rate, double prev_accel, double rate_max,
                                             double accel_max, double jerk_max, double dt,
                                             const double* plan_jerk = nullptr) noexcept;

/// Angle still travelled [rad] after a command rate > 0 when braking as hard as the limits
/// allow, until the rate is <= 0. Zero for rate <= 0.
double braking_travel(double rate, double accel, double accel_max, double jerk_max,
                      double dt) noexcept;

/// Narrow the steer-rate interval [lo, hi] so the steer angle stays within
/// [angle_min, angle_max] now and while braking afterwards; lo > hi: none is viable.
std::pair<double, double> range_rate_interval(double angle, double prev_rate, double lo, double hi,
                                              double angle_min, double angle_max,
                                              double accel_max, double jerk_max,
                                              double dt) noexcept;

/// The s nearest to 1 with every s free_i + coupled_i within the drive-rate limit and within
/// accel_max t_s of prev_i: in [0, 1], or with `brake` on the whole line (> 1 or < 0: braking
/// wheels); nullopt if none (sizes: the shortest decides).
std::optional<double> drive_scale(Span<const double> free, Span<const double> coupled,
                                  Span<const double> prev, double rate_max, double accel_max,
                                  double dt, bool brake = false) noexcept;


inline constexpr double CLAMP_REPORT_TOL = 1e-9;         // [rad/s]
inline constexpr double ROUNDOFF_EMPTY = 1e-12;          // relative
inline constexpr double DRIVE_CLAMP_REPORT_TOL = 1e-12;  // relative

/// The steer-rate and steer-acceleration limits (eq. 12, always enforced).
struct RateAccelLimit final : SteerLimit {
  RateAccelLimit(double rate_max, double accel_max, double dt) noexcept
      : rate_max(rate_max), accel_max(accel_max), dt(dt) {}
  double rate_max, accel_max, dt;
  std::pair<double, double> interval(double anchor, double prev_rate, double prev_accel,
                                     double lo, double hi) const noexcept override;
  Braking braking(double anchor, double prev_rate, double prev_accel, double lo,
                  double hi) const noexcept override;
};

/// The steer-jerk limit, viable for the rate limit (jerk_rate_interval); braking: the jerk
/// limit alone where the jerk interval misses [lo, hi] (see limits.py).
struct JerkLimit final : SteerLimit {
  JerkLimit(double rate_max, double accel_max, double jerk_max, double dt,
            std::optional<double> plan_jerk) noexcept
      : rate_max(rate_max), accel_max(accel_max), jerk_max(jerk_max), dt(dt),
        plan_jerk(plan_jerk) {}
  double rate_max, accel_max, jerk_max, dt;
  std::optional<double> plan_jerk;  // the jerk the ramp-down before v_max is planned at
  std::pair<double, double> interval(double anchor, double prev_rate, double prev_accel,
                                     double lo, double hi) const noexcept override;
  Braking braking(double anchor, double prev_rate, double prev_accel, double lo,
                  double hi) const noexcept override;
};

/// The steer stops, kept now and while braking (range_rate_interval); braking: beyond a stop,
/// the time-optimal approach back to it (braking::approach_rate).
struct RangeLimit final : SteerLimit {
  RangeLimit(double angle_min, double angle_max, double rate_max, double accel_max,
             double jerk_max, double dt) noexcept
      : angle_min(angle_min), angle_max(angle_max), rate_max(rate_max), accel_max(accel_max),
        jerk_max(jerk_max), dt(dt) {}
  double angle_min, angle_max, rate_max, accel_max, jerk_max, dt;
  std::pair<double, double> interval(double anchor, double prev_rate, double prev_accel,
                                     double lo, double hi) const noexcept override;
  Braking braking(double anchor, double prev_rate, double prev_accel, double lo,
                  double hi) const noexcept override;
  bool uses_anchor() const noexcept override { return true; }
};

/// The enforced steer pieces in intersection order, eq. (12) first (owned; built once, at a
/// Controller's construction, so the step allocates nothing).
struct SteerLimits {
  std::vector<std::unique_ptr<const SteerLimit>> items;
  void push(std::unique_ptr<const SteerLimit> limit) { items.push_back(std::move(limit)); }
  std::size_t size() const noexcept { return items.size(); }
  const SteerLimit& operator[](std::size_t k) const noexcept { return *items[k]; }
};

/// The steer pieces of these values, eq. (12) first, then a finite jerk_max (ramp-down
/// planned at plan_jerk, nullptr: J), then finite stops (limits.steer_limits_of).
SteerLimits steer_limits_of(double rate_max, double accel_max, double dt,
                            double jerk_max = pymath::inf, double angle_min = -pymath::inf,
                            double angle_max = pymath::inf,
                            const double* plan_jerk = nullptr);

/// The limits the step enforces (limits.EnforcedLimits): the steer pieces (eq. 12 first) and
/// what the components say of jerk, stops, drives and grip.
struct EnforcedLimits {
  SteerLimits steer;
  double steer_jerk_max;  // the enforced steer-jerk limit J (inf: none): braking plans with it
  std::optional<std::pair<double, double>> stops;  // the enforced finite steer stops [rad]
  bool drive_limited;      // drive rate/acceleration limits enforced and finite
  double drive_accel_max;  // the enforced drive acceleration limit [rad/s^2] (inf: none)
  double stop_decel;       // a zero command's drive deceleration [rad/s^2]; 0: eq. (15)'s decay
  double contact_accel_max;  // the enforced sideways contact acceleration [m/s^2] (inf: none)
  bool steer_narrowed() const noexcept { return steer.size() > 1; }  // eq. (12) narrowed
};

/// What `limits` (ControllerParams::limits) enforce on `model` at period dt
/// (limits.enforced_limits); allocates the steer pieces.
EnforcedLimits enforced_limits(const RobotModel& model, double dt,
                               const std::vector<std::shared_ptr<const Limit>>& limits);

/// The steer-rate command of a wheel left without a viable command, and whether a limit left
/// it none at all (.second: a steer stop; the wheel is steered back inside).
std::pair<double, bool> braking_rate(const SteerLimits& limits, double anchor, double prev_rate,
                                     double prev_accel) noexcept;

/// What steer_rate_bounds reports besides the intervals.
struct SteerRateBoundsReport {
  bool dead_end = false;     // some wheel had no viable command: it brakes (braking_rate)
  bool beyond_stop = false;  // ... because of a steer stop: it is steered back inside
};

/// Each wheel's steer-rate interval: the intervals of limits intersected in order (a limit is
/// asked only while the interval is not empty); writes rate_lo, rate_hi and the anchor used
/// (fallback_anchor empty: none). A wheel without a viable command gets braking_rate's single
/// rate. prev_accels may be empty (zeros). accept_roundoff: an interval empty by round-off
/// only is the single rate lo, if the limits not asked admit it.
SteerRateBoundsReport steer_rate_bounds(Span<const double> anchor, Span<const double> prev_rates,
                                        Span<const double> prev_accels, const SteerLimits& limits,
                                        Span<const double> fallback_anchor, bool accept_roundoff,
                                        Span<double> rate_lo, Span<double> rate_hi,
                                        Span<double> anchor_used) noexcept;

/// What clamp_steer_rates reports.
struct ClampReport {
  bool clamped = false;  // some rate was beyond its interval by more than round-off
  bool limited = false;  // ... and within eq. (12): a jerk or range limit made the difference
};

/// Clamp each steer rate to its interval, last (in place); an invalid rate (ICR on the hip)
/// becomes the admissible rate nearest 0. With braking a rate beyond its interval
/// takes braking::approach_rate instead of the edge; with fixed_aim too, every rate does.
ClampReport clamp_steer_rates(Span<double> rates, Span<const bool> valid,
                              Span<const double> rate_lo, Span<const double> rate_hi,
                              Span<const double> prev_rates, double rate_max, double accel_max,
                              double dt, bool narrowed, bool braking = false,
                              bool fixed_aim = false,
                              double jerk_max = std::numeric_limits<double>::infinity()) noexcept;

/// Wheels that must unwind to follow ICR*: has_target[i] and target[i] (the flipped angle);
/// returns how many.
int unwinding_targets(Span<const Point> hips, Span<const double> anchor, Point icr_desired,
                      double angle_min, double angle_max, Span<bool> has_target,
                      Span<double> target) noexcept;

/// unwinding_targets from eq. (13)'s angle toward ICR* of each wheel (angle_valid[i] false:
/// None, the ICR on its hip); returns how many.
int unwinding_from_angles(Span<const double> angles, Span<const bool> angle_valid,
                          Span<const double> anchor, double angle_min, double angle_max,
                          Span<bool> has_target, Span<double> target) noexcept;

inline constexpr double STOP_DECEL_DEFAULT = 9.81;  // [m/s^2] at the contact, no drive_accel_max
inline constexpr double STOP_SPEED = 1e-3;  // [m/s] eq. (15)'s guarded decay stops below this
inline constexpr double STOP_MARGIN = 1.0 - 1e-6;  // a stop brakes at this share of the limit

/// The drive deceleration [rad/s^2] a zero command brakes at with the drive limits enforced.
double stop_deceleration(const RobotModel& model) noexcept;
/// phi_dot_i - d beta_dot_i / r_w into out (min of the sizes; limits.rolling_rates); returns
/// how many were written.
std::size_t rolling_rates(Span<const double> drive_rates, Span<const double> steer_rates,
                          double steer_offset, double wheel_radius, Span<double> out) noexcept;
/// The twist scaled down uniformly so that no wheel's rolling rate exceeds cap (drive_rates
/// and twist in place; free: an N-sized scratch buffer); whether it scaled.
bool cap_rolling_rates(Span<double> drive_rates, Span<const double> steer_rates, Vec3& twist,
                       double cap, double steer_offset, double wheel_radius,
                       Span<double> free) noexcept;
/// The largest rolling rate [rad/s] a zero command allows this period (limits.stop_rate_cap).
double stop_rate_cap(Span<const double> prev_rolling_rates, double decel, double decay, double dt,
                     double wheel_radius) noexcept;
/// A zero command's twist with the drive limits enforced (limits.braking_twist).
Vec3 braking_twist(const Vec3& twist_prev, Span<const double> prev_rolling_rates, double decel,
                   double dt, double creep = 0.0, double length = 1.0) noexcept;

/// What limit_drive_rates reports (the twist and drives are written in place).
struct DriveReport {
  bool scaled = false;
  bool clamped = false;
};

/// A uniform twist scale for the drive limits, given eq. (5)'s drive commands drive_rates
/// (in place) and twist (in place). prev_drive_rates holds N values (the caller passes zeros
/// where the Python has none). coupled and free are N-sized scratch buffers; `brake`: the
/// wheels are concurrent, the twist may brake at accel_max (drive_scale).
DriveReport limit_drive_rates(Span<double> drive_rates, Span<const double> steer_rates,
                              Vec3& twist, Span<const double> prev_drive_rates,
                              double steer_offset, double wheel_radius, double rate_max,
                              double accel_max, double dt, Span<double> coupled,
                              Span<double> free, bool brake = false) noexcept;

}  // namespace limits
}  // namespace swmr
