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
  for (const auto& row : oracle("FM_relay_DF")["expected"]) {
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
  // atan((1 - gamma)/(2 sqrt(gamma))) at w0 = 1/(T_D sqrt(gamma)): oracle FM_phase_lead, 1e-7.
  for (const auto& row : oracle("FM_phase_lead")["expected"]) {
    const double g = row["gamma"], TD = row["TD"];
    const double w0 = 1.0 / (TD * std::sqrt(g));
    const auto G = g * std::complex<double>(1, w0 * TD) / std::complex<double>(1, w0 * g * TD);
    EXPECT_NEAR(w0, row["w0_formula"].get<double>(), 1e-7 * w0);
    EXPECT_NEAR(std::arg(G) * kDeg, row["phase_max_formula_deg"].get<double>(), 1e-7 * 60);
    EXPECT_NEAR(std::abs(G), row["gain_at_w0"].get<double>(), 1e-7);
    // and it is the maximum
    for (double f : {0.9, 1.1}) {
      const double w = f * w0;
      EXPECT_LT(std::arg(g * std::complex<double>(1, w * TD) / std::complex<double>(1, w * g * TD)), std::arg(G));
    }
  }
}

TEST(PaperFujinoDF, Eq8IdentityAndCriticalRatio) {
  // Eq. (8): H = jw G exactly; the unstable Table 2 ship has a critical psi*/delta*
  // (4/pi times the depth of min Im G), the stable one none.
  const Indices u{-6.20, -11.78, 0.484, 0.895}, st{5.82, 12.68, 0.420, 0.893};
  for (double w : {0.1, 0.5, 2.0}) {
    const auto H = yaw_rate_response(st, w), G = H / std::complex<double>(0, w);
    EXPECT_NEAR(std::abs(H), w * std::abs(G), 1e-12);
    EXPECT_NEAR(std::arg(H), std::arg(G) + M_PI / 2, 1e-12);
  }
  EXPECT_TRUE(std::isinf(critical_ratio(st)));
  const double c = critical_ratio(u);
  EXPECT_GT(c, 0.05);
  EXPECT_LT(c, 1.0);
  // just below the critical ratio a DF cycle exists, above it none
  EXPECT_FALSE(describing_function_roots(u, 0.0, 0.9 * c * 5 * kRad, 5 * kRad).empty());
  EXPECT_TRUE(describing_function_roots(u, 0.0, 1.1 * c * 5 * kRad, 5 * kRad).empty());
}
