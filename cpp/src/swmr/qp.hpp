// Exact 2-D quadratic program of section III-C: project a point onto a convex polygon given by
// half-planes a . P <= b (unit normals); mirror of src/swmr/core/qp.py. Knows nothing of robots.
#pragma once

#include <array>
#include <optional>
#include <utility>

#include "swmr/types.hpp"

namespace swmr {
namespace qp {

inline constexpr double FEASIBILITY_TOL = 1e-9;  // [m] slack allowed on a . P <= b

/// One violated line of project_onto_polygon: its residual r = a . P_ref - b > tol, its index.
struct Violation {
  double r = 0.0;
  int k = 0;
};

/// Exact Euclidean projection of point onto the intersection of halfplanes; nullopt when it
/// is empty (up to tol). scratch must hold halfplanes.size() entries (the violated lines).
std::optional<Point> project_onto_polygon(Point point, Span<const HalfPlane> halfplanes,
                                          double tol, Span<Violation> scratch) noexcept;

/// Whether lines[0 .. n_lines) alone clip line i (through q, normal a) to nothing, with the
/// arithmetic of project_onto_polygon's clipping loop. Negative indices count from the end,
/// as Python's.
bool _empties(Span<const HalfPlane> halfplanes, const int* lines, int n_lines, int i, double ax,
              double ay, double qx, double qy, double tol) noexcept;

/// The nearest tol-feasible vertex of any two lines, or nullopt (exhaustive, O(M^3)).
std::optional<Point> _nearest_feasible_vertex(Point point, Span<const HalfPlane> halfplanes,
                                              double tol) noexcept;

/// Minimal uniform relaxation: the P minimising s = max_k (a_k . P - b_k), and that s [m]
/// (halfplanes not empty).
std::pair<Point, double> least_violation_point(Point point,
                                               Span<const HalfPlane> halfplanes) noexcept;

/// Best point on the midline of the antiparallel pair (i, j) at their common violation.
std::optional<Point> _midline_candidate(Point point, Span<const HalfPlane> halfplanes, int i,
                                        int j) noexcept;

}  // namespace qp
}  // namespace swmr
