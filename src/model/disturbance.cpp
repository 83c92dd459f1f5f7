#include "nomoto/core/units.hpp"
#include "nomoto/model/disturbance.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace nomoto {
namespace {

/// exp(M) of a real 2x2 matrix (row-major m[4]), by its eigenvalues.
void expm2(const double m[4], double e[4]) {
  const double s = 0.5 * (m[0] + m[3]);
  const double det = (m[0] - s) * (m[3] - s) - m[1] * m[2];  // of M - s I
  const double disc = -det;                                  // q^2
  double c, f;
  if (disc > 1e-300) {
    const double q = std::sqrt(disc);
    c = std::cosh(q), f = std::sinh(q) / q;
  } else if (disc < -1e-300) {
    const double q = std::sqrt(-disc);
    c = std::cos(q), f = std::sin(q) / q;
  } else {
    c = 1.0, f = 1.0;
  }
  const double es = std::exp(s);
  e[0] = es * (c + f * (m[0] - s));
  e[1] = es * f * m[1];
  e[2] = es * f * m[2];
  e[3] = es * (c + f * (m[3] - s));
}
}  // namespace

/// A discretised Gauss-Markov process drawn forward on demand: x_{k+1} = Phi
/// x_k + L n_k (n standard normal, L L' the discrete noise covariance), output
/// y_k = c' x_k, started from the stationary distribution.
struct Disturbance::Stream {
  int n = 0;                 // state dimension, 1 or 2
  double phi[4]{}, L[4]{}, c[2]{}, x[2]{};
  std::mt19937_64 gen;
  std::normal_distribution<double> normal{0.0, 1.0};
  double sd0[2]{};           // stationary standard deviation of each state: the draw at t = 0
  std::vector<double> y;     // output at the grid points drawn so far

  Stream(uint64_t seed) : gen(seed) {}
  double at(size_t k) {
    while (y.size() <= k) {
      if (y.empty()) {
        for (int i = 0; i < n; ++i) x[i] = sd0[i] * normal(gen);
      } else {
        const double n0 = normal(gen), n1 = n == 2 ? normal(gen) : 0.0;
        double nx[2];
        if (n == 2) {
          nx[0] = phi[0] * x[0] + phi[1] * x[1] + L[0] * n0;
          nx[1] = phi[2] * x[0] + phi[3] * x[1] + L[2] * n0 + L[3] * n1;
        } else {
          nx[0] = phi[0] * x[0] + L[0] * n0;
        }
        x[0] = nx[0], x[1] = n == 2 ? nx[1] : 0.0;
      }
      y.push_back(c[0] * x[0] + (n == 2 ? c[1] * x[1] : 0.0));
    }
    return y[k];
  }
  /// Linear interpolation on the grid of h.
  double interp(double t, double h) {
    if (!(t > 0.0)) return at(0);
    const double u = t / h;
    const size_t k = static_cast<size_t>(u);
    const double w = u - static_cast<double>(k);
    const double a = at(k);
    return w == 0.0 ? a : a + w * (at(k + 1) - a);
  }
};

std::string SeaState::check() const {
  std::ostringstream o;
  auto bad = [&](const char* field, double v, const char* rule) {
    o << field << " = " << v << ": must be " << rule;
    return o.str();
  };
  auto finite = [](double v) { return std::isfinite(v); };
  if (!(wave_rms_deg >= 0.0 && wave_rms_deg <= 90.0)) return bad("sea rms_deg", wave_rms_deg, "in [0, 90] deg");
  if (!(wave_omega_radps > 0.0 && wave_omega_radps <= 100.0))
    return bad("sea omega", wave_omega_radps, "in (0, 100] rad/s");
  if (!(wave_zeta > 0.0 && wave_zeta <= 10.0)) return bad("sea zeta", wave_zeta, "in (0, 10]");
  if (!(finite(steady_deg) && std::abs(steady_deg) <= 90.0)) return bad("wind steady_deg", steady_deg, "within +-90 deg");
  if (!(gust_rms_deg >= 0.0 && gust_rms_deg <= 90.0)) return bad("wind gust_rms_deg", gust_rms_deg, "in [0, 90] deg");
  if (!(gust_tau_s > 0.0 && gust_tau_s <= 1e6)) return bad("wind gust_tau_s", gust_tau_s, "in (0, 1e6] s");
  if (!(heading_noise_deg >= 0.0 && heading_noise_deg <= 90.0))
    return bad("sensor_noise heading_deg", heading_noise_deg, "in [0, 90] deg");
  if (!(yaw_rate_noise_degps >= 0.0 && yaw_rate_noise_degps <= 90.0))
    return bad("sensor_noise yaw_rate_degps", yaw_rate_noise_degps, "in [0, 90] deg/s");
  return "";
}

std::string SeaState::describe() const {
  std::ostringstream o;
  const char* sep = "";
  if (wave_rms_deg > 0) {
    o << "waves " << wave_rms_deg << " deg RMS at " << wave_omega_radps << " rad/s (zeta " << wave_zeta << ")";
    sep = ", ";
  }
  if (steady_deg != 0) o << sep << "steady " << steady_deg << " deg", sep = ", ";
  if (gust_rms_deg > 0) o << sep << "gusts " << gust_rms_deg << " deg RMS, tau " << gust_tau_s << " s", sep = ", ";
  if (heading_noise_deg > 0) o << sep << "heading noise " << heading_noise_deg << " deg", sep = ", ";
  if (yaw_rate_noise_degps > 0) o << sep << "yaw-rate noise " << yaw_rate_noise_degps << " deg/s", sep = ", ";
  if (!any()) return "calm";
  o << "; seed " << seed;
  return o.str();
}

namespace {
struct Field {
  const char* name;
  double* v;
};
/// The keys of one group and where they go; `seed` stands in for SeaState::seed.
std::vector<Field> fields(SeaState& s, const std::string& group, double* seed) {
  if (group == "sea") return {{"rms_deg", &s.wave_rms_deg}, {"omega", &s.wave_omega_radps}, {"zeta", &s.wave_zeta}, {"seed", seed}};
  if (group == "wind") return {{"steady_deg", &s.steady_deg}, {"gust_rms_deg", &s.gust_rms_deg}, {"gust_tau_s", &s.gust_tau_s}};
  if (group == "sensor_noise") return {{"heading_deg", &s.heading_noise_deg}, {"yaw_rate_degps", &s.yaw_rate_noise_degps}};
  throw std::invalid_argument("unknown disturbance group '" + group + "'");
}
std::string allowed(const std::vector<Field>& f) {
  std::string a;
  for (const auto& k : f) a += std::string(a.empty() ? "" : ", ") + k.name;
  return a;
}
double* find(const std::vector<Field>& f, const std::string& name) {
  for (const auto& k : f)
    if (name == k.name) return k.v;
  return nullptr;
}
/// The seed back into its field (a whole number), then the whole state checked.
void finish(SeaState& s, double seed) {
  if (!(seed >= 0 && seed <= 9.007e15 && seed == std::floor(seed)))
    throw std::invalid_argument("--sea seed = " + std::to_string(seed) + ": must be a whole number >= 0");
  s.seed = static_cast<uint64_t>(seed);
  const std::string err = s.check();
  if (!err.empty()) throw std::invalid_argument(err);
}
}  // namespace

void set_sea_field(SeaState& s, const std::string& group, const std::string& key, double value) {
  double seed = static_cast<double>(s.seed);
  const auto f = fields(s, group, &seed);
  double* v = find(f, key);
  if (!v) throw std::invalid_argument("--" + group + " key '" + key + "': KEY one of " + allowed(f));
  if (!std::isfinite(value)) throw std::invalid_argument("--" + group + " " + key + ": not a finite number");
  *v = value;
  finish(s, seed);
}

void apply_sea_spec(SeaState& s, const std::string& group, const std::string& spec) {
  double seed = static_cast<double>(s.seed);
  const auto f = fields(s, group, &seed);
  std::stringstream in(spec);
  std::string item;
  while (std::getline(in, item, ',')) {
    if (item.empty()) continue;
    const auto eq = item.find('=');
    const std::string name = item.substr(0, eq);
    double* target = find(f, name);
    if (eq == std::string::npos || !target)
      throw std::invalid_argument("--" + group + " '" + item + "': expected KEY=VALUE with KEY one of " + allowed(f));
    const std::string val = item.substr(eq + 1);
    size_t used = 0;
    double v = NAN;
    try {
      v = std::stod(val, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != val.size() || val.empty() || !std::isfinite(v))
      throw std::invalid_argument("--" + group + " " + name + " = '" + val + "': not a finite number");
    *target = v;
  }
  finish(s, seed);
}

Disturbance::Disturbance(const SeaState& s, double h) : sea_(s), h_(h) {
  const std::string err = s.check();
  if (!err.empty()) throw std::invalid_argument(err);
  if (!(h > 0.0)) throw std::invalid_argument("disturbance grid h must be > 0");
  // independent streams per part, from the one seed
  std::seed_seq seq{static_cast<uint32_t>(s.seed), static_cast<uint32_t>(s.seed >> 32), 0x6e6f6du};
  uint64_t seeds[4];
  {
    uint32_t w[8];
    seq.generate(w, w + 8);
    for (int i = 0; i < 4; ++i) seeds[i] = (static_cast<uint64_t>(w[2 * i]) << 32) | w[2 * i + 1];
  }
  // waves: x1' = x2, x2' = -w^2 x1 - 2 z w x2 + n(t) (unit intensity); y = K_w x2
  wave_ = std::make_shared<Stream>(seeds[0]);
  {
    Stream& st = *wave_;
    const double w = s.wave_omega_radps, z = s.wave_zeta;
    st.n = 2;
    const double m[4] = {0.0, h, -w * w * h, -2 * z * w * h};
    expm2(m, st.phi);
    // stationary covariance P = diag(1 / (4 z w^3), 1 / (4 z w)); Qd = P - Phi P Phi'
    const double p0 = 1.0 / (4 * z * w * w * w), p1 = 1.0 / (4 * z * w);
    const double* F = st.phi;
    const double q00 = p0 - (F[0] * F[0] * p0 + F[1] * F[1] * p1);
    const double q01 = -(F[0] * F[2] * p0 + F[1] * F[3] * p1);
    const double q11 = p1 - (F[2] * F[2] * p0 + F[3] * F[3] * p1);
    const double l00 = std::sqrt(std::max(q00, 0.0));
    const double l10 = l00 > 0 ? q01 / l00 : 0.0;
    const double l11 = std::sqrt(std::max(q11 - l10 * l10, 0.0));
    st.L[0] = l00, st.L[1] = 0.0, st.L[2] = l10, st.L[3] = l11;
    st.c[0] = 0.0;
    st.c[1] = s.wave_rms_deg * kRad * std::sqrt(4 * z * w);
    st.sd0[0] = std::sqrt(p0), st.sd0[1] = std::sqrt(p1);
  }
  // gusts: g' = -g / tau + noise, stationary RMS sigma; wind = steady + g
  gust_ = std::make_shared<Stream>(seeds[1]);
  {
    Stream& st = *gust_;
    const double a = std::exp(-h / s.gust_tau_s), sigma = s.gust_rms_deg * kRad;
    st.n = 1;
    st.phi[0] = a;
    st.L[0] = sigma * std::sqrt(1.0 - a * a);
    st.c[0] = 1.0;
    st.sd0[0] = sigma;
  }
  // sensor noise: white per tick (a "process" with Phi = 0)
  auto white = [](uint64_t seed, double sigma) {
    auto st = std::make_shared<Stream>(seed);
    st->n = 1;
    st->phi[0] = 0.0;
    st->L[0] = sigma;
    st->c[0] = 1.0;
    st->sd0[0] = sigma;
    return st;
  };
  hnoise_ = white(seeds[2], s.heading_noise_deg * kRad);
  rnoise_ = white(seeds[3], s.yaw_rate_noise_degps * kRad);
}

double Disturbance::wave(double t) const { return sea_.wave_rms_deg > 0 ? wave_->interp(t, h_) : 0.0; }
double Disturbance::wind(double t) const {
  return sea_.steady_deg * kRad + (sea_.gust_rms_deg > 0 ? gust_->interp(t, h_) : 0.0);
}
double Disturbance::heading_noise(long k) const {
  return sea_.heading_noise_deg > 0 && k >= 0 ? hnoise_->at(static_cast<size_t>(k)) : 0.0;
}
double Disturbance::yaw_rate_noise(long k) const {
  return sea_.yaw_rate_noise_degps > 0 && k >= 0 ? rnoise_->at(static_cast<size_t>(k)) : 0.0;
}

}  // namespace nomoto
