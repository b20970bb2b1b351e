// Richardson extrapolation and the GCI (loads/fe/convergence.h) on series whose limit is known;
// the cantilever's study on real meshes is in fe_closed_form_test.cpp.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "loads/fe/convergence.h"

namespace stewie {
namespace {

using loads::fe::Convergence;
using loads::fe::MeshValue;
using loads::fe::richardson;

// f(h) = f0 + C h^p exactly: the study recovers p and f0 to rounding (1e-12), whatever the
// order of the three results, and the GCI is 1.25 times the finest's true error.
TEST(FeConvergence, ExactPowerSeriesGivesItsOrderAndLimit) {
  const double f0 = 1.5, C = 0.7;
  auto f = [&](double h, double p) { return f0 + C * std::pow(h, p); };
  const auto r = richardson({{{0.1, f(0.1, 2)}, {0.4, f(0.4, 2)}, {0.2, f(0.2, 2)}}});
  EXPECT_EQ(r.convergence, Convergence::kMonotonic) << r.message;
  EXPECT_NEAR(r.order, 2.0, 1e-12);
  EXPECT_NEAR(r.extrapolated, f0, 1e-12);
  EXPECT_DOUBLE_EQ(r.ratio_fine, 2.0);
  EXPECT_NEAR(r.gci_fine, 1.25 * C * 0.01 / f(0.1, 2), 1e-12);
  EXPECT_NEAR(r.gci_fine_abs, 1.25 * C * 0.01, 1e-12);

  // Converging from above or below, and ratios that differ (1.5 then 1.6): Celik's fixed point.
  const auto cubic = richardson({{{0.1, f0 - 3 * std::pow(0.1, 3)}, {0.15, f0 - 3 * std::pow(0.15, 3)},
                                  {0.24, f0 - 3 * std::pow(0.24, 3)}}});
  EXPECT_EQ(cubic.convergence, Convergence::kMonotonic) << cubic.message;
  EXPECT_NEAR(cubic.order, 3.0, 1e-12);
  EXPECT_NEAR(cubic.extrapolated, f0, 1e-12);
}

// Oscillating or growing differences are reported as such, with no order, no extrapolation
// and no band (NaN), and a message saying so.
TEST(FeConvergence, NonMonotonicSeriesAreReportedNotExtrapolated) {
  const auto oscillatory = richardson({{{1.0, 10.0}, {2.0, 10.5}, {4.0, 10.2}}});
  EXPECT_EQ(oscillatory.convergence, Convergence::kOscillatory);
  EXPECT_LT(oscillatory.R, 0);
  const auto divergent = richardson({{{1.0, 10.0}, {2.0, 10.3}, {4.0, 10.4}}});
  EXPECT_EQ(divergent.convergence, Convergence::kDivergent);
  EXPECT_NEAR(divergent.R, 3.0, 1e-12);
  const auto settled_then_moved = richardson({{{1.0, 10.0}, {2.0, 10.3}, {4.0, 10.3}}});
  EXPECT_EQ(settled_then_moved.convergence, Convergence::kDivergent);
  for (const auto& r : {oscillatory, divergent, settled_then_moved}) {
    EXPECT_TRUE(std::isnan(r.order) && std::isnan(r.extrapolated) && std::isnan(r.gci_fine)) << r.message;
    EXPECT_NE(r.message.find("no order"), std::string::npos) << r.message;
  }
  // The two finest agree exactly: converged, the finest is the answer, the band is 0.
  const auto converged = richardson({{{1.0, 10.0}, {2.0, 10.0}, {4.0, 10.4}}});
  EXPECT_EQ(converged.convergence, Convergence::kConverged);
  EXPECT_EQ(converged.extrapolated, 10.0);
  EXPECT_EQ(converged.gci_fine, 0.0);
  EXPECT_TRUE(std::isnan(converged.order));
}

TEST(FeConvergence, RefusesSizesThatMakeNoStudy) {
  EXPECT_THROW(richardson({{{1.0, 1.0}, {1.0, 2.0}, {2.0, 3.0}}}), std::invalid_argument);   // two equal sizes
  EXPECT_THROW(richardson({{{0.0, 1.0}, {1.0, 2.0}, {2.0, 3.0}}}), std::invalid_argument);   // a zero size
  EXPECT_THROW(richardson({{{1.0, NAN}, {2.0, 2.0}, {4.0, 3.0}}}), std::invalid_argument);   // a NaN value
  EXPECT_THROW(richardson({{{1.0, 1.0}, {1.2, 2.0}, {4.0, 3.0}}}), std::invalid_argument);   // r = 1.2 then 3.3
}

}  // namespace
}  // namespace stewie
