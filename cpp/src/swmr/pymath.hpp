// CPython's float semantics, for a core that is bit-identical to the Python reference.
//
// The Python reference (src/swmr) runs on CPython floats; most operations map one to one on
// IEEE-754 doubles (+ - * / and sqrt are correctly rounded; sin, cos, atan2, tanh, fmod come from
// the same glibc libm). These do not, and are written here after CPython's definitions
// (Objects/floatobject.c, Modules/mathmodule.c; ours, not a copy):
//
//  * py_max / py_min: the builtins keep the *first* of equal arguments and compare with > / <
//    (so max(-0.0, 0.0) is -0.0 and max(nan, 1.0) is nan, max(1.0, nan) is 1.0);
//  * py_round / py_ceil: round() is round-half-even (nearbyint in the default rounding mode),
//    and both return ints in Python, so never -0.0;
//  * py_hypot: math.hypot is CPython's own vector_norm (lossless power-of-two scaling, an exact
//    squaring, compensated summation and one correction step of the square root), not libm's
//    hypot; its squaring step changed in CPython 3.12 (SWMR_CPYTHON_HYPOT selects the variant);
//  * py_remainder: math.remainder is CPython's own m_remainder;
//  * py_atan2: math.atan2 handles infinities and signed zeros itself (m_atan2);
//  * py_square: `x ** 2` is float_pow, which calls libm pow(|x|, 2.0) (not x * x: glibc's pow is
//    not guaranteed correctly rounded), after its own special cases;
//  * py_fmod: math.fmod(x, +-inf) is x for finite x;
//  * py_sum / PySum: sum() of floats, left to right up to CPython 3.11, compensated from 3.12
//    (SWMR_CPYTHON_SUM selects it);
//  * py_pow: `x ** y` is float_pow, with its own special cases before libm pow.
//
// Where CPython raises (math.sin(inf), round(nan), 1e200 ** 2, x / 0.0) these return what IEEE
// arithmetic gives (nan, inf); the step never feeds them such values (its guards reject
// non-finite input first), and tests/test_native.py states that domain.
#pragma once

#include <cfloat>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <initializer_list>
#include <limits>

#ifndef SWMR_CPYTHON_HYPOT
#define SWMR_CPYTHON_HYPOT 312  // 310: CPython 3.10-3.11 squaring; 312: 3.12 and later
#endif
#ifndef SWMR_CPYTHON_SUM
#define SWMR_CPYTHON_SUM 312  // 311: sum() left to right (3.11 and before); 312: compensated
#endif

namespace swmr {
namespace pymath {

inline constexpr double qnan = std::numeric_limits<double>::quiet_NaN();
inline constexpr double inf = std::numeric_limits<double>::infinity();

/// max(a, b) as the builtin: b only if b > a.
inline double py_max(double a, double b) noexcept { return b > a ? b : a; }
/// min(a, b) as the builtin: b only if b < a.
inline double py_min(double a, double b) noexcept { return b < a ? b : a; }
/// abs(x) of a float.
inline double py_abs(double x) noexcept { return std::fabs(x); }

/// round(x) of a float, as a float: half to even (the default rounding mode is assumed). The
/// Python returns an int, which has no signed zero: -0.4 rounds to +0.0 here (+ 0.0 does it).
inline double py_round(double x) noexcept { return std::nearbyint(x) + 0.0; }

/// math.ceil(x) of a float, as a float (an int in Python: no signed zero either).
inline double py_ceil(double x) noexcept { return std::ceil(x) + 0.0; }

/// math.fmod(x, y).
inline double py_fmod(double x, double y) noexcept {
  if (std::isinf(y) && std::isfinite(x)) return x;
  return std::fmod(x, y);
}

/// math.atan2(y, x).
inline double py_atan2(double y, double x) noexcept {
  constexpr double pi = 3.141592653589793;
  if (std::isnan(x) || std::isnan(y)) return qnan;
  if (std::isinf(y)) {
    if (std::isinf(x)) return std::copysign(std::copysign(1.0, x) == 1.0 ? 0.25 * pi : 0.75 * pi, y);
    return std::copysign(0.5 * pi, y);
  }
  if (std::isinf(x) || y == 0.0) {
    return std::copysign(std::copysign(1.0, x) == 1.0 ? 0.0 : pi, y);
  }
  return std::atan2(y, x);
}

/// x ** 2 for a float x (float_pow with an exponent of 2.0).
inline double py_square(double x) noexcept {
  if (std::isnan(x)) return x;
  if (std::isinf(x)) return std::fabs(x);
  if (x == 0.0) return 0.0;
  const double ax = std::fabs(x);
  if (ax == 1.0) return 1.0;
  volatile double two = 2.0;  // a run-time libm pow, as CPython's; never folded into ax * ax
  return std::pow(ax, two);
}

/// x ** k for a float x and an integer exponent k >= 1 (float_pow: libm pow(|x|, k), the sign
/// restored for odd k, after its own special cases).
inline double py_pow_int(double x, int k) noexcept {
  const bool odd = (k & 1) != 0;
  if (std::isnan(x)) return x;
  if (std::isinf(x)) return odd ? x : std::fabs(x);
  if (x == 0.0) return odd ? x : 0.0;
  const bool negate = x < 0.0 && odd;
  const double ax = std::fabs(x);
  if (ax == 1.0) return negate ? -1.0 : 1.0;
  volatile double y = static_cast<double>(k);  // a run-time libm pow, as CPython's
  const double r = std::pow(ax, y);
  return negate ? -r : r;
}

/// math.remainder(x, y): x - n y with n the integer nearest x / y (ties to even).
inline double py_remainder(double x, double y) noexcept {
  if (std::isfinite(x) && std::isfinite(y)) {
    if (y == 0.0) return qnan;
    const double absx = std::fabs(x), absy = std::fabs(y);
    const double m = std::fmod(absx, absy);
    // Compare m with absy - m rather than with 0.5 absy (which may not be representable).
    const double c = absy - m;
    double r;
    if (m < c) {
      r = m;
    } else if (m > c) {
      r = -c;
    } else {
      // absx halfway between two multiples n absy: m for even n, -m for odd n (exact steps).
      r = m - 2.0 * std::fmod(0.5 * (absx - m), absy);
    }
    return std::copysign(1.0, x) * r;
  }
  if (std::isnan(x)) return x;
  if (std::isnan(y)) return y;
  if (std::isinf(x)) return qnan;
  return x;  // y infinite
}

namespace detail {

struct DoubleLength {
  double hi, lo;
};

// Sum a + b = hi + lo exactly, for |a| >= |b|.
inline DoubleLength fast_two_sum(double a, double b) noexcept {
  const double s = a + b;
  const double z = s - a;
  return {s, b - z};
}

// Product x y = hi + lo exactly (fma is exact whatever -ffp-contract says).
inline DoubleLength two_product(double x, double y) noexcept {
  const double p = x * y;
  return {p, std::fma(x, y, -p)};
}

// Veltkamp split of |x| < 1 into two halves of 26 bits: x = hi + lo exactly.
inline DoubleLength split(double x) noexcept {
  const double t = x * 134217729.0;  // 2**27 + 1
  const double hi = t - (t - x);
  return {hi, x - hi};
}

// frexp(m, &e)'s exponent for m > 0 finite, read from the bits for normal m (no libm call).
inline int frexp_exponent(double m) noexcept {
  std::uint64_t bits;
  std::memcpy(&bits, &m, sizeof bits);
  const int field = static_cast<int>((bits >> 52) & 0x7ff);
  if (field == 0) {  // subnormal
    int e = 0;
    std::frexp(m, &e);
    return e;
  }
  return field - 1022;
}

// ldexp(1.0, k) exactly, built from the bits when 2**k is a normal double.
inline double pow2(int k) noexcept {
  if (k < -1022 || k > 1023) return std::ldexp(1.0, k);
  const std::uint64_t bits = static_cast<std::uint64_t>(k + 1023) << 52;
  double out;
  std::memcpy(&out, &bits, sizeof out);
  return out;
}

// Norm of (a, b), a, b >= 0 finite, m = max(a, b) > 0: CPython's vector_norm for n = 2.
inline double norm2(double a, double b, double m) noexcept {
  const int max_e = frexp_exponent(m);
#if SWMR_CPYTHON_HYPOT >= 312
  if (max_e < -1023) {  // subnormal: 2**-max_e would overflow; rescale to normals first
    return DBL_MIN * norm2(a / DBL_MIN, b / DBL_MIN, m / DBL_MIN);
  }
  const double scale = pow2(-max_e);
  double csum = 1.0, frac1 = 0.0, frac2 = 0.0;
  for (double x : {a, b}) {
    x *= scale;
    const DoubleLength pr = two_product(x, x);
    const DoubleLength sm = fast_two_sum(csum, pr.hi);
    csum = sm.hi;
    frac1 += pr.lo;
    frac2 += sm.lo;
  }
  double h = std::sqrt(csum - 1.0 + (frac1 + frac2));
  const DoubleLength pr = two_product(-h, h);
  const DoubleLength sm = fast_two_sum(csum, pr.hi);
  csum = sm.hi;
  frac1 += pr.lo;
  frac2 += sm.lo;
  const double x = csum - 1.0 + (frac1 + frac2);
  h += x / (2.0 * h);
  return h / scale;
#else
  double csum = 1.0, frac1 = 0.0, frac2 = 0.0, frac3 = 0.0;
  if (max_e < -1023) {  // subnormal: divide by the maximum instead of scaling
    for (double x : {a, b}) {
      x /= m;
      x = x * x;
      const double old = csum;
      csum += x;
      frac1 += (old - csum) + x;
    }
    return m * std::sqrt(csum - 1.0 + frac1);
  }
  const double scale = pow2(-max_e);
  // Neumaier-style accumulation of x**2 = hi**2 + 2 hi lo + lo**2, with 1.0 kept in csum so
  // that |csum| >= every addend.
  auto add = [&csum](double x, double& frac) {
    const double old = csum;
    csum += x;
    frac += (old - csum) + x;
  };
  for (double x : {a, b}) {
    const DoubleLength s = split(x * scale);
    add(s.hi * s.hi, frac1);
    add(2.0 * s.hi * s.lo, frac2);
    frac3 += s.lo * s.lo;
  }
  const double h = std::sqrt(csum - 1.0 + (frac1 + frac2 + frac3));
  const DoubleLength s = split(h);
  add(-s.hi * s.hi, frac1);
  add(-2.0 * s.hi * s.lo, frac2);
  add(-s.lo * s.lo, frac3);
  const double x = csum - 1.0 + (frac1 + frac2 + frac3);
  return (h + x / (2.0 * h)) / scale;
#endif
}

}  // namespace detail

/// sum() of floats, one value at a time (for values computed on the fly, with no buffer):
/// 0 + v0 (the int start), then left to right (CPython <= 3.11) or with Neumaier's
/// compensation, added once at the end when nonzero and finite (3.12 and later).
class PySum {
 public:
  void add(double x) noexcept {
    if (n_++ == 0) {
      f_ = 0.0 + x;
      return;
    }
#if SWMR_CPYTHON_SUM >= 312
    const double t = f_ + x;
    if (std::fabs(f_) >= std::fabs(x)) {
      c_ += (f_ - t) + x;
    } else {
      c_ += (x - t) + f_;
    }
    f_ = t;
#else
    f_ += x;
#endif
  }
  /// The sum so far (0.0 for no values: the Python's int 0).
  double value() const noexcept {
    if (n_ == 0) return 0.0;
#if SWMR_CPYTHON_SUM >= 312
    if (c_ != 0.0 && std::isfinite(c_)) return f_ + c_;
#endif
    return f_;
  }

 private:
  double f_ = 0.0, c_ = 0.0;
  std::size_t n_ = 0;
};

/// sum(values) of floats (PySum over an array).
inline double py_sum(const double* values, std::size_t n) noexcept {
  PySum s;
  for (std::size_t i = 0; i < n; ++i) s.add(values[i]);
  return s.value();
}

/// x ** y for floats (float_pow: its own special cases, then libm pow). A negative x with a
/// non-integer y, complex in Python, gives nan; 0.0 ** negative (ZeroDivisionError) gives inf.
inline double py_pow(double x, double y) noexcept {
  if (y == 0.0) return 1.0;
  if (std::isnan(x)) return x;
  if (std::isnan(y)) return x == 1.0 ? 1.0 : y;
  if (std::isinf(y)) {
    const double ax = std::fabs(x);
    if (ax == 1.0) return 1.0;
    return (y > 0.0) == (ax > 1.0) ? std::fabs(y) : 0.0;
  }
  const bool odd = std::fmod(std::fabs(y), 2.0) == 1.0;
  if (std::isinf(x)) {
    if (y > 0.0) return odd ? x : std::fabs(x);
    return odd ? std::copysign(0.0, x) : 0.0;
  }
  if (x == 0.0) {
    if (y < 0.0) return inf;
    return odd ? x : 0.0;
  }
  bool negate = false;
  if (x < 0.0) {
    if (y != std::floor(y)) return qnan;
    x = -x;
    negate = odd;
  }
  if (x == 1.0) return negate ? -1.0 : 1.0;
  volatile double yy = y;  // a run-time libm pow, as CPython's
  const double r = std::pow(x, yy);
  return negate ? -r : r;
}

/// math.hypot(x, y).
inline double py_hypot(double x, double y) noexcept {
  const double a = std::fabs(x), b = std::fabs(y);
  double m = 0.0;
  if (a > m) m = a;
  if (b > m) m = b;
  if (std::isinf(m)) return m;
  if (std::isnan(a) || std::isnan(b)) return qnan;
  if (m == 0.0) return m;
  return detail::norm2(a, b, m);
}

}  // namespace pymath
}  // namespace swmr
