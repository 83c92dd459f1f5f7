// The CSV writer's cells (nomoto/io/csv.hpp).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <sstream>

#include "nomoto/io/csv.hpp"

TEST(Csv, CellsAreExactlyPrintfsSixDecimals) {
  // The writer formats in integer arithmetic, else std::to_chars (a fifth of
  // snprintf's time on an hour's 36,000 rows, and a tenth of that); its
  // cells must be printf's "%.6f", digit for digit:
  // halfway cases, negative zero and values that round to it, large values.
  std::vector<double> v = {0.0, -0.0, 1e-7, -1e-7, 5e-7, -5e-7, 4.9999999e-7, 1.0000005, 2.5e-7, 1e300,
                           -1e300, 123456.7890125, 0.1234565, 0.0000015, -359.9999995};
  std::mt19937_64 g(7);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int i = 0; i < 100000; ++i) v.push_back(u(g) * std::pow(10.0, static_cast<int>(u(g) * 8)));
  // exact ties, x 10^6 an integer and a half (odd multiples of 2^-7: round
  // half to even), and the writer's integer path's edge at 2^33 (beyond it, to_chars)
  for (int k = -301; k <= 301; k += 2) v.push_back(std::ldexp(k, -7));
  for (int k = 1; k < 200; k += 2) v.push_back(1000.0 + std::ldexp(k, -7));
  for (double x : {8589934592.0, 8589934591.9999995, std::nextafter(8589934592.0, 0.0), 4294967296.0000005, 1e-300,
                   4.9406564584124654e-324, 0.0000004999999999, 0.0000005000000001})
    v.push_back(x), v.push_back(-x);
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
