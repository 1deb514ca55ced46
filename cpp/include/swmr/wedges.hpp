// The ICR-space QP of section III-C: wedges of reachable ICRs and the fallback ladder; mirror
// of src/swmr/wedges.py. Buffers are the caller's (sized once for N wheels: WedgeWorkspace).
#pragma once

#include <array>
#include <optional>
#include <vector>

#include "swmr/qp.hpp"
#include "swmr/status.hpp"
#include "swmr/types.hpp"

namespace swmr {
namespace wedges {

inline constexpr double SHORTCUT_HIP_TOL = 1e-6;  // [m] left to the QP by the shortcut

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

/// Scratch space of the QP ladder for N wheels, allocated once.
struct WedgeWorkspace {
  explicit WedgeWorkspace(std::size_t n)
      : halfplanes(2 * n), scratch(2 * n), beta_lo(n), beta_hi(n), trial(n) {}
  std::vector<HalfPlane> halfplanes;
  std::vector<qp::Violation> scratch;
  std::vector<double> beta_lo, beta_hi, trial;
};

/// Eqs. (13), (14) toward icr if it lies in every wheel's wedge: true, with rates and the sides
/// used written out; false otherwise (then the QP decides).
bool reachable_rates(Point icr, Span<const Point> hips, Span<const double> anchor,
                     Span<const double> rate_lo, Span<const double> rate_hi,
                     Span<const double> sides, const Switchable& switchable, double inv_dt,
                     Span<double> rates_out, Span<double> sides_out) noexcept;

/// The QP over the wedges, each switchable wheel trying both sides: the nearest solution over
/// the side combinations (nullopt if all are empty), the sides used written to sides_out.
/// Wheels with skip[i] (skip may be empty) are left out.
std::optional<Point> best_over_sides(Point icr_ref, Span<const Point> hips,
                                     Span<const double> beta_lo, Span<const double> beta_hi,
                                     Span<const double> sides, const Switchable& switchable,
                                     Span<const bool> skip, int skip_also,
                                     WedgeWorkspace& ws, Span<double> sides_out) noexcept;

/// The result of next_icr (sides, and the rates when the shortcut found them, written out).
struct NextIcr {
  Point icr;
  Status level = status::NONE;
  bool has_rates = false;
};

/// ICR_next: the QP of section III-C with its fallback ladder; never fails. skip (may be
/// empty) marks the wheels left out (unwinding), any_skip whether there is one.
NextIcr next_icr(Point icr_ref, Span<const Point> hips, Span<const double> anchor,
                 Span<const double> rate_lo, Span<const double> rate_hi,
                 Span<const double> sides, const Switchable& switchable, int drop, double dt,
                 Span<const bool> skip, bool any_skip, WedgeWorkspace& ws,
                 Span<double> sides_out, Span<double> rates_out) noexcept;

}  // namespace wedges
}  // namespace swmr
