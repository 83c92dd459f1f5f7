// Frequency-response routes (Nomoto 1957 secs 2.2-2.3; Fujino & Motora 1970
// sec 2) and the relay describing function (Fujino & Motora eqs. 3-9, 14-15).
#include <gtest/gtest.h>

#include <cmath>
#include <complex>

#include "nomoto/io/ship_file.hpp"
#include "nomoto/ident/frequency.hpp"
#include "nomoto/sim/closed_loop.hpp"
#include "test_util.hpp"

using namespace nomoto;
using nomoto::test::kDeg;
using nomoto::test::kRad;
using nomoto::test::oracle;

namespace {
Indices indices_of(const Ship& s) { return {s.param("K"), s.param("T1"), s.param("T2"), s.param("T3")}; }
void expect_matches(const FrequencyPoint& p, const Indices& ix, double gain_rel, double phase_deg) {
  const auto Y = yaw_rate_response(ix, p.omega);
  EXPECT_NEAR(p.gain(), std::abs(Y), gain_rel * std::abs(Y)) << p.source << " w = " << p.omega;
  EXPECT_NEAR(p.phase_deg(), std::arg(Y) * kDeg, phase_deg) << p.source << " w = " << p.omega;
}
}  // namespace

TEST(PaperFrequency, SinusoidalSteeringMatchesEq5) {
  // Sec 2.2 on ship a: harmonic analysis over whole periods gives |Y(jw)| within
  // 0.1 % and arg Y within 0.05 deg (measured: < 1e-5 relative).
  Ship s = load_ship(test::ship_path("nomoto_ship_a.toml"));
  for (double P : {20.0, 40.0, 80.0, 160.0}) {
    SineProgramme sine(2 * kRad, P);
    LoopOptions o;
    o.duration_s = 12 * P;
    auto p = harmonic_response(run_programme(s, sine, o).series);
    EXPECT_EQ(p.source, "sine");
    expect_matches(p, indices_of(s), 1e-3, 0.05);
  }
}

TEST(PaperFrequency, ModifiedZigzagLimitCyclesMatchEq8) {
  // Fujino 2.1: fundamental harmonics of rudder and heading of the steady cycle,
  // |H| = w |G|, arg H = arg G + pi/2 (eq. 8): within 0.5 % and 0.2 deg of
  // |Y(jw)| (measured: 0.03 %), at three psi*/delta*.
  Ship s = load_ship(test::ship_path("nomoto_ship_a.toml"));
  for (double q : {0.2, 0.5, 1.0}) {
    Hysteresis law(5 * kRad, q * 5 * kRad);
    LoopOptions o;
    o.duration_s = 600;
    o.switching = Switching::kContinuous;
    auto p = harmonic_response(run_law(s, law, o).series);
    EXPECT_EQ(p.source, "limit_cycle");
    expect_matches(p, indices_of(s), 5e-3, 0.2);
  }
}

TEST(PaperFrequency, CosineImpulseMatchesEqs7And9) {
  // Sec 2.3: Fourier integral of the yaw rate to t_b plus the exponential tail
  // (eq. 9), over the transform of the rudder (eq. 7): within 0.5 % and 0.2 deg.
  Ship s = load_ship(test::ship_path("nomoto_ship_a.toml"));
  CosineImpulseProgramme ci(5 * kRad, 8.0);
  LoopOptions o;
  o.duration_s = 120;
  const auto pts = impulse_response(run_programme(s, ci, o).series);
  ASSERT_EQ(pts.size(), 8u);
  for (const auto& p : pts) expect_matches(p, indices_of(s), 5e-3, 0.2);
}

TEST(PaperFrequency, KT1T2T3FromTheComplexPoints) {
  // Least squares on gain and phase of points from all three routes, spread
  // from 1/T1 to 1/T2: K, T1, T2, T3 of ship a within 1 % (T2, T3: 3 %).
  Ship s = load_ship(test::ship_path("nomoto_ship_a.toml"));
  std::vector<FrequencyPoint> pts;
  for (double P : {10.0, 20.0, 40.0, 80.0, 160.0}) {
    SineProgramme sine(1 * kRad, P);
    LoopOptions o;
    o.duration_s = 12 * P;
    pts.push_back(harmonic_response(run_programme(s, sine, o).series));
  }
  CosineImpulseProgramme ci(5 * kRad, 8.0);
  LoopOptions o;
  o.duration_s = 120;
  for (auto p : impulse_response(run_programme(s, ci, o).series)) pts.push_back(p);
  const Indices f = fit_transfer_function(pts);
  EXPECT_NEAR(f.K, 0.10, 0.01 * 0.10);
  EXPECT_NEAR(f.T1, 5.9, 0.01 * 5.9);
  EXPECT_NEAR(f.T2, 1.1, 0.03 * 1.1);
  EXPECT_NEAR(f.T3, 2.9, 0.03 * 2.9);
}

TEST(PaperFrequency, GainAndPhaseTellAnUnstableShipFromAStableOne) {
  // Fujino's Table 2 unstable ship (T1' = -11.78): the fit to exact points
  // returns the negative T1' and K' (a gain-only fit cannot).
  const Indices u{-6.20, -11.78, 0.484, 0.895};
  std::vector<FrequencyPoint> pts;
  for (double w : {0.05, 0.1, 0.3, 1.0, 3.0}) pts.push_back({w, yaw_rate_response(u, w), "sine", "exact"});
  const Indices f = fit_transfer_function(pts);
  EXPECT_NEAR(f.T1, -11.78, 1e-4 * 11.78);
  EXPECT_NEAR(f.K, -6.20, 1e-4 * 6.2);
  EXPECT_NEAR(f.T2, 0.484, 1e-4);
}

TEST(PaperFujinoDF, Eq14RootsOfTheNonlinearUnstableShip) {
  // Eq. (14), p' = -20, (psi*, delta*) = (0.8, 5) deg, in radians and t' = tU/L:
  // three roots (0.07032, 1.00224), (0.22413, 0.52876), (0.77518, 0.28110),
  // abs 1e-4 (oracle FM_nonlinear_eq14_roots); the paper's graphical values
  // (0.073, 1.002), (0.23, 0.52), (0.78, 0.28) within 0.01.
  const auto o = oracle("FM_nonlinear_eq14_roots");
  const auto roots = describing_function_roots({-6.20, -11.78, 0.484, 0.895}, -20.0, 0.8 * kRad, 5 * kRad);
  ASSERT_EQ(roots.size(), 3u);
  for (size_t i = 0; i < 3; ++i) {
    EXPECT_NEAR(roots[i].amplitude, o["expected"]["roots"][i][0].get<double>(), 1e-4);
    EXPECT_NEAR(roots[i].omega, o["expected"]["roots"][i][1].get<double>(), 1e-4);
    EXPECT_NEAR(roots[i].amplitude, o["paper_value"][i][0].get<double>(), 0.01);
    EXPECT_NEAR(roots[i].omega, o["paper_value"][i][1].get<double>(), 0.01);
  }
  EXPECT_TRUE(roots[0].stable);
  EXPECT_FALSE(roots[1].stable);  // the middle cycle separates the other two
  EXPECT_TRUE(roots[2].stable);
}

TEST(PaperFujinoDF, RelayDescribingFunctionEq3And6) {
  // Eq. (3) and the -1/N locus of eq. (6), against the oracle FM_relay_DF (1e-9).
  const auto o = oracle("FM_relay_DF");  // held: a range over a temporary's member dangles
  ASSERT_FALSE(o["expected"].empty());
  for (const auto& row : o["expected"]) {
    const double A = row["psibar"], ps = row["psi_star"];
    const auto N = relay_describing_function(A, ps, 1.0);
    EXPECT_NEAR(N.real(), row["Keq_formula"]["re"].get<double>(), 1e-9);
    EXPECT_NEAR(N.imag(), row["Keq_formula"]["im"].get<double>(), 1e-9);
    const auto m = -1.0 / N;
    EXPECT_NEAR(m.real(), row["eq6_re"].get<double>(), 1e-9);
    EXPECT_NEAR(m.imag(), row["eq6_im"].get<double>(), 1e-9);
  }
}

TEST(PaperFujinoDF, DescribingFunctionAgreesWithSimulationForTheStableShip) {
  // Table 2 stable ship, linear, (1, 5) deg modified zigzag: one stable DF root;
  // the simulated cycle (relay at the exact crossing) has its amplitude and
  // frequency within 10 % (the DF neglects the higher harmonics).
  Ship s = load_ship(test::ship_path("fujino_table2_stable.toml"));
  const Indices ix = indices_of(s);
  const auto roots = describing_function_roots(ix, 0.0, 1 * kRad, 5 * kRad);
  ASSERT_EQ(roots.size(), 1u);
  EXPECT_TRUE(roots[0].stable);
  Hysteresis law(5 * kRad, 1 * kRad);
  LoopOptions o;
  o.duration_s = 3000;
  o.switching = Switching::kContinuous;
  const auto res = run_law(s, law, o);
  const auto& sw = res.stats.switch_times_s;
  ASSERT_GT(sw.size(), 8u);
  const double w = 2 * M_PI / ((sw.back() - sw[sw.size() - 5]) / 2.0);
  double hi = -1e9, lo = 1e9;
  for (size_t i = 0; i < res.series.size(); ++i)
    if (res.series.t_s[i] > sw[sw.size() - 5]) hi = std::max(hi, res.series.heading_deg[i]), lo = std::min(lo, res.series.heading_deg[i]);
  EXPECT_NEAR(0.5 * (hi - lo) * kRad, roots[0].amplitude, 0.1 * roots[0].amplitude);
  EXPECT_NEAR(w, roots[0].omega, 0.1 * roots[0].omega);
}

TEST(PaperFujinoDF, PhaseLeadFilterMaximumLeadEq9) {
  // Eq. (9): G_D(jw) = gamma (1 + jw T_D)/(1 + jw gamma T_D) has its maximum lead
  // atan((1 - gamma)/(2 sqrt(gamma))) at w0 = 1/(T_D sqrt(gamma)) (oracle
  // FM_phase_lead). The library's relay filter (Hysteresis, sampled at dt =
  // 0.2 ms, its input held between samples) driven by sin(w t): its filtered
  // error leads by the oracle's maximum within 0.05 deg with the oracle's gain
  // within 0.1 % (the half-sample hold costs about w dt / 2: 0.01 deg, 0.05 %
  // here), and leads less at 0.7 w0 and 1.4 w0.
  auto lead_and_gain = [](double gamma, double TD, double w) {
    Hysteresis h(10 * kRad, 1e9, gamma, TD);  // psi* so large it never switches
    const double dt = 2e-4, period = 2 * M_PI / w;
    const long n = std::lround(12 * period / dt);
    double ss = 0, cs = 0, cnt = 0;
    for (long k = 0; k <= n; ++k) {
      const double t = k * dt;
      LawInput in;
      in.error = std::sin(w * t);
      in.dt = k == 0 ? 0.0 : dt;
      h.update(in);
      if (t >= 4 * period && t < 4 * period + 8 * period - dt / 2) {  // 8 whole periods, the start transient gone
        const double y = h.filtered_error();
        ss += y * std::sin(w * t), cs += y * std::cos(w * t), cnt += 1;
      }
    }
    const double a = 2 * ss / cnt, b = 2 * cs / cnt;  // y = a sin + b cos = A sin(wt + phi)
    return std::pair<double, double>{std::atan2(b, a), std::hypot(a, b)};
  };
  const auto o = oracle("FM_phase_lead");  // held: a range over a temporary's member dangles
  ASSERT_EQ(o["expected"].size(), 3u);
  for (const auto& row : o["expected"]) {
    const double g = row["gamma"], TD = row["TD"], w0 = row["w0_formula"];
    const auto [lead, gain] = lead_and_gain(g, TD, w0);
    EXPECT_NEAR(lead * kDeg, row["phase_max_numeric_deg"].get<double>(), 0.05) << "gamma " << g;
    EXPECT_NEAR(gain, row["gain_at_w0"].get<double>(), 1e-3 * gain) << "gamma " << g;
    for (double f : {0.7, 1.4}) EXPECT_LT(lead_and_gain(g, TD, f * w0).first, lead) << "gamma " << g << " at " << f << " w0";
  }
}

TEST(PaperFujinoDF, Eq8FromTheHeadingEqualsTheYawRatePathAndCriticalRatio) {
  // Eq. (8): the library measures H = r/delta from the heading's harmonic
  // (|H| = w |G|, arg H = arg G + pi/2). On a simulated sine run of the
  // freighter that must equal H from the recorded yaw rate's own harmonic
  // (a second implementation here) within 1e-4 and 0.01 deg. Then: the
  // unstable Table 2 ship has a critical psi*/delta* (4/pi times the depth of
  // min Im G), the stable one none.
  const Indices u{-6.20, -11.78, 0.484, 0.895}, st{5.82, 12.68, 0.420, 0.893};
  Ship fr = load_ship(test::ship_path("nomoto_freighter.toml"));
  for (double P : {60.0, 150.0}) {
    SineProgramme sine(3 * kRad, P);
    LoopOptions o;
    o.duration_s = 10 * P;
    const auto ts = run_programme(fr, sine, o).series;
    const auto from_heading = harmonic_response(ts);
    const double w = 2 * M_PI / P;
    std::complex<double> R = 0, D = 0;  // fundamental of yaw rate and rudder over the last 5 periods
    double n = 0;
    for (size_t i = 0; i < ts.size(); ++i)
      if (ts.t_s[i] >= 5 * P - 1e-9 && ts.t_s[i] < 10 * P - 1e-9) {
        const std::complex<double> e = std::exp(std::complex<double>(0, -w * ts.t_s[i]));
        R += ts.yaw_rate_degps[i] * e, D += ts.rudder_deg[i] * e, n += 1;
      }
    const std::complex<double> from_rate = R / D;
    EXPECT_NEAR(from_heading.gain(), std::abs(from_rate), 1e-4 * std::abs(from_rate)) << "period " << P;
    EXPECT_NEAR(from_heading.phase_deg(), std::arg(from_rate) * kDeg, 0.01) << "period " << P;
  }
  EXPECT_TRUE(std::isinf(critical_ratio(st)));
  const double c = critical_ratio(u);
  EXPECT_GT(c, 0.05);
  EXPECT_LT(c, 1.0);
  // just below the critical ratio a DF cycle exists, above it none
  EXPECT_FALSE(describing_function_roots(u, 0.0, 0.9 * c * 5 * kRad, 5 * kRad).empty());
  EXPECT_TRUE(describing_function_roots(u, 0.0, 1.1 * c * 5 * kRad, 5 * kRad).empty());
}
