#pragma once
// The fit's fast path for models linear in their state (nomoto1, nomoto2,
// + rudder_bias; no cubic, no speed dependence, no rate limit, no delay):
// with the recorded rudder interpolated linearly between samples (the same
// first-order hold the CVODES path integrates), the state at the next sample
// is exactly
//   x_{k+1} = Phi x_k + G_u (u_k + b) + G_v (u_{k+1} - u_k) / h,
// Phi, G_u, G_v from one matrix exponential of the augmented system (Van
// Loan): exp([[A, B, 0], [0, 0, 1], [0, 0, 0]] h). Sensitivities come from
// forward-mode dual numbers carried through the exponential and the
// recurrence: exact derivatives, no difference quotients. Private to the fit.
#include <array>
#include <cmath>
#include <vector>

namespace nomoto::linear_fit {

/// A number with its derivatives with respect to up to N parameters.
template <int N>
struct Dual {
  double v = 0.0;
  std::array<double, N> d{};
  Dual() = default;
  Dual(double x) : v(x) {}  // NOLINT: a constant
  static Dual var(double x, int i) {
    Dual r(x);
    r.d[i] = 1.0;
    return r;
  }
};
template <int N>
inline Dual<N> operator+(const Dual<N>& a, const Dual<N>& b) {
  Dual<N> r(a.v + b.v);
  for (int i = 0; i < N; ++i) r.d[i] = a.d[i] + b.d[i];
  return r;
}
template <int N>
inline Dual<N> operator-(const Dual<N>& a, const Dual<N>& b) {
  Dual<N> r(a.v - b.v);
  for (int i = 0; i < N; ++i) r.d[i] = a.d[i] - b.d[i];
  return r;
}
template <int N>
inline Dual<N> operator-(const Dual<N>& a) {
  Dual<N> r(-a.v);
  for (int i = 0; i < N; ++i) r.d[i] = -a.d[i];
  return r;
}
template <int N>
inline Dual<N> operator*(const Dual<N>& a, const Dual<N>& b) {
  Dual<N> r(a.v * b.v);
  for (int i = 0; i < N; ++i) r.d[i] = a.d[i] * b.v + a.v * b.d[i];
  return r;
}
template <int N>
inline Dual<N> operator/(const Dual<N>& a, const Dual<N>& b) {
  Dual<N> r(a.v / b.v);
  const double ib = 1.0 / b.v;
  for (int i = 0; i < N; ++i) r.d[i] = (a.d[i] - r.v * b.d[i]) * ib;
  return r;
}
template <int N>
inline Dual<N>& operator+=(Dual<N>& a, const Dual<N>& b) {
  a.v += b.v;
  for (int i = 0; i < N; ++i) a.d[i] += b.d[i];
  return a;
}
inline double value(double x) { return x; }
template <int N>
inline double value(const Dual<N>& x) {
  return x.v;
}

/// The yaw equation's coefficients (SI, rad) as numbers of type S.
template <class S>
struct Coefficients {
  bool second = false;
  S K, T1, T2, T3, bias;
};

/// Phi, G_u, G_v of the exact first-order-hold step of length h, state
/// [psi, r] (nomoto1) or [psi, r, z] (nomoto2, z = r' - K T3 (delta + b)/(T1 T2)).
template <class S>
struct Step {
  int n = 2;
  S Phi[3][3];
  S Gu[3], Gv[3];
};

template <class S>
Step<S> discretise(const Coefficients<S>& c, double h) {
  // augmented matrix M (n + 2 square): [[A, B, 0], [0, 0, 1], [0, 0, 0]] h
  const int n = c.second ? 3 : 2, m = n + 2;
  S M[5][5];
  for (auto& row : M)
    for (auto& e : row) e = S(0.0);
  M[0][1] = S(h);
  if (!c.second) {
    M[1][1] = -S(h) / c.T1;
    M[1][n] = c.K / c.T1 * S(h);
  } else {
    const S t1t2 = c.T1 * c.T2, c3 = c.K * c.T3 / t1t2;
    M[1][2] = S(h);
    M[1][n] = c3 * S(h);
    M[2][1] = -S(h) / t1t2;
    M[2][2] = -(c.T1 + c.T2) / t1t2 * S(h);
    M[2][n] = (c.K - (c.T1 + c.T2) * c3) / t1t2 * S(h);
  }
  M[n][n + 1] = S(1.0);  // u' = v h (v = du/h, already times h)
  // scaling and squaring with a Taylor series of degree 14
  double norm = 0;
  for (int i = 0; i < m; ++i) {
    double s = 0;
    for (int j = 0; j < m; ++j) s += std::abs(value(M[i][j]));
    norm = std::max(norm, s);
  }
  int squarings = 0;
  while (norm > 0.25) norm *= 0.5, ++squarings;
  const double scale = std::ldexp(1.0, -squarings);
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < m; ++j) M[i][j] = M[i][j] * S(scale);
  S E[5][5], T[5][5], tmp[5][5];
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < m; ++j) E[i][j] = T[i][j] = S(i == j ? 1.0 : 0.0);
  for (int k = 1; k <= 14; ++k) {
    for (int i = 0; i < m; ++i)
      for (int j = 0; j < m; ++j) {
        S acc(0.0);
        for (int l = 0; l < m; ++l) acc += T[i][l] * M[l][j];
        tmp[i][j] = acc * S(1.0 / k);
      }
    for (int i = 0; i < m; ++i)
      for (int j = 0; j < m; ++j) T[i][j] = tmp[i][j], E[i][j] += T[i][j];
  }
  for (int s = 0; s < squarings; ++s) {
    for (int i = 0; i < m; ++i)
      for (int j = 0; j < m; ++j) {
        S acc(0.0);
        for (int l = 0; l < m; ++l) acc += E[i][l] * E[l][j];
        tmp[i][j] = acc;
      }
    for (int i = 0; i < m; ++i)
      for (int j = 0; j < m; ++j) E[i][j] = tmp[i][j];
  }
  Step<S> st;
  st.n = n;
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) st.Phi[i][j] = E[i][j];
    st.Gu[i] = E[i][n];
    st.Gv[i] = E[i][n + 1];  // multiplies du = u_{k+1} - u_k (v h)
  }
  return st;
}

/// Runs the recurrence over samples [a, b) from x (the state at sample a),
/// with the rudder u (rad) at the samples (numbers, or duals where the input
/// depends on a parameter: a delayed rudder); calls out(i, x) at each sample.
template <class S, class U, class Out>
void run(const Step<S>& st, const S& bias, const std::vector<U>& u, size_t a, size_t b, S* x, Out&& out) {
  const int n = st.n;
  for (size_t i = a; i < b; ++i) {
    out(i, x);
    if (i + 1 >= b) break;
    const S ui = S(u[i]) + bias, du = S(u[i + 1] - u[i]);
    S nx[3];
    for (int r = 0; r < n; ++r) {
      S acc = st.Gu[r] * ui + st.Gv[r] * du;
      for (int c = 0; c < n; ++c) acc += st.Phi[r][c] * x[c];
      nx[r] = acc;
    }
    for (int r = 0; r < n; ++r) x[r] = nx[r];
  }
}

}  // namespace nomoto::linear_fit
