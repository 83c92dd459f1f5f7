#include "linear.hpp"

#include <cmath>
#include <stdexcept>

namespace nomoto::watch_detail {

Linear linearise(const Model& m, const std::vector<double>& p, double speed_mps) {
  const auto c = m.coefficients(p, Signals{speed_mps, 0.0}, ModelContext{speed_mps});
  const int n = m.num_states();
  auto f = [&](const Vec& y, double d) {
    Vec out(n);
    m.yaw_rhs(c, p.data(), d, y.data(), out.data());
    return out;
  };
  const Vec zero = Vec::Zero(n);
  Linear l;
  l.A.resize(n, n);
  l.f0 = f(zero, 0.0);
  const double h = 1e-6;
  for (int j = 0; j < n; ++j) {
    Vec e = zero;
    e[j] = h;
    l.A.col(j) = (f(e, 0.0) - f(-e, 0.0)) / (2 * h);
  }
  l.B = (f(zero, h) - f(zero, -h)) / (2 * h);
  if (!l.A.allFinite() || !l.B.allFinite() || !l.f0.allFinite())
    throw std::invalid_argument("the model " + m.spec() + " cannot be linearised at rest (a non-finite yaw equation)");
  return l;
}

namespace {
Mat expm(const Mat& M) {
  // scaling and squaring with a Taylor series (the matrices are small and their norms modest)
  const double norm = M.cwiseAbs().rowwise().sum().maxCoeff();
  int s = norm > 0.5 ? static_cast<int>(std::ceil(std::log2(norm / 0.5))) : 0;
  const Mat X = M / std::ldexp(1.0, s);
  Mat E = Mat::Identity(M.rows(), M.cols()), term = E;
  for (int k = 1; k <= 14; ++k) {
    term = term * X / k;
    E += term;
  }
  for (; s > 0; --s) E = E * E;
  return E;
}
}  // namespace

Discrete discretise(const Linear& l, double dt) {
  const int n = static_cast<int>(l.A.rows());
  Mat M = Mat::Zero(n + 2, n + 2);
  M.topLeftCorner(n, n) = l.A;
  M.block(0, n, n, 1) = l.B;
  M.block(0, n + 1, n, 1) = l.f0;
  const Mat E = expm(M * dt);
  Discrete d;
  d.Ad = E.topLeftCorner(n, n);
  d.Bd = E.block(0, n, n, 1);
  d.cd = E.block(0, n + 1, n, 1);
  return d;
}

}  // namespace nomoto::watch_detail
