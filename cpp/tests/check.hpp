// A minimal test harness for the C++ tests (plain executables run by ctest).
#pragma once

#include <cmath>
#include <cstdio>
#include <cstring>

namespace swmr_test {

inline int& failures() {
  static int n = 0;
  return n;
}

// Bitwise equality of doubles (so -0.0 != 0.0 and nan == nan of the same payload).
inline bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

}  // namespace swmr_test

#define CHECK(cond)                                                             \
  do {                                                                          \
    if (!(cond)) {                                                              \
      std::fprintf(stderr, "%s:%d: CHECK failed: %s\n", __FILE__, __LINE__, #cond); \
      ++swmr_test::failures();                                                  \
    }                                                                           \
  } while (0)

#define CHECK_BITS(a, b)                                                              \
  do {                                                                                \
    const double a_ = (a), b_ = (b);                                                  \
    if (!swmr_test::same_bits(a_, b_)) {                                              \
      std::fprintf(stderr, "%s:%d: %s = %.17g, expected %.17g (%s)\n", __FILE__, __LINE__, \
                   #a, a_, b_, #b);                                                   \
      ++swmr_test::failures();                                                        \
    }                                                                                 \
  } while (0)

#define CHECK_NEAR(a, b, tol)                                                               \
  do {                                                                                      \
    const double a_ = (a), b_ = (b);                                                        \
    if (!(std::fabs(a_ - b_) <= (tol))) {                                                   \
      std::fprintf(stderr, "%s:%d: %s = %.17g, expected %.17g +- %g\n", __FILE__, __LINE__, \
                   #a, a_, b_, (double)(tol));                                              \
      ++swmr_test::failures();                                                              \
    }                                                                                       \
  } while (0)

#define TEST_MAIN_RESULT()                                              \
  (swmr_test::failures() == 0 ? (std::printf("all checks passed\n"), 0) \
                              : (std::fprintf(stderr, "%d check(s) failed\n", swmr_test::failures()), 1))
