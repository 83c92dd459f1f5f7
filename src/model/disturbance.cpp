#include "nomoto/core/format.hpp"
#include "nomoto/core/units.hpp"
#include "nomoto/model/disturbance.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace nomoto {

/// White noise per control tick, drawn forward on demand (the sensors'
/// noise): sample k is sigma times the k-th standard normal of the seed.
struct Disturbance::Stream {
  double sigma = 0.0;
  std::mt19937_64 gen;
  std::normal_distribution<double> normal{0.0, 1.0};
  std::vector<double> y;  // the samples drawn so far

  Stream(uint64_t seed, double s) : sigma(s), gen(seed) {}
  double at(size_t k) {
    while (y.size() <= k) y.push_back(sigma * normal(gen));
    return y[k];
  }
};

/// A sum of N sinusoids, sum a cos(w_i t + phi_i), with equal amplitudes
/// a = sigma sqrt(2 / N) (variance sigma^2) at frequencies drawn one in each
/// of N slices of equal energy of the process's spectrum (the inverse of its
/// cumulative spectrum at (i + U_i) / N, U_i uniform: stratified, so no two
/// runs of a seed share a period and no frequency repeats), with seeded
/// phases. Band-limited and smooth: the path the ship's integrator reads has
/// no kink (a Gauss-Markov process drawn on a grid and interpolated had one
/// every grid step, and its white forcing made it rough: CVODES took 790,000
/// steps for an hour in waves). Drawn on a grid of h by rotating each
/// component's phasor (value and slope at each grid point), and read as the
/// cubic Hermite interpolant of those values and slopes; drawn forward as
/// far as it is read, so that the path is the same whatever the duration.
struct Disturbance::Harmonics {
  double h = 0.1;
  std::vector<double> a, aw, zr, zi, rr, ri;  // amplitude, amplitude x omega, phasor, its rotation per grid step
  std::vector<double> v, dv;                  // value and slope at the grid points drawn so far

  /// Components at the frequencies `omega_of(u)` of the slices (u in (0, 1)).
  template <class F>
  Harmonics(uint64_t seed, double sigma, double grid, int n, const F& omega_of) : h(grid) {
    std::mt19937_64 gen(seed);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    const double amp = sigma * std::sqrt(2.0 / n);
    for (int i = 0; i < n; ++i) {
      const double w = omega_of((i + unit(gen)) / n), phase = 2 * M_PI * unit(gen);
      a.push_back(amp), aw.push_back(amp * w);
      zr.push_back(std::cos(phase)), zi.push_back(std::sin(phase));
      rr.push_back(std::cos(w * h)), ri.push_back(std::sin(w * h));
    }
  }
  void draw_to(size_t k) {
    const size_t n = a.size();
    while (v.size() <= k) {
      double s = 0, ds = 0;
      for (size_t i = 0; i < n; ++i) {  // (the sums in order: the same digits whatever the compiler)
        s += a[i] * zr[i];
        ds -= aw[i] * zi[i];
      }
      // the rotation apart: no sum runs through it, so it is vectorised
      double* __restrict pr = zr.data();
      double* __restrict pi = zi.data();
      const double* __restrict cr = rr.data();
      const double* __restrict ci = ri.data();
      for (size_t i = 0; i < n; ++i) {
        const double nr = pr[i] * cr[i] - pi[i] * ci[i], ni = pr[i] * ci[i] + pi[i] * cr[i];
        pr[i] = nr, pi[i] = ni;
      }
      v.push_back(s), dv.push_back(ds);
    }
  }
  double at(double t) {
    const double u = t > 0.0 ? t / h : 0.0;
    const size_t k = static_cast<size_t>(u);
    draw_to(k + 1);
    const double w = u - static_cast<double>(k), w2 = w * w, w3 = w2 * w;
    return (2 * w3 - 3 * w2 + 1) * v[k] + (w3 - 2 * w2 + w) * h * dv[k] + (-2 * w3 + 3 * w2) * v[k + 1] +
           (w3 - w2) * h * dv[k + 1];
  }
};

namespace {
constexpr int kHarmonics = 128;     // components a process
constexpr double kWaveCut = 10.0;   // waves: the band kept, (0, 10 omega] (98.7 % of the variance at zeta 0.1)
constexpr double kGustCut = 50.0;   // gusts: (0, 50 / tau] (98.7 % of the variance)

/// The inverse of the wave filter's cumulative spectrum on (0, kWaveCut omega]:
/// S(w) = w^2 / ((omega^2 - w^2)^2 + (2 zeta omega w)^2), tabulated.
struct WaveQuantiles {
  std::vector<double> w, cdf;
  WaveQuantiles(double omega, double zeta) {
    const int m = 8192;
    const double top = kWaveCut * omega;
    auto S = [&](double x) { return x * x / (std::pow(omega * omega - x * x, 2) + std::pow(2 * zeta * omega * x, 2)); };
    w.push_back(0.0), cdf.push_back(0.0);
    for (int i = 1; i <= m; ++i) {
      const double x = top * i / m, x0 = w.back();
      w.push_back(x), cdf.push_back(cdf.back() + 0.5 * (S(x0) + S(x)) * (x - x0));
    }
    for (double& c : cdf) c /= cdf.back();
  }
  double operator()(double u) const {
    const size_t j = static_cast<size_t>(std::upper_bound(cdf.begin(), cdf.end(), u) - cdf.begin());
    if (j >= cdf.size()) return w.back();
    const double f = (u - cdf[j - 1]) / (cdf[j] - cdf[j - 1]);
    return w[j - 1] + f * (w[j] - w[j - 1]);
  }
};
}  // namespace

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
  // the seaway and the wind act as a rudder angle added to the rudder's: say so
  const int forces = (wave_rms_deg > 0) + (steady_deg != 0) + (gust_rms_deg > 0);
  if (forces > 0) o << (forces > 1 ? ", as equivalent rudder angles" : " as an equivalent rudder angle");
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
    double v = NAN;
    if (!parse_decimal(val, &v))  // (the one parser: no hex, nan, inf)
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
  // waves: the spectrum of the linear wave filter K s / (s^2 + 2 zeta omega s + omega^2)
  if (s.wave_rms_deg > 0)
    wave_ = std::make_shared<Harmonics>(seeds[0], s.wave_rms_deg * kRad, h, kHarmonics,
                                        WaveQuantiles(s.wave_omega_radps, s.wave_zeta));
  // gusts: a first-order Gauss-Markov spectrum 1 / (1 + (w tau)^2), whose cumulative is (2 / pi) atan(w tau)
  if (s.gust_rms_deg > 0) {
    const double tau = s.gust_tau_s, top = std::atan(kGustCut);
    gust_ = std::make_shared<Harmonics>(seeds[1], s.gust_rms_deg * kRad, h, kHarmonics,
                                        [&](double u) { return std::tan(u * top) / tau; });
  }
  // sensor noise: white per tick
  hnoise_ = std::make_shared<Stream>(seeds[2], s.heading_noise_deg * kRad);
  rnoise_ = std::make_shared<Stream>(seeds[3], s.yaw_rate_noise_degps * kRad);
}

double Disturbance::wave(double t) const { return wave_ ? wave_->at(t) : 0.0; }
double Disturbance::wind(double t) const { return sea_.steady_deg * kRad + (gust_ ? gust_->at(t) : 0.0); }
double Disturbance::heading_noise(long k) const {
  return sea_.heading_noise_deg > 0 && k >= 0 ? hnoise_->at(static_cast<size_t>(k)) : 0.0;
}
double Disturbance::yaw_rate_noise(long k) const {
  return sea_.yaw_rate_noise_degps > 0 && k >= 0 ? rnoise_->at(static_cast<size_t>(k)) : 0.0;
}

}  // namespace nomoto
