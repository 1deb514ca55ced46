// Mirror of src/swmr/core/qp.py.
#include "swmr/qp.hpp"

#include <cmath>
#include <cstdlib>

#include "swmr/pymath.hpp"

namespace swmr {
namespace qp {
namespace {

using pymath::inf;
using pymath::py_max;
using pymath::py_min;

bool feasible(double x, double y, Span<const HalfPlane> hps, double tol) noexcept {
  for (const HalfPlane& h : hps) {
    if (h.ax * x + h.ay * y - h.b > tol) return false;
  }
  return true;
}

// Python's tuple order on (r, k): r first, then k.
bool greater(const Violation& a, const Violation& b) noexcept {
  if (a.r == b.r) return a.k > b.k;
  return a.r > b.r;
}

// halfplanes[j] with Python's negative indexing (j >= -size).
const HalfPlane& at(Span<const HalfPlane> hps, int j) noexcept {
  return hps[j < 0 ? static_cast<std::size_t>(j + static_cast<int>(hps.size()))
                   : static_cast<std::size_t>(j)];
}

}  // namespace

std::optional<Point> project_onto_polygon(Point point, Span<const HalfPlane> halfplanes,
                                          double tol, Span<Violation> scratch) noexcept {
  const double px = point.x, py = point.y;
  std::size_t nv = 0;
  for (std::size_t k = 0; k < halfplanes.size(); ++k) {
    const HalfPlane& h = halfplanes[k];
    const double r = h.ax * px + h.ay * py - h.b;
    if (r > tol) scratch[nv++] = Violation{r, static_cast<int>(k)};
  }
  if (nv == 0) return Point{px, py};
  if (nv > 2) {
    // The most violated line most likely holds the optimum: try it first (max() keeps the
    // first of equals; the others keep their order).
    std::size_t top = 0;
    for (std::size_t v = 1; v < nv; ++v) {
      if (greater(scratch[v], scratch[top])) top = v;
    }
    if (top != 0) {
      const Violation t = scratch[top];
      for (std::size_t v = top; v > 0; --v) scratch[v] = scratch[v - 1];
      scratch[0] = t;
    }
  }
  std::optional<Point> best;
  double best_d = inf;
  int killers[2] = {0, 0};  // the lines that emptied the last segment
  int n_killers = 0;
  const int m = static_cast<int>(halfplanes.size());
  for (std::size_t v = 0; v < nv; ++v) {
    const double r = scratch[v].r;
    const int i = scratch[v].k;
    const double ax = halfplanes[i].ax, ay = halfplanes[i].ay, bi = halfplanes[i].b;
    const double qx = px - r * ax, qy = py - r * ay;  // the foot point
    if (n_killers > 0 && _empties(halfplanes, killers, n_killers, i, ax, ay, qx, qy, tol)) {
      continue;
    }
    double t_lo = -inf, t_hi = inf;
    int j_lo = -1, j_hi = -1;
    bool broke = false;
    for (int j = 0; j < m; ++j) {
      const double cx = halfplanes[j].ax, cy = halfplanes[j].ay, bj = halfplanes[j].b;
      const double slope = cy * ax - cx * ay;
      const double room = tol - (cx * qx + cy * qy - bj);
      if (slope >= 1e-12) {
        const double t = room / slope;
        if (t < t_hi) {
          t_hi = t;
          j_hi = j;
          if (t_hi < t_lo - 1e-12) {
            killers[0] = j_lo;
            killers[1] = j_hi;
            n_killers = 2;
            broke = true;
            break;
          }
        }
      } else if (slope <= -1e-12) {
        const double t = room / slope;
        if (t > t_lo) {
          t_lo = t;
          j_lo = j;
          if (t_hi < t_lo - 1e-12) {
            killers[0] = j_lo;
            killers[1] = j_hi;
            n_killers = 2;
            broke = true;
            break;
          }
        }
      } else if (room < 0.0 && j != i) {
        killers[0] = j;
        n_killers = 1;
        broke = true;
        break;  // a parallel line cuts all of line i away
      }
    }
    if (broke) continue;
    if (t_lo <= 0.0 && 0.0 <= t_hi) return Point{qx, qy};  // the foot point is feasible
    const int j = t_lo > 0.0 ? j_lo : j_hi;
    const HalfPlane& c = at(halfplanes, j);
    const double cx = c.ax, cy = c.ay, bj = c.b;
    const double det = ax * cy - ay * cx;
    const double vx = (bi * cy - ay * bj) / det;
    const double vy = (ax * bj - bi * cx) / det;
    // KKT: P_ref - v = li a_i + lj a_j with li, lj >= 0.
    const double dx = px - vx, dy = py - vy;
    if ((dx * cy - dy * cx) / det >= -1e-12 && (ax * dy - ay * dx) / det >= -1e-12 &&
        feasible(vx, vy, halfplanes, tol)) {
      return Point{vx, vy};
    }
    const double d = dx * dx + dy * dy;
    if (d < best_d) {
      best = Point{vx, vy};
      best_d = d;
    }
  }
  if (!best) return std::nullopt;  // every violated line's segment is empty, even with tol
  if (feasible(best->x, best->y, halfplanes, tol)) return best;
  // Round-off at a degenerate vertex: decide by exhaustive enumeration.
  return _nearest_feasible_vertex(point, halfplanes, tol);
}

bool _empties(Span<const HalfPlane> halfplanes, const int* lines, int n_lines, int i, double ax,
              double ay, double qx, double qy, double tol) noexcept {
  double t_lo = -inf, t_hi = inf;
  for (int l = 0; l < n_lines; ++l) {
    const int j = lines[l];
    if (j == i) continue;
    const HalfPlane& c = at(halfplanes, j);
    const double slope = c.ay * ax - c.ax * ay;
    const double room = tol - (c.ax * qx + c.ay * qy - c.b);
    if (slope >= 1e-12) {
      const double t = room / slope;
      if (t < t_hi) t_hi = t;
    } else if (slope <= -1e-12) {
      const double t = room / slope;
      if (t > t_lo) t_lo = t;
    } else if (room < 0.0) {
      return true;
    }
  }
  return t_hi < t_lo - 1e-12;
}

std::optional<Point> _nearest_feasible_vertex(Point point, Span<const HalfPlane> halfplanes,
                                              double tol) noexcept {
  const double px = point.x, py = point.y;
  std::optional<Point> best;
  double best_d = inf;
  const std::size_t m = halfplanes.size();
  for (std::size_t i = 0; i < m; ++i) {
    const double ax = halfplanes[i].ax, ay = halfplanes[i].ay, bi = halfplanes[i].b;
    for (std::size_t j = i + 1; j < m; ++j) {
      const double cx = halfplanes[j].ax, cy = halfplanes[j].ay, bj = halfplanes[j].b;
      const double det = ax * cy - ay * cx;
      if (std::fabs(det) < 1e-12) continue;
      const double vx = (bi * cy - ay * bj) / det;
      const double vy = (ax * bj - bi * cx) / det;
      const double d = pymath::py_square(vx - px) + pymath::py_square(vy - py);
      if (d < best_d && feasible(vx, vy, halfplanes, tol)) {
        best = Point{vx, vy};
        best_d = d;
      }
    }
  }
  return best;
}

std::pair<Point, double> least_violation_point(Point point,
                                               Span<const HalfPlane> halfplanes) noexcept {
  const std::size_t m = halfplanes.size();
  auto worst = [&](double x, double y) {
    double s = halfplanes[0].ax * x + halfplanes[0].ay * y - halfplanes[0].b;
    for (std::size_t k = 1; k < m; ++k) {
      s = py_max(s, halfplanes[k].ax * x + halfplanes[k].ay * y - halfplanes[k].b);
    }
    return s;
  };
  Point best = point;
  double best_s = worst(point.x, point.y);
  for (std::size_t i = 0; i < m; ++i) {
    const double a1x = halfplanes[i].ax, a1y = halfplanes[i].ay, b1 = halfplanes[i].b;
    for (std::size_t j = i + 1; j < m; ++j) {
      const double a2x = halfplanes[j].ax, a2y = halfplanes[j].ay, b2 = halfplanes[j].b;
      if (std::fabs(a1x * a2y - a1y * a2x) < 1e-12 && a1x * a2x + a1y * a2y < 0.0) {
        const std::optional<Point> cand =
            _midline_candidate(point, halfplanes, static_cast<int>(i), static_cast<int>(j));
        if (cand) {
          const double s = worst(cand->x, cand->y);
          if (s < best_s - 1e-15) {
            best = *cand;
            best_s = s;
          }
        }
        continue;
      }
      const double c12 = a1x * a2y - a1y * a2x;
      for (std::size_t k = j + 1; k < m; ++k) {
        const double a3x = halfplanes[k].ax, a3y = halfplanes[k].ay, b3 = halfplanes[k].b;
        // KKT: the active normals hold 0 in their convex hull (cross products of one sign).
        const double c23 = a2x * a3y - a2y * a3x;
        const double c31 = a3x * a1y - a3y * a1x;
        if (!((c12 >= -1e-12 && c23 >= -1e-12 && c31 >= -1e-12) ||
              (c12 <= 1e-12 && c23 <= 1e-12 && c31 <= 1e-12))) {
          continue;
        }
        // Solve a_l . P - s = b_l for l = 1, 2, 3 (subtract rows to eliminate s).
        const double ux = a1x - a2x, uy = a1y - a2y, ub = b1 - b2;
        const double wx = a1x - a3x, wy = a1y - a3y, wb = b1 - b3;
        const double det = ux * wy - uy * wx;
        if (std::fabs(det) < 1e-12) continue;
        const double x = (ub * wy - uy * wb) / det;
        const double y = (ux * wb - ub * wx) / det;
        const double s = worst(x, y);
        if (s < best_s - 1e-15) {
          best = Point{x, y};
          best_s = s;
        }
      }
    }
  }
  return {best, best_s};
}

std::optional<Point> _midline_candidate(Point point, Span<const HalfPlane> halfplanes, int i,
                                        int j) noexcept {
  const HalfPlane& hi = at(halfplanes, i);
  const double ax = hi.ax, ay = hi.ay, bi = hi.b;
  const double bj = at(halfplanes, j).b;
  const double s_star = -0.5 * (bi + bj);
  const double r = ax * point.x + ay * point.y - 0.5 * (bi - bj);
  const double p0x = point.x - r * ax, p0y = point.y - r * ay;
  const double ux = -ay, uy = ax;
  double t_lo = -inf, t_hi = inf;
  const int m = static_cast<int>(halfplanes.size());
  for (int k = 0; k < m; ++k) {
    if (k == i || k == j) continue;
    const double cx = halfplanes[k].ax, cy = halfplanes[k].ay, bk = halfplanes[k].b;
    const double slope = cx * ux + cy * uy;
    const double room = s_star + bk - (cx * p0x + cy * p0y);
    if (std::fabs(slope) < 1e-12) {
      if (room < -1e-12) return std::nullopt;
    } else if (slope > 0) {
      t_hi = py_min(t_hi, room / slope);
    } else {
      t_lo = py_max(t_lo, room / slope);
    }
  }
  if (t_lo > t_hi + 1e-12) return std::nullopt;
  const double t = py_min(py_max(0.0, t_lo), t_hi);
  return Point{p0x + t * ux, p0y + t * uy};
}

}  // namespace qp
}  // namespace swmr
