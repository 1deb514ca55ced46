// The ICR-space QP of section III-C: wedges of reachable ICRs and the fallback ladder; mirror
// of src/swmr/core/wedges.py. Buffers are the caller's (sized once for N wheels: WedgeWorkspace).
#pragma once

#include <array>
#include <optional>
#include <type_traits>
#include <utility>
#include <vector>

#include "swmr/projective.hpp"
#include "swmr/qp.hpp"
#include "swmr/status.hpp"
#include "swmr/types.hpp"

namespace swmr {
namespace wedges {

inline constexpr double SHORTCUT_HIP_TOL = 1e-6;  // [m] left to the QP by the shortcut
// On the projective plane a relaxation up to this [chart units] is taken without dropping a
// wheel or re-synchronising (short periods with a jerk limit: 2 J t_s^3 wide wedges).
inline constexpr double RELAXATION_ACCEPT = 1e-5;

/// The wedge W_i(eps) of ICRs reachable by wheel i with beta in [beta_lo, beta_hi].
std::array<HalfPlane, 2> wedge_halfplanes(Point hip, double beta_lo, double beta_hi,
                                          double side) noexcept;

/// The wheels that may switch side (at most two, in the Python's order).
struct Switchable {
  int index[2] = {0, 0};
  int count = 0;
  bool contains(int i) const noexcept {
    for (int k = 0; k < count; ++k) {
      if (index[k] == i) return true;
    }
    return false;
  }
};

/// Scratch space of the QP ladder for N wheels, allocated once: room for 4 half-planes per
/// wheel (a gnomonic chart's wedge may have up to 4, Wedge).
struct WedgeWorkspace {
  explicit WedgeWorkspace(std::size_t n)
      : halfplanes(4 * n), scratch(4 * n), beta_lo(n), beta_hi(n), trial(n) {}
  std::vector<HalfPlane> halfplanes;
  std::vector<qp::Violation> scratch;
  std::vector<double> beta_lo, beta_hi, trial;
};

/// wedge(i, side): the half-planes of wheel i's wedge on that side. A non-owning reference to
/// a callable (it must outlive the call it is passed to); calling it allocates nothing.
class WedgeFn {
 public:
  template <class F, class = std::enable_if_t<!std::is_same_v<std::decay_t<F>, WedgeFn>>>
  WedgeFn(const F& f) noexcept  // NOLINT: implicit on purpose
      : obj_(&f), call_([](const void* o, int i, double side) noexcept {
          return (*static_cast<const F*>(o))(i, side);
        }) {}
  Wedge operator()(int i, double side) const noexcept { return call_(obj_, i, side); }

 private:
  const void* obj_;
  Wedge (*call_)(const void*, int, double) noexcept;
};

/// Eqs. (13), (14) toward icr if it lies in every wheel's wedge: true, with rates and the sides
/// used written out; false otherwise (then the QP decides).
bool reachable_rates(Point icr, Span<const Point> hips, Span<const double> anchor,
                     Span<const double> rate_lo, Span<const double> rate_hi,
                     Span<const double> sides, const Switchable& switchable, double inv_dt,
                     Span<double> rates_out, Span<double> sides_out) noexcept;

/// The QP over the wedges wedge(i, side), each switchable wheel trying both sides: the nearest
/// solution over the side combinations (nullopt if all are empty), the sides used written to
/// sides_out. Wheels with skip[i] (skip may be empty) and wheel skip_also are left out.
std::optional<Point> best_over_sides(Point icr_ref, std::size_t num_wheels, WedgeFn wedge,
                                     Span<const double> sides, const Switchable& switchable,
                                     Span<const bool> skip, int skip_also,
                                     WedgeWorkspace& ws, Span<double> sides_out) noexcept;

/// What qp_ladder returns besides the sides (written out).
struct QpLadder {
  Point point;                  // ICR_next, in the wedges' plane
  Status level = status::NONE;  // UNCONSTRAINED, PROJECTED, DROPPED_WHEEL or RELAXED
  double relaxation = 0.0;      // how far a RELAXED level relaxed the wedges [plane units]
};

/// Steps 2-4 of next_icr over the wedges wedge(i, side), in whatever plane they are (the base
/// plane, or a gnomonic chart). With relax_first > 0 and no wheel skipped, an empty QP is first
/// relaxed uniformly, and a relaxation up to relax_first taken instead of dropping a wheel.
QpLadder qp_ladder(Point icr_ref, std::size_t num_wheels, WedgeFn wedge,
                   Span<const double> sides, const Switchable& switchable, int drop,
                   Span<const bool> skip, double relax_first, WedgeWorkspace& ws,
                   Span<double> sides_out) noexcept;

/// The minimal uniform relaxation of every wheel's wedge (step 4 of next_icr).
std::pair<Point, double> _relaxed(Point icr_ref, std::size_t num_wheels, WedgeFn wedge,
                                  Span<const double> sides, WedgeWorkspace& ws) noexcept;

/// The result of next_icr (sides, and the rates when the shortcut found them, written out).
struct NextIcr {
  Point icr;
  Status level = status::NONE;
  bool has_rates = false;
  double relaxation = 0.0;  // how far a RELAXED level relaxed the wedges [plane units]
};

/// ICR_next: the QP of section III-C with its fallback ladder; never fails. skip (may be
/// empty) marks the wheels left out (unwinding), any_skip whether there is one.
NextIcr next_icr(Point icr_ref, Span<const Point> hips, Span<const double> anchor,
                 Span<const double> rate_lo, Span<const double> rate_hi,
                 Span<const double> sides, const Switchable& switchable, int drop, double dt,
                 Span<const bool> skip, bool any_skip, WedgeWorkspace& ws,
                 Span<double> sides_out, Span<double> rates_out) noexcept;

/// The NextIcr of next_icr_projective: ICR_next a sphere point (the sides written out).
struct NextIcrProjective {
  projective::Sphere icr;
  Status level = status::NONE;
  double relaxation = 0.0;  // chart units
};

/// ICR_next on the projective plane: the ladder of next_icr (steps 2-4) in the gnomonic chart
/// centred at ICR_curr over projective::wedge_halfplanes, a relaxation up to RELAXATION_ACCEPT
/// taken first; icr_ref and the result are sphere points, sides the sigma_i of
/// projective::side_of_axle. skip as in next_icr.
NextIcrProjective next_icr_projective(const projective::Sphere& icr_ref,
                                      const projective::Chart& chart, Span<const Point> hips,
                                      Span<const double> anchor, Span<const double> rate_lo,
                                      Span<const double> rate_hi, Span<const double> sides,
                                      const Switchable& switchable, int drop, double dt,
                                      double length, Span<const bool> skip,
                                      WedgeWorkspace& ws, Span<double> sides_out) noexcept;

}  // namespace wedges
}  // namespace swmr
