// Plain value types of the core: points, twists, half-planes, and a non-owning view (C++17 has
// no std::span). No type here allocates.
#pragma once

#include <array>
#include <cstddef>

namespace swmr {

/// A point of the base plane (X [m], Y [m]), e.g. ``icr_in_base`` or a hip position.
struct Point {
  double x = 0.0;
  double y = 0.0;
};

/// A twist (x_dot [m/s], y_dot [m/s], theta_dot [rad/s]) or a row of F / G (eqs. 1-3).
using Vec3 = std::array<double, 3>;

/// The half-plane a . P <= b, a = (ax, ay) a unit normal.
struct HalfPlane {
  double ax = 0.0;
  double ay = 0.0;
  double b = 0.0;
};

/// The half-planes of one wheel's wedge (section III-C): 2 on the base plane; 0 to 4 in a
/// gnomonic chart of the projective plane (each of the wedge's two great circles gives 0, 1 or
/// 2, swmr.projective._chart_halfplane). A fixed capacity: building one allocates nothing.
struct Wedge {
  std::array<HalfPlane, 4> halfplanes{};
  int count = 0;
  void push(const HalfPlane& h) noexcept { halfplanes[static_cast<std::size_t>(count++)] = h; }
};

/// What a step was given as a command: none (hold the last one), a malformed or non-finite
/// one (rejected), or three finite floats and their derivative.
enum class Command { none, rejected, given };

/// A contiguous, non-owning view of `size` elements (a minimal std::span).
template <class T>
class Span {
 public:
  constexpr Span() noexcept = default;
  constexpr Span(T* data, std::size_t size) noexcept : data_(data), size_(size) {}
  template <class C>
  constexpr Span(C& c) noexcept : data_(c.data()), size_(c.size()) {}  // NOLINT: implicit on purpose
  constexpr T* data() const noexcept { return data_; }
  constexpr std::size_t size() const noexcept { return size_; }
  constexpr bool empty() const noexcept { return size_ == 0; }
  constexpr T& operator[](std::size_t i) const noexcept { return data_[i]; }
  constexpr T* begin() const noexcept { return data_; }
  constexpr T* end() const noexcept { return data_ + size_; }

 private:
  T* data_ = nullptr;
  std::size_t size_ = 0;
};

}  // namespace swmr
