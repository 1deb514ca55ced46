// Mirror of src/swmr/core/wedges.py.
#include "swmr/wedges.hpp"

#include <cmath>

#include "swmr/geometry.hpp"
#include "swmr/icr.hpp"
#include "swmr/pymath.hpp"

namespace swmr {
namespace wedges {

std::array<HalfPlane, 2> wedge_halfplanes(Point hip, double beta_lo, double beta_hi,
                                          double side) noexcept {
  const double hx = hip.x, hy = hip.y;
  const double chi = std::cos(beta_hi), shi = std::sin(beta_hi);
  const double clo = std::cos(beta_lo), slo = std::sin(beta_lo);
  // -eps t_hi . P <= -eps t_hi . h ;  eps t_lo . P <= eps t_lo . h
  return {HalfPlane{-side * chi, -side * shi, -side * (chi * hx + shi * hy)},
          HalfPlane{side * clo, side * slo, side * (clo * hx + slo * hy)}};
}

bool reachable_rates(Point icr, Span<const Point> hips, Span<const double> anchor,
                     Span<const double> rate_lo, Span<const double> rate_hi,
                     Span<const double> sides, const Switchable& switchable, double inv_dt,
                     Span<double> rates_out, Span<double> sides_out) noexcept {
  if (!std::isfinite(icr.x + icr.y)) return false;  // the QP path handles the rest
  const std::size_t n = hips.size();
  for (std::size_t i = 0; i < n; ++i) sides_out[i] = sides[i];
  for (std::size_t i = 0; i < n; ++i) {
    const std::optional<double> beta = icr::steer_angle_to_icr(hips[i], icr, SHORTCUT_HIP_TOL);
    if (!beta) return false;
    const double delta = *beta - anchor[i];
    const double turns = geometry::pi_turns(delta);
    const double r = geometry::reduce_mod_pi(delta, turns) * inv_dt;
    if (!(rate_lo[i] <= r && r <= rate_hi[i])) return false;
    const bool odd = std::fmod(std::fabs(turns), 2.0) == 1.0;
    if (odd == (sides[i] > 0.0)) {  // odd turns: the negative ray (eps = -1)
      if (!switchable.contains(static_cast<int>(i))) return false;
      sides_out[i] = -sides[i];
    }
    rates_out[i] = r;
  }
  return true;
}

std::optional<Point> best_over_sides(Point icr_ref, std::size_t num_wheels, WedgeFn wedge,
                                     Span<const double> sides, const Switchable& switchable,
                                     Span<const bool> skip, int skip_also,
                                     WedgeWorkspace& ws, Span<double> sides_out) noexcept {
  const std::size_t n = num_wheels;
  HalfPlane* hps = ws.halfplanes.data();
  const Span<qp::Violation> scratch(ws.scratch.data(), ws.scratch.size());
  std::size_t nb = 0;
  auto append = [&hps](std::size_t m, const Wedge& w) {
    for (int k = 0; k < w.count; ++k) hps[m++] = w.halfplanes[static_cast<std::size_t>(k)];
    return m;
  };
  for (std::size_t i = 0; i < n; ++i) {
    const int ii = static_cast<int>(i);
    const bool skipped = (!skip.empty() && skip[i]) || ii == skip_also;
    if (!skipped && !switchable.contains(ii)) nb = append(nb, wedge(ii, sides[i]));
  }
  for (std::size_t i = 0; i < n; ++i) sides_out[i] = sides[i];
  if (switchable.count == 0) {
    return qp::project_onto_polygon(icr_ref, Span<const HalfPlane>(hps, nb),
                                    qp::FEASIBILITY_TOL, scratch);
  }
  // Each switchable wheel's two wedges, built once (not once per combination).
  Wedge wedges[2][2];  // [k][0]: side sides[i], [k][1]: -sides[i]
  for (int k = 0; k < switchable.count; ++k) {
    const int i = switchable.index[k];
    wedges[k][0] = wedge(i, sides[static_cast<std::size_t>(i)]);
    wedges[k][1] = wedge(i, -sides[static_cast<std::size_t>(i)]);
  }
  std::optional<Point> best;
  double best_d = pymath::inf;
  const int k_n = switchable.count;
  double* trial = ws.trial.data();
  for (int combo = 0; combo < (1 << k_n); ++combo) {  // itertools.product((1.0, -1.0), ...)
    std::size_t m = nb;
    for (std::size_t i = 0; i < n; ++i) trial[i] = sides[i];
    for (int k = 0; k < k_n; ++k) {
      const bool flip = ((combo >> (k_n - 1 - k)) & 1) != 0;
      const double sgn = flip ? -1.0 : 1.0;
      const std::size_t i = static_cast<std::size_t>(switchable.index[k]);
      trial[i] = sides[i] * sgn;
      m = append(m, wedges[k][flip ? 1 : 0]);
    }
    const std::optional<Point> p = qp::project_onto_polygon(
        icr_ref, Span<const HalfPlane>(hps, m), qp::FEASIBILITY_TOL, scratch);
    if (p) {
      const double d = pymath::py_square(p->x - icr_ref.x) + pymath::py_square(p->y - icr_ref.y);
      if (d < best_d) {
        best = p;
        best_d = d;
        for (std::size_t i = 0; i < n; ++i) sides_out[i] = trial[i];
        if (d == 0.0) break;  // ICR_ref itself is feasible: no combination can do better
      }
    }
  }
  return best;
}

std::pair<Point, double> _relaxed(Point icr_ref, std::size_t num_wheels, WedgeFn wedge,
                                  Span<const double> sides, WedgeWorkspace& ws) noexcept {
  HalfPlane* hps = ws.halfplanes.data();
  std::size_t m = 0;
  for (std::size_t i = 0; i < num_wheels; ++i) {
    const Wedge w = wedge(static_cast<int>(i), sides[i]);
    for (int k = 0; k < w.count; ++k) hps[m++] = w.halfplanes[static_cast<std::size_t>(k)];
  }
  return qp::least_violation_point(icr_ref, Span<const HalfPlane>(hps, m));
}

QpLadder qp_ladder(Point icr_ref, std::size_t num_wheels, WedgeFn wedge,
                   Span<const double> sides, const Switchable& switchable, int drop,
                   Span<const bool> skip, double relax_first, WedgeWorkspace& ws,
                   Span<double> sides_out) noexcept {
  const std::size_t n = num_wheels;
  std::optional<Point> p =
      best_over_sides(icr_ref, n, wedge, sides, switchable, skip, -1, ws, sides_out);
  if (p) {
    const bool unconstrained = p->x == icr_ref.x && p->y == icr_ref.y;
    return {*p, unconstrained ? status::UNCONSTRAINED : status::PROJECTED, 0.0};
  }
  bool skipping = false;  // the Python's `not skip`
  for (std::size_t i = 0; i < skip.size(); ++i) skipping = skipping || skip[i];
  // The relaxation is the same whenever it is computed: computed once.
  std::optional<std::pair<Point, double>> relaxed;
  if (relax_first > 0.0 && !skipping) {
    relaxed = _relaxed(icr_ref, n, wedge, sides, ws);
    if (relaxed->second <= relax_first) {
      for (std::size_t i = 0; i < n; ++i) sides_out[i] = sides[i];
      return {relaxed->first, status::RELAXED, relaxed->second};
    }
  }
  Switchable rest;
  for (int k = 0; k < switchable.count; ++k) {
    if (switchable.index[k] != drop) rest.index[rest.count++] = switchable.index[k];
  }
  p = best_over_sides(icr_ref, n, wedge, sides, rest, skip, drop, ws, sides_out);
  if (p) return {*p, status::DROPPED_WHEEL, 0.0};
  if (!relaxed) relaxed = _relaxed(icr_ref, n, wedge, sides, ws);
  for (std::size_t i = 0; i < n; ++i) sides_out[i] = sides[i];
  return {relaxed->first, status::RELAXED, relaxed->second};
}

NextIcr next_icr(Point icr_ref, Span<const Point> hips, Span<const double> anchor,
                 Span<const double> rate_lo, Span<const double> rate_hi,
                 Span<const double> sides, const Switchable& switchable, int drop, double dt,
                 Span<const bool> skip, bool any_skip, WedgeWorkspace& ws,
                 Span<double> sides_out, Span<double> rates_out) noexcept {
  const std::size_t n = hips.size();
  if (!any_skip) {
    if (reachable_rates(icr_ref, hips, anchor, rate_lo, rate_hi, sides, switchable, 1.0 / dt,
                        rates_out, sides_out)) {
      return {icr_ref, status::UNCONSTRAINED, true, 0.0};
    }
  }
  for (std::size_t i = 0; i < n; ++i) {
    ws.beta_lo[i] = anchor[i] + dt * rate_lo[i];
    ws.beta_hi[i] = anchor[i] + dt * rate_hi[i];
  }
  const double* blo = ws.beta_lo.data();
  const double* bhi = ws.beta_hi.data();
  const auto wedge = [&](int i, double side) noexcept {
    const std::size_t k = static_cast<std::size_t>(i);
    const auto w = wedge_halfplanes(hips[k], blo[k], bhi[k], side);
    Wedge out;
    out.push(w[0]);
    out.push(w[1]);
    return out;
  };
  const Span<const bool> no_skip = any_skip ? skip : Span<const bool>();
  const QpLadder r = qp_ladder(icr_ref, n, wedge, sides, switchable, drop, no_skip, 0.0, ws,
                               sides_out);
  return {r.point, r.level, false, r.relaxation};
}

NextIcrProjective next_icr_projective(const projective::Sphere& icr_ref,
                                      const projective::Chart& chart, Span<const Point> hips,
                                      Span<const double> anchor, Span<const double> rate_lo,
                                      Span<const double> rate_hi, Span<const double> sides,
                                      const Switchable& switchable, int drop, double dt,
                                      double length, Span<const bool> skip,
                                      WedgeWorkspace& ws, Span<double> sides_out) noexcept {
  const std::size_t n = hips.size();
  for (std::size_t i = 0; i < n; ++i) {
    ws.beta_lo[i] = anchor[i] + dt * rate_lo[i];
    ws.beta_hi[i] = anchor[i] + dt * rate_hi[i];
  }
  const double* blo = ws.beta_lo.data();
  const double* bhi = ws.beta_hi.data();
  const auto wedge = [&](int i, double side) noexcept {
    const std::size_t k = static_cast<std::size_t>(i);
    return projective::wedge_halfplanes(chart, hips[k], blo[k], bhi[k], side, length);
  };
  const Point ref = projective::chart_coords(chart, icr_ref);
  const QpLadder r = qp_ladder(ref, n, wedge, sides, switchable, drop, skip, RELAXATION_ACCEPT,
                               ws, sides_out);
  const projective::Sphere icr =
      r.level == status::UNCONSTRAINED ? icr_ref : projective::chart_point(chart, r.point);
  return {icr, r.level, r.relaxation};
}

}  // namespace wedges
}  // namespace swmr
