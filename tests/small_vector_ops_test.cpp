// ARKODE's busiest vector operations for the ship's short state
// (src/sim/small_vector_ops.hpp) against N_VSerial's own: the same digits,
// bit for bit, on random vectors of 1-6 numbers, with the output aliasing an
// input as ARKODE does (z = X[0], and z = a later X[i]).
#include <gtest/gtest.h>

#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>

#include <cstring>
#include <random>
#include <vector>

#include "../src/sim/small_vector_ops.hpp"

using namespace nomoto::sundials;

namespace {
bool same_bits(N_Vector a, N_Vector b) {
  return std::memcmp(N_VGetArrayPointer(a), N_VGetArrayPointer(b), sizeof(double) * N_VGetLength(a)) == 0;
}
}  // namespace

TEST(SmallVectorOps, EqualNVSerialsBitForBit) {
  SUNContext ctx = nullptr;
#if SUNDIALS_VERSION_MAJOR >= 7
  ASSERT_EQ(SUNContext_Create(SUN_COMM_NULL, &ctx), 0);
#else
  ASSERT_EQ(SUNContext_Create(nullptr, &ctx), 0);
#endif
  std::mt19937_64 g(11);
  std::uniform_real_distribution<double> u(-1, 1);
  std::uniform_int_distribution<int> ex(-30, 30);
  auto value = [&] { return std::ldexp(u(g), ex(g)); };
  for (int trial = 0; trial < 2000; ++trial) {
    const int n = 1 + trial % 6, nvec = 1 + (trial / 6) % 7;
    std::vector<N_Vector> X, Y;  // X for ours, Y (copies) for N_VSerial's
    for (int i = 0; i < nvec; ++i) {
      X.push_back(N_VNew_Serial(n, ctx));
      for (int j = 0; j < n; ++j) N_VGetArrayPointer(X.back())[j] = value();
      Y.push_back(N_VClone(X.back()));
      N_VScale_Serial(1.0, X.back(), Y.back());
    }
    std::vector<double> c(nvec);
    for (double& ci : c) ci = trial % 5 == 0 ? 1.0 : value();  // (1: N_VSerial's special cases)
    N_Vector z = N_VClone(X[0]), zs = N_VClone(X[0]);
    ASSERT_EQ(small_linear_combination(nvec, c.data(), X.data(), z), 0);
    ASSERT_EQ(N_VLinearCombination_Serial(nvec, c.data(), Y.data(), zs), 0);
    EXPECT_TRUE(same_bits(z, zs)) << "n " << n << ", nvec " << nvec;
    // in place, z = X[0] (ARKODE's y + h sum b_i k_i)
    ASSERT_EQ(small_linear_combination(nvec, c.data(), X.data(), X[0]), 0);
    ASSERT_EQ(N_VLinearCombination_Serial(nvec, c.data(), Y.data(), Y[0]), 0);
    EXPECT_TRUE(same_bits(X[0], Y[0])) << "in place, n " << n << ", nvec " << nvec;
    const double a = value();
    small_scale(a, X[nvec - 1], z);
    N_VScale_Serial(a, Y[nvec - 1], zs);
    EXPECT_TRUE(same_bits(z, zs));
    small_scale(a, z, z);
    N_VScale_Serial(a, zs, zs);
    EXPECT_TRUE(same_bits(z, zs));
    const double ours = small_wrms_norm(X[0], z), theirs = N_VWrmsNorm_Serial(Y[0], zs);
    EXPECT_EQ(std::memcmp(&ours, &theirs, sizeof ours), 0) << ours << " vs " << theirs;
    for (auto* v : X) N_VDestroy(v);
    for (auto* v : Y) N_VDestroy(v);
    N_VDestroy(z);
    N_VDestroy(zs);
  }
  SUNContext_Free(&ctx);
}
