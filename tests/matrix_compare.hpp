// Test helpers shared by the suites: matrix comparison with a readable failure.
#pragma once

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <sstream>

namespace sngnn2d::test {

/// Max absolute difference, and where it is, as a gtest assertion result.
template <typename A, typename B>
::testing::AssertionResult matricesNear(const A& a, const B& b, double tolerance) {
  if (a.rows() != b.rows() || a.cols() != b.cols()) {
    return ::testing::AssertionFailure() << "shapes differ: " << a.rows() << "x" << a.cols()
                                         << " vs " << b.rows() << "x" << b.cols();
  }
  double worst = 0.0;
  Eigen::Index wr = 0, wc = 0;
  for (Eigen::Index r = 0; r < a.rows(); ++r) {
    for (Eigen::Index c = 0; c < a.cols(); ++c) {
      const double d = std::abs(static_cast<double>(a(r, c)) - static_cast<double>(b(r, c)));
      if (!(d <= worst)) {  // NaN counts as worst
        worst = std::isnan(d) ? INFINITY : d;
        wr = r;
        wc = c;
      }
    }
  }
  if (worst <= tolerance) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure()
         << "max |a - b| = " << worst << " at (" << wr << ", " << wc << "): " << a(wr, wc) << " vs "
         << b(wr, wc) << " (tolerance " << tolerance << ")";
}

}  // namespace sngnn2d::test
