// The seaway (model/disturbance.hpp): each disturbance's statistics against
// the spectrum it is built from (seeded, long records, tolerances from the
// estimators' own scatter), its reproducibility, and its effect as an
// equivalent rudder angle in the closed loop.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <complex>
#include <vector>

#include "nomoto/model/disturbance.hpp"
#include "nomoto/model/ship.hpp"
#include "nomoto/pilot/law_spec.hpp"
#include "nomoto/pilot/laws.hpp"
#include "nomoto/sim/closed_loop.hpp"
#include "nomoto/sim/keeping.hpp"
#include "test_util.hpp"

using namespace nomoto;
using nomoto::test::kDeg;

namespace {
double mean(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return s / v.size();
}
double variance(const std::vector<double>& v) {
  const double m = mean(v);
  double s = 0;
  for (double x : v) s += (x - m) * (x - m);
  return s / v.size();
}
double autocorr(const std::vector<double>& v, size_t lag) {
  const double m = mean(v);
  double s = 0;
  for (size_t i = 0; i + lag < v.size(); ++i) s += (v[i] - m) * (v[i + lag] - m);
  return s / (v.size() - lag) / variance(v);
}
/// Welch's estimate of the one-sided PSD at the frequencies w [rad/s] of a
/// series sampled every dt: periodograms of segments of `seg` samples (Hann
/// window), averaged.
std::vector<double> welch(const std::vector<double>& y, double dt, size_t seg, const std::vector<double>& w) {
  std::vector<double> psd(w.size(), 0.0), win(seg);
  double wsum = 0;
  for (size_t i = 0; i < seg; ++i) wsum += (win[i] = 0.5 - 0.5 * std::cos(2 * M_PI * i / (seg - 1))) * win[i];
  int nseg = 0;
  for (size_t s0 = 0; s0 + seg <= y.size(); s0 += seg / 2, ++nseg)
    for (size_t j = 0; j < w.size(); ++j) {
      std::complex<double> acc = 0;
      const std::complex<double> step = std::polar(1.0, -w[j] * dt);
      std::complex<double> rot = 1.0;
      for (size_t i = 0; i < seg; ++i, rot *= step) acc += win[i] * y[s0 + i] * rot;
      psd[j] += std::norm(acc) * dt / (M_PI * wsum);
    }
  for (double& p : psd) p /= nseg;
  return psd;
}
}  // namespace

TEST(Seaway, WaveVarianceAndPeakFrequencyMatchTheirSpectrum) {
  // rms 2 deg, omega 0.6 rad/s, zeta 0.1, seed 1; 40,000 s sampled at 0.25 s.
  // Variance: its relative scatter is about sqrt(1 / (zeta omega T)) ~ 2 % here;
  // tolerance 8 %. Peak of Welch's PSD (segments of 1,000 s, 0.005 rad/s grid)
  // within 3 % of omega: the spectrum's half-power width is 2 zeta omega = 20 %.
  SeaState s;
  s.wave_rms_deg = 2.0, s.wave_omega_radps = 0.6, s.wave_zeta = 0.1, s.seed = 1;
  Disturbance d(s);
  const double dt = 0.25;
  std::vector<double> y;
  for (double t = 0; t < 40000; t += dt) y.push_back(d.wave(t) * kDeg);
  EXPECT_NEAR(std::sqrt(variance(y)), 2.0, 2.0 * 0.04);
  EXPECT_NEAR(mean(y), 0.0, 0.1);  // no mean: the wave filter has a zero at s = 0
  std::vector<double> w;
  for (double x = 0.2; x <= 1.2; x += 0.005) w.push_back(x);
  const auto psd = welch(y, dt, 4000, w);
  size_t peak = 0;
  for (size_t j = 0; j < w.size(); ++j)
    if (psd[j] > psd[peak]) peak = j;
  EXPECT_NEAR(w[peak], 0.6, 0.6 * 0.03);
  // and its level: the theoretical one-sided PSD at the peak, sigma^2 / (zeta omega pi)... of
  // h(s) = K s / (s^2 + 2 zeta omega s + omega^2), K^2 = 4 zeta omega sigma^2: S(omega) = K^2 / (pi (2 zeta omega)^2)
  const double k2 = 4 * 0.1 * 0.6 * 4.0;
  const double theory = k2 / (M_PI * std::pow(2 * 0.1 * 0.6, 2));
  EXPECT_NEAR(psd[peak] / theory, 1.0, 0.25);
  std::printf("waves: RMS %.4f deg (2), peak %.3f rad/s (0.6), PSD at the peak %.3f of theory\n", std::sqrt(variance(y)),
              w[peak], psd[peak] / theory);
}

TEST(Seaway, GustsHaveTheirRmsAndTimeConstant) {
  // first-order Gauss-Markov: autocorrelation exp(-lag / tau); 200 tau of record
  SeaState s;
  s.gust_rms_deg = 0.5, s.gust_tau_s = 20, s.steady_deg = 1.0, s.seed = 2;
  Disturbance d(s);
  std::vector<double> y;
  for (double t = 0; t < 40000; t += 1.0) y.push_back(d.wind(t) * kDeg);
  EXPECT_NEAR(mean(y), 1.0, 0.05);  // the steady part
  EXPECT_NEAR(std::sqrt(variance(y)), 0.5, 0.5 * 0.08);
  EXPECT_NEAR(autocorr(y, 20), std::exp(-1.0), 0.05);
  EXPECT_NEAR(autocorr(y, 40), std::exp(-2.0), 0.05);
  std::printf("gusts: mean %.4f (1), RMS %.4f (0.5), rho(tau) %.4f (%.4f)\n", mean(y), std::sqrt(variance(y)),
              autocorr(y, 20), std::exp(-1.0));
}

TEST(Seaway, SensorNoiseIsWhiteWithItsRms) {
  SeaState s;
  s.heading_noise_deg = 0.1, s.yaw_rate_noise_degps = 0.02, s.seed = 3;
  Disturbance d(s);
  std::vector<double> h, r;
  for (long k = 0; k < 100000; ++k) h.push_back(d.heading_noise(k) * kDeg), r.push_back(d.yaw_rate_noise(k) * kDeg);
  EXPECT_NEAR(std::sqrt(variance(h)), 0.1, 0.002);
  EXPECT_NEAR(std::sqrt(variance(r)), 0.02, 0.0004);
  EXPECT_NEAR(autocorr(h, 1), 0.0, 0.01);
  EXPECT_NEAR(autocorr(r, 1), 0.0, 0.01);
  EXPECT_DOUBLE_EQ(d.total(5.0), 0.0);  // noise only: nothing acts on the ship
}

TEST(Seaway, SeededAndIndependentOfTheOrderOfReading) {
  SeaState s;
  s.wave_rms_deg = 2, s.gust_rms_deg = 0.5, s.heading_noise_deg = 0.1, s.seed = 11;
  Disturbance a(s), b(s);
  const double far = b.total(3000.3);  // b draws far ahead first
  std::vector<double> ya, yb;
  for (double t = 0; t < 3001; t += 0.37) ya.push_back(a.total(t)), yb.push_back(b.total(t));
  EXPECT_EQ(ya, yb);
  EXPECT_EQ(far, a.total(3000.3));
  EXPECT_EQ(a.heading_noise(1234), b.heading_noise(1234));
  s.seed = 12;
  Disturbance c(s);
  EXPECT_NE(c.total(100.0), a.total(100.0));
  // continuous in time (the ship's right-hand side reads it): no jump between grid points
  double worst = 0;
  for (double t = 0; t < 600; t += 0.001) worst = std::max(worst, std::abs(a.total(t + 0.001) - a.total(t)));
  EXPECT_LT(worst * kDeg, 0.05);
}

TEST(Seaway, SpecsAreCheckedNamingTheKey) {
  SeaState s;
  apply_sea_spec(s, "sea", "rms_deg=2,omega=0.6,zeta=0.1,seed=4");
  EXPECT_EQ(s.wave_rms_deg, 2);
  EXPECT_EQ(s.seed, 4u);
  apply_sea_spec(s, "wind", "steady_deg=-1.5,gust_rms_deg=0.3,gust_tau_s=25");
  EXPECT_EQ(s.steady_deg, -1.5);
  auto msg = [&](const std::string& g, const std::string& spec) {
    try {
      SeaState t;
      apply_sea_spec(t, g, spec);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_NE(msg("sea", "rms=2").find("rms_deg, omega, zeta, seed"), std::string::npos);
  EXPECT_NE(msg("sea", "omega=0").find("omega"), std::string::npos);
  EXPECT_NE(msg("sea", "zeta=nan").find("not a finite number"), std::string::npos);
  EXPECT_NE(msg("wind", "gust_tau_s=-1").find("gust_tau_s"), std::string::npos);
  EXPECT_NE(msg("sea", "seed=1.5").find("whole number"), std::string::npos);
  EXPECT_NE(msg("sensor_noise", "heading_deg=-0.1").find("heading_deg"), std::string::npos);
}

TEST(Seaway, ASteadyWindIsAnEquivalentRudderAngleThatThePidsIntegralCancels) {
  // nomoto1 K = 0.05 1/s, T = 30 s; a steady 2 deg: the PID settles with the
  // rudder at -2 deg and the heading on its setpoint.
  Ship ship = ship_from_args("nomoto1", {"K=0.05", "T=30", "speed_mps=8", "wind.steady_deg=2"});
  ASSERT_TRUE(ship.sea.moves());
  auto law = LawSpec{"pid", {{"kp", 1.5}, {"ki", 0.01}, {"kd", 20}}}.make();
  LoopOptions o;
  o.duration_s = 1500;
  const auto res = run_law(ship, *law, o);
  const auto& ts = res.series;
  ASSERT_TRUE(ts.has_disturbance());
  EXPECT_NEAR(ts.disturbance_deg.back(), 2.0, 1e-12);
  EXPECT_NEAR(ts.rudder_deg.back(), -2.0, 0.01);
  EXPECT_NEAR(ts.heading_deg.back(), 0.0, 0.01);
}

TEST(Keeping, MetricsOfKnownSignals) {
  // heading 1.5 deg off a setpoint of 10; rudder a sine of 4 deg and 30 s
  // over exactly 20 periods, well inside a 10 deg/s gear:
  // RMS 4/sqrt(2), 2 reversals per period (4 per minute), travel 16 deg per
  // period (1,920 deg/h), never at the rate limit.
  std::vector<double> t, psi, rud;
  for (int k = 0; k <= 6000; ++k) {
    t.push_back(0.1 * k);
    psi.push_back(11.5);
    rud.push_back(4.0 * std::sin(2 * M_PI * (0.1 * k) / 30.0 + 0.3));
  }
  const KeepMetrics m = keeping_metrics(t, psi, rud, 10.0, 10.0, 0.0);
  EXPECT_NEAR(m.rms_heading_deg, 1.5, 1e-12);
  EXPECT_NEAR(m.max_heading_deg, 1.5, 1e-12);
  EXPECT_NEAR(m.rms_rudder_deg, 4.0 / std::sqrt(2.0), 1e-3);
  EXPECT_NEAR(m.reversals_per_min, 4.0, 0.15);  // 40 reversals in 600 s (the last one at the end may fall outside)
  EXPECT_NEAR(m.rudder_travel_deg_per_h, 1920.0, 2.0);
  EXPECT_EQ(m.rate_limited_frac, 0.0);
  // a triangle at exactly the gear's 2 deg/s: always at the rate limit; after
  // --skip 100 s only the rest counts
  std::vector<double> tri;
  for (double x : t) {
    const double ph = std::fmod(x, 20.0);
    tri.push_back(ph < 10 ? -10 + 2 * ph : 10 - 2 * (ph - 10));
  }
  const KeepMetrics r = keeping_metrics(t, psi, tri, 10.0, 2.0, 100.0);
  EXPECT_NEAR(r.rate_limited_frac, 1.0, 1e-9);
  EXPECT_NEAR(r.reversals_per_min, 6.0, 0.15);  // two per 20 s
  EXPECT_NEAR(r.rudder_travel_deg_per_h, 7200.0, 1e-6);
  EXPECT_THROW(keeping_metrics(t, psi, tri, 0, 2, 1e9), std::invalid_argument);
  const KeepMetrics avg = mean_metrics({m, r});
  EXPECT_NEAR(avg.rate_limited_frac, 0.5, 1e-9);
}
