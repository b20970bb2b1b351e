// control/fmath against the host's double-precision library.
#include <gtest/gtest.h>

#include <cmath>

#include "control/fmath.h"

namespace stewie::control {
namespace {

TEST(Fmath, SinCosWithinTheirStatedBound) {
  double worst = 0.0;
  for (int i = -200000; i <= 200000; ++i) {
    const float x = static_cast<float>(i) * 5e-4f;  // -100 .. 100 rad
    worst = std::max(worst, std::abs(fmath::sin(x) - std::sin(static_cast<double>(x))));
    worst = std::max(worst, std::abs(fmath::cos(x) - std::cos(static_cast<double>(x))));
  }
  EXPECT_LT(worst, 2e-7);
}

TEST(Fmath, Atan2CoversThePlane) {
  double worst = 0.0;
  for (int i = 0; i < 3600; ++i) {
    const double a = i * (2.0 * M_PI / 3600.0);
    for (double r : {1e-6, 0.3, 1.0, 1e4}) {
      const float y = static_cast<float>(r * std::sin(a)), x = static_cast<float>(r * std::cos(a));
      worst = std::max(worst, std::abs(fmath::atan2(y, x) - std::atan2(static_cast<double>(y), static_cast<double>(x))));
    }
  }
  EXPECT_LT(worst, 3e-7);
  EXPECT_EQ(fmath::atan2(0.0f, 0.0f), 0.0f);
}

TEST(Fmath, AsinClampsJustBeyondOne) {
  for (float x = -1.0f; x <= 1.0f; x += 1e-3f) EXPECT_NEAR(fmath::asin(x), std::asin(static_cast<double>(x)), 5e-7) << x;
  EXPECT_NEAR(fmath::asin(1.0000001f), M_PI / 2, 1e-6);
  EXPECT_TRUE(fmath::is_finite(1.0f));
  EXPECT_FALSE(fmath::is_finite(std::nanf("")));
  EXPECT_FALSE(fmath::is_finite(INFINITY));
}

}  // namespace
}  // namespace stewie::control
