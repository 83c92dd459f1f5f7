// The CSV writer's cells (nomoto/io/csv.hpp).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <sstream>

#include "nomoto/io/csv.hpp"

TEST(Csv, CellsAreExactlyPrintfsSixDecimals) {
  // The writer formats with std::to_chars (a fifth of snprintf's time on an
  // hour's 36,000 rows); its cells must be printf's "%.6f", digit for digit:
  // halfway cases, negative zero and values that round to it, large values.
  std::vector<double> v = {0.0, -0.0, 1e-7, -1e-7, 5e-7, -5e-7, 4.9999999e-7, 1.0000005, 2.5e-7, 1e300,
                           -1e300, 123456.7890125, 0.1234565, 0.0000015, -359.9999995};
  std::mt19937_64 g(7);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int i = 0; i < 100000; ++i) v.push_back(u(g) * std::pow(10.0, static_cast<int>(u(g) * 8)));
  nomoto::TimeSeries ts;
  ts.t_s = v;
  ts.heading_deg = v;
  std::istringstream in(nomoto::to_csv(ts));
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "t_s,heading_deg");
  for (double x : v) {
    char b[400];
    std::snprintf(b, sizeof b, "%.6f", x);
    ASSERT_TRUE(std::getline(in, line));
    ASSERT_EQ(line, std::string(b) + "," + b) << x;
  }
}
