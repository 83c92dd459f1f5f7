// Nomoto, Taguchi, Honda & Hirano 1957: Fig. 2, sec 1.3 (ramp-step, trapezoid,
// sinusoidal responses) and Table I, against the project's recomputed oracles
// (tests/data/oracles.json) and the CVODE simulation.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <filesystem>
#include <map>

#include "nomoto/io/ship_file.hpp"
#include "nomoto/model/responses.hpp"
#include "nomoto/sim/closed_loop.hpp"
#include "test_util.hpp"

using namespace nomoto;
using nomoto::test::kDeg;
using nomoto::test::oracle;

namespace {
Indices indices_of(const Ship& s) { return {s.param("K"), s.param("T1"), s.param("T2"), s.param("T3")}; }
/// The Fig. 2 ship with a gear that can do the papers' unit-radian helm programmes.
Ship fig2(const std::string& file) {
  return load_ship(test::ship_path(file), "", {"gear.max_deg=90", "gear.rate_degps=10000"});
}
}  // namespace

TEST(PaperNomotoFig2, EquivalentFirstOrderTimeConstant) {
  // Fig. 2 caption / sec 1.3: T = T1 + T2 - T3 = 4.1 s (ship a), 41 s (freighter); abs 1e-12.
  // Nondimensional K' = K l/V, T' = T V/l (1 kt = 1852/3600 m/s): rel 1e-4.
  for (auto [file, id] : {std::pair{"nomoto_ship_a.toml", "N_fig2_ship_a_T"},
                          std::pair{"nomoto_freighter.toml", "N_fig2_freighter_T"}}) {
    Ship s = load_ship(test::ship_path(file));
    auto e = oracle(id)["expected"];
    EXPECT_NEAR(equivalent_first_order_T(indices_of(s)), e["T_T1pT2mT3"].get<double>(), 1e-12) << file;
    const double Knd = s.param("K") * s.length_m / s.speed_mps;
    const double Tnd = equivalent_first_order_T(indices_of(s)) * s.speed_mps / s.length_m;
    EXPECT_NEAR(Knd, e["K_nd"].get<double>(), 1e-4 * e["K_nd"].get<double>()) << file;
    EXPECT_NEAR(Tnd, e["T_nd"].get<double>(), 1e-4 * e["T_nd"].get<double>()) << file;
  }
}

TEST(PaperNomotoSec13, CorrectedRampStepFormulasMatchOracleAndSimulation) {
  // Sec 1.3 ramp-step response, delta0 = 1 rad, t1 = 2 s and 10 s, with the
  // corrected factor (e^{+t1/Ti} - 1) for t > t1 (docs/paper-corrections.md).
  // Formula vs the oracle's sample table: 2e-3 relative + 2e-6 (those samples come
  // from a coarse ODE solve: at t = 1 s they differ from the closed form, which an
  // exactly piecewise RK4 reproduces to 1e-12, by 0.13 %).
  // CVODE simulation vs formula: 2e-8 abs (rtol 1e-8).
  for (auto [file, id] : {std::pair{"nomoto_ship_a.toml", "N_ramp_step_ship_a"},
                          std::pair{"nomoto_freighter.toml", "N_ramp_step_freighter"}}) {
    Ship s = fig2(file);
    const Indices ix = indices_of(s);
    auto exp = oracle(id)["expected"];
    for (double t1 : {2.0, 10.0}) {
      char key[16];
      std::snprintf(key, sizeof key, "t1=%.1f", t1);
      StepProgramme step(1.0, t1);
      LoopOptions o;
      o.dt = 0.1;
      o.duration_s = 140.0;
      auto sim = run_programme(s, step, o).series;
      for (auto& [tk, v] : exp[key]["samples"].items()) {
        const double t = std::stod(tk);
        double r, th;
        ramp_step_response(ix, 1.0, t1, t, &r, &th);
        EXPECT_NEAR(r, v["r"].get<double>(), 2e-3 * std::abs(r) + 2e-6) << file << " " << key << " t=" << t;
        EXPECT_NEAR(th, v["theta"].get<double>(), 2e-3 * std::abs(th) + 2e-6) << file << " " << key << " t=" << t;
        const size_t k = std::lround(t / o.dt);
        if (std::abs(k * o.dt - t) > 1e-9 || k >= sim.size()) continue;
        EXPECT_NEAR(sim.yaw_rate_degps[k] / kDeg, r, 2e-8) << file << " " << key << " t=" << t;
        EXPECT_NEAR(sim.heading_deg[k] / kDeg, th, 2e-8 * std::max(1.0, th)) << file << " " << key << " t=" << t;
      }
    }
  }
}

TEST(PaperNomotoSec13, RampStepShipAQuotedValues) {
  // tests/data/README.md: ship a, delta0 = 1 rad, t1 = 2 s: (r, theta) =
  // (0.0297140, 0.0217569) at 2 s, (0.0721316, 0.2420305) at 5.9 s,
  // (0.0962959, 1.2818542) at 17.7 s. Tolerance 1.5e-7 abs: half a unit of the
  // 7th decimal plus up to 7.4e-8 by which those digits (taken from the oracle's
  // coarse ODE solve) differ from the closed form, which an exactly piecewise RK4
  // reproduces to 1e-12 (theta(5.9) = 0.24203040609).
  const Indices ix = indices_of(load_ship(test::ship_path("nomoto_ship_a.toml")));
  const double quoted[3][3] = {{2.0, 0.0297140, 0.0217569}, {5.9, 0.0721316, 0.2420305}, {17.7, 0.0962959, 1.2818542}};
  for (const auto& q : quoted) {
    double r, th;
    ramp_step_response(ix, 1.0, 2.0, q[0], &r, &th);
    EXPECT_NEAR(r, q[1], 1.5e-7) << q[0];
    EXPECT_NEAR(th, q[2], 1.5e-7) << q[0];
  }
}

TEST(PaperNomotoSec13, IntegralCharacterOfTrapezoidalSteering) {
  // theta(inf) = K * integral(delta dt) = K delta0 t2 (trapezoid t1 = 5 s, t2 = 40 s,
  // delta0 = 1 rad): 4.0 rad for ship a, 3.6 rad for the freighter. rel 1e-6.
  for (auto [file, id] : {std::pair{"nomoto_ship_a.toml", "N_integral_ship_a"},
                          std::pair{"nomoto_freighter.toml", "N_integral_freighter"}}) {
    Ship s = fig2(file);
    TrapezoidProgramme trap(1.0, 5.0, 40.0);
    LoopOptions o;
    o.duration_s = 2500.0;
    auto sim = run_programme(s, trap, o).series;
    const double expect = oracle(id)["expected"]["theta_inf"].get<double>();
    EXPECT_NEAR(sim.heading_deg.back() / kDeg, expect, 1e-6 * expect) << file;
    EXPECT_NEAR(sim.yaw_rate_degps.back(), 0.0, 1e-9) << file;
  }
}

TEST(PaperNomotoSec13, SinusoidalResponseFormula) {
  // Eq. (5): A(w) = |Y(jw)|, phi(w) = arg Y(jw) taken with atan2: rel 1e-12 / 1e-9 deg.
  for (auto [file, id] : {std::pair{"nomoto_ship_a.toml", "N_freq_ship_a"},
                          std::pair{"nomoto_freighter.toml", "N_freq_freighter"}}) {
    const Indices ix = indices_of(load_ship(test::ship_path(file)));
    const auto o = oracle(id);  // held: a range over a temporary's member dangles
    ASSERT_FALSE(o["expected"]["samples"].empty()) << id;
    for (auto& [wk, v] : o["expected"]["samples"].items()) {
      // the keys print w to 6 digits; the corner frequencies 1/T1, 1/T2, 1/T3
      // are meant exactly
      double w = std::stod(wk);
      for (double T : {ix.T1, ix.T2, ix.T3})
        if (T > 0 && std::abs(w - 1.0 / T) <= 5e-7) w = 1.0 / T;
      const auto Y = yaw_rate_response(ix, w);
      EXPECT_NEAR(std::abs(Y), v["A"].get<double>(), 1e-12 * v["A"].get<double>()) << file << " w=" << w;
      EXPECT_NEAR(std::arg(Y) * kDeg, v["phi_deg"].get<double>(), 1e-9) << file << " w=" << w;
    }
  }
  // The branch: K=1, T=(10, 2, 0.5), where a plain arctan is 180 deg off (docs/paper-corrections.md).
  auto e = oracle("N_phase_branch")["expected"];
  for (size_t i = 0; i < 3; ++i) {
    const double w = e["w"][i].get<double>();
    EXPECT_NEAR(std::arg(yaw_rate_response({1.0, 10.0, 2.0, 0.5}, w)) * kDeg, e["arg_Y_deg"][i].get<double>(), 1e-9);
  }
}

TEST(PaperNomotoSec22, SimulatedSineTestGivesAmplitudeAndPhase) {
  // Sec 2.2 sinusoidal steering, delta = delta0 sin(w t): harmonic analysis of the
  // simulated yaw rate over whole periods once the transient has died (10+ T1)
  // gives A(w) within 1e-5 relative and phi(w) within 0.002 deg of eq. (5).
  for (auto file : {"nomoto_ship_a.toml", "nomoto_freighter.toml"}) {
    Ship s = load_ship(test::ship_path(file));
    const Indices ix = indices_of(s);
    for (double w : {0.02, 0.1}) {
      const double period = 2 * M_PI / w;
      const int per_period = 600;
      const double delta0 = std::min(10.0, 0.9 * 2.32 / w * M_PI / 180 * kDeg);  // within the gear's rate
      SineProgramme sine(delta0 / kDeg, period);
      LoopOptions o;
      o.dt = period / per_period;  // whole periods fall on ticks
      const int settle = static_cast<int>(std::ceil(12 * 45.0 / period));
      const int analyse = 3;
      o.duration_s = (settle + analyse) * period;
      auto ts = run_programme(s, sine, o).series;
      std::complex<double> R = 0, D = 0;
      const size_t k0 = static_cast<size_t>(settle) * per_period, n = static_cast<size_t>(analyse) * per_period;
      for (size_t k = k0; k < k0 + n; ++k) {
        const std::complex<double> ph = std::exp(std::complex<double>(0, -w * ts.t_s[k]));
        R += ts.yaw_rate_degps[k] * ph;
        D += ts.rudder_deg[k] * ph;
      }
      const auto H = R / D, Y = yaw_rate_response(ix, w);
      EXPECT_NEAR(std::abs(H), std::abs(Y), 1e-5 * std::abs(Y)) << file << " w=" << w;
      EXPECT_NEAR(std::arg(H) * kDeg, std::arg(Y) * kDeg, 0.002) << file << " w=" << w;
    }
  }
}

TEST(PaperNomotoTableI, NondimensionalIndicesAndTheMisprints) {
  // Table I: K' = K l/V and T' = T V/l from each ship file's K, T, V, l, within
  // the printed values' rounding (oracle Kp_tol, Tp_tol: half a unit of the last
  // printed digit, propagated). Entries the paper prints inconsistently are
  // flagged, not passed by a looser tolerance (docs/paper-corrections.md):
  //   tanker 181 m full and freighter 132 m ballast: K', T' disagree with K, T, V/l;
  //   freighter 114 m ballast and fish-carrier 67 m: the printed V/l disagrees with V and l.
  const std::map<std::string, std::string> misprinted = {
      {"Tanker 181x25.4x13.5 full", "K', T'"},
      {"Freighter 132x18.2x11.7 ballast", "K', T'"},
      {"Freighter 114x16.4x9.3 ballast", "V/l"},
      {"Fish-carrier 67x10.8x5.7 ballast", "V/l"}};
  std::map<std::string, Ship> ships;
  for (const auto& entry : std::filesystem::directory_iterator(test::ships_dir())) {
    const std::string p = entry.path().filename().string();
    if (p.rfind("nomoto_table1_", 0) != 0) continue;
    Ship s = load_ship(entry.path().string());
    ships.emplace(s.name.substr(std::string("Nomoto 1957 Table I: ").size()), s);
  }
  auto rows = oracle("N_tableI")["expected"]["rows"];
  ASSERT_EQ(rows.size(), 12u);
  ASSERT_EQ(ships.size(), 12u);
  int flagged = 0;
  for (const auto& row : rows) {
    const std::string name = row["ship"];
    ASSERT_TRUE(ships.count(name)) << "no ship file for " << name;
    const Ship& s = ships.at(name);
    const double vl = s.speed_mps / s.length_m;
    const double Kp = s.param("K") / vl, Tp = s.param("T") * vl;
    const bool k_ok = std::abs(Kp - row["Kp_printed"].get<double>()) <= row["Kp_tol"].get<double>();
    const bool t_ok = std::abs(Tp - row["Tp_printed"].get<double>()) <= row["Tp_tol"].get<double>();
    if (misprinted.count(name)) {
      ++flagged;
      EXPECT_FALSE(k_ok && t_ok) << name << ": flagged as misprinted (" << misprinted.at(name)
                                 << ") but agrees; K' = " << Kp << ", T' = " << Tp;
    } else {
      EXPECT_TRUE(k_ok) << name << ": K' = " << Kp << " vs printed " << row["Kp_printed"];
      EXPECT_TRUE(t_ok) << name << ": T' = " << Tp << " vs printed " << row["Tp_printed"];
    }
  }
  EXPECT_EQ(flagged, 4);
}
