#include "nomoto/core/stats.hpp"

#include <algorithm>
#include <cmath>

namespace nomoto {

double order_statistic(std::vector<double> v, size_t k) {
  if (v.empty()) return NAN;
  k = std::min(k, v.size() - 1);
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

double median(std::vector<double> v) {
  const size_t k = v.size() / 2;
  return order_statistic(std::move(v), k);
}

double quantile(std::vector<double> v, double p) {
  if (v.empty()) return NAN;
  const size_t k = static_cast<size_t>(std::clamp(p, 0.0, 1.0) * static_cast<double>(v.size() - 1) + 0.5);
  return order_statistic(std::move(v), k);
}

double normal_quantile(double p) {
  double lo = -10, hi = 10;
  for (int i = 0; i < 100; ++i) {
    const double mid = 0.5 * (lo + hi);
    if (0.5 * std::erfc(-mid / std::sqrt(2.0)) < p) lo = mid;
    else hi = mid;
  }
  return 0.5 * (lo + hi);
}

double chi2_quantile(double p, double k) {
  const double z = normal_quantile(p);
  const double a = 2.0 / (9.0 * k);
  const double c = 1.0 - a + z * std::sqrt(a);
  return k * c * c * c;
}

double interp(const std::vector<double>& t, const std::vector<double>& x, double tq) {
  if (tq <= t.front()) return x.front();
  if (tq >= t.back()) return x.back();
  const size_t k = static_cast<size_t>(std::upper_bound(t.begin(), t.end(), tq) - t.begin());
  const double a = (tq - t[k - 1]) / (t[k] - t[k - 1]);
  return x[k - 1] + a * (x[k] - x[k - 1]);
}

}  // namespace nomoto
