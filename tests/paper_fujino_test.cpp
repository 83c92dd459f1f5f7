// Fujino & Motora 1970: Table 2 hydrodynamic derivatives to indices.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "nomoto/io/derivatives_file.hpp"
#include "nomoto/model/derivatives.hpp"
#include "test_util.hpp"

using nomoto::test::oracle;

TEST(PaperFujinoTable2, StableShipIndicesFromDerivatives) {
  // Table 2 stable ship: printed T1' = 12.68, T2' = 0.420, T3' = 0.893, K' = 5.82.
  // Tolerance: 1e-9 relative to the recomputed oracle, 0.5 % to the printed value
  // (T1' is ill-conditioned in the rounded inputs: docs/paper-corrections.md).
  auto d = nomoto::load_derivatives(nomoto::test::ship_path("fujino_table2_stable_derivatives.toml"));
  auto ix = nomoto::indices_from_derivatives(d);
  auto o = oracle("FM_T2_stable_T1T2")["expected"];
  EXPECT_NEAR(ix.T1, o["T1"].get<double>(), 1e-9 * 12.7);
  EXPECT_NEAR(ix.T2, o["T2"].get<double>(), 1e-9);
  EXPECT_NEAR(ix.T1, 12.68, 0.005 * 12.68);
  EXPECT_NEAR(ix.T2, 0.420, 0.005 * 0.420);
  EXPECT_NEAR(ix.T3, 0.893, 0.005 * 0.893);
  EXPECT_NEAR(ix.K, 5.82, 0.005 * 5.82);
}

TEST(PaperFujinoTable2, UnstableShipIndicesFromDerivatives) {
  // N'r = -2.30e-3: printed T1' = -11.78, T2' = 0.484, T3' = 0.895, K' = -6.20 (0.5 %).
  auto d = nomoto::load_derivatives(nomoto::test::ship_path("fujino_table2_unstable_derivatives.toml"));
  auto ix = nomoto::indices_from_derivatives(d);
  auto o = oracle("FM_T2_unstable_T1T2")["expected"];
  EXPECT_NEAR(ix.T1, o["T1"].get<double>(), 1e-9 * 11.8);
  EXPECT_NEAR(ix.T2, o["T2"].get<double>(), 1e-9);
  EXPECT_NEAR(ix.T1, -11.78, 0.005 * 11.78);
  EXPECT_NEAR(ix.T2, 0.484, 0.005 * 0.484);
  EXPECT_NEAR(ix.K, -6.20, 0.005 * 6.20);
  auto b = oracle("FM_T2_rudder_backsolve")["expected"];
  EXPECT_NEAR(ix.K, b["unstable_K_pred"].get<double>(), 1e-6 * 6.2);
  // T3' does not depend on N'r in this model: 0.893, so the printed 0.895 is within 0.5 % only.
  EXPECT_NEAR(ix.T3, 0.893, 1e-9);
  EXPECT_NEAR(ix.T3, 0.895, 0.005 * 0.895);
}

TEST(PaperFujinoTable2, IndicesSatisfyTheEliminatedEquation) {
  // Nomoto 1957 sec 1.1: T1'T2' and T1'+T2' are the s^2 and s coefficients of det(Ms+N)/det(N).
  auto d = nomoto::load_derivatives(nomoto::test::ship_path("fujino_table2_stable_derivatives.toml"));
  auto ix = nomoto::indices_from_derivatives(d);
  auto o = oracle("FM_T2_stable_T1T2")["expected"];
  EXPECT_NEAR(ix.T1 * ix.T2, o["T1T2"].get<double>(), 1e-9);
  EXPECT_NEAR(ix.T1 + ix.T2, o["T1pT2"].get<double>(), 1e-9);
}

TEST(PaperFujinoTable2, BadDerivativeFilesNameTheField) {
  const std::string p = (std::filesystem::temp_directory_path() / "nomoto_bad_deriv.toml").string();
  {
    std::ofstream f(p);
    f << "m_my = 26.2\nY_beta = 20.0\n";
  }
  try {
    nomoto::load_derivatives(p);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("missing derivative"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(p), std::string::npos) << e.what();
  }
}
