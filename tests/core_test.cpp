// The core part: units, the formatter, order statistics, interpolation and
// the distribution quantiles the diagnosis's rule uses.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "nomoto/core/format.hpp"
#include "nomoto/core/stats.hpp"
#include "nomoto/core/units.hpp"

namespace nomoto {
namespace {

TEST(Core, UnitsRoundTrip) {
  EXPECT_DOUBLE_EQ(180.0 * kRad, M_PI);
  EXPECT_DOUBLE_EQ(M_PI * kDeg, 180.0);
  EXPECT_NEAR(35.0 * kRad * kDeg, 35.0, 1e-13);
}

TEST(Core, FormatSignificantDigits) {
  EXPECT_EQ(fmt(0.020050912), "0.0200509");
  EXPECT_EQ(fmt(0.020050912, 3), "0.0201");
  EXPECT_EQ(fmt(1234.5, 4), "1234");  // (ostream's rounding to even)
  EXPECT_EQ(fmt(INFINITY), "inf");
}

TEST(Core, OrderStatisticsOfASample) {
  const std::vector<double> v{5, 1, 4, 2, 3};
  EXPECT_EQ(median(v), 3);
  EXPECT_EQ(median({4, 1, 3, 2}), 3);  // the upper of the middle two
  EXPECT_EQ(order_statistic(v, 0), 1);
  EXPECT_EQ(order_statistic(v, 99), 5);  // clamped to the largest
  EXPECT_EQ(quantile(v, 0.0), 1);
  EXPECT_EQ(quantile(v, 1.0), 5);
  EXPECT_EQ(quantile(v, 0.5), 3);
  EXPECT_EQ(quantile(v, 0.6), 3);   // rank 2.4 -> 2
  EXPECT_EQ(quantile(v, 0.65), 4);  // rank 2.6 -> 3
  EXPECT_TRUE(std::isnan(median({})));
  EXPECT_TRUE(std::isnan(quantile({}, 0.5)));
}

TEST(Core, InterpolationIsLinearAndHeldAtTheEnds) {
  const std::vector<double> t{0, 1, 3}, x{0, 10, 30};
  EXPECT_DOUBLE_EQ(interp(t, x, 0.5), 5);
  EXPECT_DOUBLE_EQ(interp(t, x, 2.0), 20);
  EXPECT_DOUBLE_EQ(interp(t, x, -1), 0);
  EXPECT_DOUBLE_EQ(interp(t, x, 9), 30);
}

// Tables: the standard normal's 0.975 and 0.999 points, and the chi-square's
// 0.999 points (10.828, 13.816, 18.467, 22.458, 29.588, 59.703 for k = 1, 2,
// 4, 6, 10, 30 degrees of freedom). Wilson-Hilferty lies above the exact
// point at this level, by 3.0 % at k = 1, 2.3 % at k = 2, under 1 % from
// k = 6 on: the Wald test is the stricter for it, never the looser.
TEST(Core, DistributionQuantilesAgreeWithTables) {
  EXPECT_NEAR(normal_quantile(0.975), 1.959964, 1e-6);
  EXPECT_NEAR(normal_quantile(0.999), 3.090232, 1e-6);
  EXPECT_NEAR(normal_quantile(0.5), 0.0, 1e-12);
  const std::vector<std::pair<double, double>> table{{1, 10.828}, {2, 13.816}, {4, 18.467},
                                                     {6, 22.458}, {10, 29.588}, {30, 59.703}};
  for (const auto& [k, exact] : table) {
    const double wh = chi2_quantile(0.999, k);
    EXPECT_GE(wh, exact) << k;
    EXPECT_LE(wh, exact * (k < 6 ? 1.031 : 1.01)) << k;
  }
}

}  // namespace
}  // namespace nomoto
