// A heading that drifts against the integrated yaw rate (diagnose.hpp,
// find_sensor_drift): a compass drift or a yaw-rate gyro bias. No yaw model
// makes it: a residual helm, a current or any effect of the ship moves the
// heading and the yaw rate alike, so the difference of the two sensors holds
// only the sensors' own errors.
#include <algorithm>
#include <cmath>

#include <Eigen/Dense>

#include "nomoto/core/format.hpp"
#include "nomoto/core/stats.hpp"
#include "nomoto/diagnose/diagnose.hpp"
#include "nomoto/ident/fit.hpp"

namespace nomoto {

void find_sensor_drift(const std::vector<TimeSeries>& files, Diagnosis* D) {
  for (const auto& ts : files) {
    if (!ts.has_yaw_rate() || ts.size() < 50) continue;
    // e(t) = heading change - integrated yaw rate, and the line through it
    const auto psi = unwrap_deg(ts.heading_deg);
    std::vector<double> e(ts.size(), 0.0);
    double integ = 0.0;
    for (size_t i = 1; i < ts.size(); ++i) {
      integ += 0.5 * (ts.yaw_rate_degps[i] + ts.yaw_rate_degps[i - 1]) * (ts.t_s[i] - ts.t_s[i - 1]);
      e[i] = (psi[i] - psi[0]) - integ;
    }
    // e = a + rate t + s (psi - psi0): a drift of one sensor against the
    // other, and a scale error of one of them (a gyro 2 % off turns a
    // turning circle's 300 deg into 6 deg of e), told apart by least squares
    const size_t n = ts.size();
    Eigen::MatrixXd X(n, 3);
    Eigen::VectorXd y(n);
    for (size_t i = 0; i < n; ++i) {
      const auto k = static_cast<Eigen::Index>(i);
      X(k, 0) = 1.0, X(k, 1) = ts.t_s[i] - ts.t_s[0], X(k, 2) = psi[i] - psi[0], y(k) = e[i];
    }
    const Eigen::Vector3d c = X.colPivHouseholderQr().solve(y);
    const double scatter = std::sqrt((y - X * c).squaredNorm() / static_cast<double>(n));
    const double rate = c(1), scale = c(2);
    // the trend the two sensors' difference holds over the record (well
    // determined even where a steady turn makes t and psi collinear and the
    // split between drift and scale is not)
    double tlo = 1e300, thi = -1e300;
    for (size_t i = 0; i < n; ++i) {
      const auto k = static_cast<Eigen::Index>(i);
      const double v = rate * X(k, 1) + scale * X(k, 2);
      tlo = std::min(tlo, v), thi = std::max(thi, v);
    }
    const double over = thi - tlo;
    // Sizeable: over the record, at least 0.5 deg, three times the heading
    // noise, five times what the fit's scatter leaves, and four times the
    // random walk the yaw rate's own noise integrates to over the record
    // (sigma_r sqrt(duration x step): 0.36 deg for 0.047 deg/s over 600 s at
    // 10 Hz, whose fitted trend may span as much).
    const double dur = ts.t_s.back() - ts.t_s.front();
    const double walk = noise_level(ts.yaw_rate_degps) * std::sqrt(dur * dur / static_cast<double>(n - 1));
    if (!(over >= 0.5 && over >= 3.0 * D->noise_deg && over >= 5.0 * scatter && over >= 4.0 * walk)) continue;
    // drift or scale: the one that alone leaves the smaller scatter, unless
    // the record cannot tell them (a heading that moves with time: a turn)
    auto scatter_of = [&](int col) {
      Eigen::MatrixXd Z(n, 2);
      Z.col(0) = X.col(0), Z.col(1) = X.col(col);
      const Eigen::Vector2d q = Z.colPivHouseholderQr().solve(y);
      return std::sqrt((y - Z * q).squaredNorm() / static_cast<double>(n));
    };
    const double s_drift = scatter_of(1), s_scale = scatter_of(2);
    const bool tells = std::abs(s_drift - s_scale) > 0.5 * scatter;
    const bool drift = !tells || s_drift <= s_scale;
    Finding F;
    F.kind = FindingKind::kSensorDrift;
    F.file = ts.source;
    F.rate_degps = drift ? rate : 0.0;
    F.rms_deg = over;
    F.significant = true;
    F.hint = std::string(tells ? (drift ? "the heading drifts " + fmt(rate, 3) + " deg/s against the integrated yaw rate"
                                        : "the heading's change is " + fmt(100 * scale, 3) +
                                              " % off the integrated yaw rate")
                               : "the heading departs from the integrated yaw rate (a drift or a scale error: a "
                                 "record that turns steadily cannot tell which)") +
             " (" + fmt(over, 3) + " deg over the record): a compass that drifts, a yaw-rate gyro with a bias or "
             "a sensor's scale, an effect outside the catalog; no effect of the ship makes it (a residual helm or a "
             "current moves both alike), so an effect the ladder accepted for it (a rudder bias) is the sensor's "
             "error, not the ship's";
    D->unexplained.push_back(F);
  }
}

}  // namespace nomoto
