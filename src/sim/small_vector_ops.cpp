#include "small_vector_ops.hpp"

#include <nvector/nvector_serial.h>

#include <cmath>

namespace nomoto::sundials {
namespace {

template <int N>
void combine(int nvec, const double* c, N_Vector* X, double* zd) {
  double acc[N];  // (each z_j from the X_ij before any is written: any X_i may be z)
  const double* x0 = NV_DATA_S(X[0]);
  for (int j = 0; j < N; ++j) acc[j] = c[0] * x0[j];
  for (int i = 1; i < nvec; ++i) {
    const double* xi = NV_DATA_S(X[i]);
    for (int j = 0; j < N; ++j) acc[j] += c[i] * xi[j];
  }
  for (int j = 0; j < N; ++j) zd[j] = acc[j];
}
}  // namespace

int small_linear_combination(int nvec, double* c, N_Vector* X, N_Vector z) {
  if (nvec < 1) return -1;
  const sunindextype n = NV_LENGTH_S(z);
  double* zd = NV_DATA_S(z);
  if (n == 3) combine<3>(nvec, c, X, zd);
  else if (n == 2) combine<2>(nvec, c, X, zd);
  else if (n == 4) combine<4>(nvec, c, X, zd);
  else
    for (sunindextype j = 0; j < n; ++j) {
      double acc = c[0] * NV_DATA_S(X[0])[j];
      for (int i = 1; i < nvec; ++i) acc += c[i] * NV_DATA_S(X[i])[j];
      zd[j] = acc;
    }
  return 0;
}
void small_scale(double c, N_Vector x, N_Vector z) {
  const sunindextype n = NV_LENGTH_S(z);
  const double* xd = NV_DATA_S(x);
  double* zd = NV_DATA_S(z);
  for (sunindextype j = 0; j < n; ++j) zd[j] = c * xd[j];
}
double small_wrms_norm(N_Vector x, N_Vector w) {
  const sunindextype n = NV_LENGTH_S(x);
  const double *xd = NV_DATA_S(x), *wd = NV_DATA_S(w);
  double sum = 0.0;
  for (sunindextype j = 0; j < n; ++j) {
    const double p = xd[j] * wd[j];
    sum += p * p;
  }
  return std::sqrt(sum / static_cast<double>(n));
}

void use_small_vector_ops(N_Vector v) {
  v->ops->nvlinearcombination = &small_linear_combination;
  v->ops->nvscale = &small_scale;
  v->ops->nvwrmsnorm = &small_wrms_norm;
}

}  // namespace nomoto::sundials
