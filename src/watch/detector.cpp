#include "nomoto/watch/detector.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>

#include "linear.hpp"
#include "nomoto/core/units.hpp"
#include "nomoto/ident/fit.hpp"
#include "nomoto/pilot/laws.hpp"

namespace nomoto {
using watch_detail::Discrete;
using watch_detail::Linear;
using watch_detail::Mat;
using watch_detail::Vec;

double cusum_arl0(double h, double k) {
  const double b = h + 1.166, x = 2 * k * b;
  return (std::exp(x) - x - 1) / (2 * k * k);
}

double cusum_threshold(double false_alarms_per_day, double k, int tests, double block_s) {
  if (!(false_alarms_per_day > 0 && std::isfinite(false_alarms_per_day)))
    throw std::invalid_argument("false alarms per day (--false-alarms-per-day) must be > 0");
  const double arl = tests * (86400.0 / block_s) / false_alarms_per_day;
  double lo = 0.0, hi = 200.0;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (cusum_arl0(mid, k) < arl ? lo : hi) = mid;
  }
  return hi;
}

namespace {
/// 1 + 2 sum_l (1 - l/(L+1)) rho_l of component i of `w` (zero mean), over
/// lags to 60 s, within [1, 9].
double long_run_factor(const std::vector<Vec>& w, int i, double block_s) {
  const size_t lags = std::max<size_t>(1, static_cast<size_t>(std::lround(60.0 / block_s)));
  double den = 0;
  for (const auto& v : w) den += v[i] * v[i];
  if (!(den > 0)) return 1.0;
  double f = 1.0;
  for (size_t l = 1; l <= lags && l < w.size(); ++l) {
    double num = 0;
    for (size_t k = l; k < w.size(); ++k) num += w[k][i] * w[k - l][i];
    f += 2.0 * (1.0 - static_cast<double>(l) / static_cast<double>(lags + 1)) * num / den;
  }
  return std::clamp(f, 1.0, 9.0);
}

/// A candidate's direction: its parameter's effect on the discrete model
/// (per unit of the parameter), and whether it acts on the measurement (a delay).
struct Direction {
  std::string name;
  Linear dl;  ///< d(A, B, f0)/d theta, continuous
  bool delay = false;
};

/// What one sampling interval needs, cached per dt.
struct Step {
  Discrete d;
  std::vector<Discrete> dd;  ///< per direction: d(Ad, Bd, cd)/d theta
  Mat gain, s_inv;            ///< steady Kalman gain, inverse innovation covariance
};
}  // namespace

struct Detector::Impl {
  WatchOptions o;
  bool yaw_rate;
  double speed;
  int n = 2, p = 2;
  Linear lin;
  std::vector<Direction> dirs;
  std::map<long, Step> cache;
  Mat H;
  double r_psi = 0, r_r = 0;  // measurement noise [rad, rad/s]
  // the samples of the first settle_s (the measurement noise is measured on them)
  std::vector<double> buf_t, buf_psi, buf_r, buf_u;
  bool started = false, filtering = false;
  double t0 = 0, t_prev = 0, u_prev = 0, t_warm = 0, t_scores = 0;
  Vec x_post;
  std::vector<Vec> q;  ///< per direction: (I - K H) s - K m of the last sample
  // blocks
  long block = -1;
  Vec zsum, fsum;          ///< the block's scores and information (w' S^-1 w) per direction
  std::vector<Vec> warm, warm_f;  ///< the warm-up's block scores and information
  Vec fb, lr_var;  ///< per direction: the mean information of a block, the long-run variance of its score
  bool ready = false;
  Vec mu, infl;
  Mat chol_inv;
  std::vector<double> cp, cn, cp0, cn0;
  double h = 0;

  void build(const std::string& spec, const std::vector<double>& params) {
    const Model m = Model::parse(spec);
    lin = watch_detail::linearise(m, params, speed);
    n = m.num_states();
    dirs.clear();
    for (const auto& c : candidates(spec, params)) {
      const Model cm = Model::parse(c.spec);
      const auto& info = cm.param_info(c.free);
      if (info.role == ParamRole::kDelay && !o.delay_direction) continue;
      Direction d;
      d.name = c.effect;
      d.delay = info.role == ParamRole::kDelay;
      if (!d.delay) {
        const double step = 1e-3 * (info.scale > 0 ? info.scale : std::max(1.0, std::abs(info.typical)));
        auto pp = c.params, pm = c.params;
        pp[c.free] += step;
        pm[c.free] -= step;
        const Linear a = watch_detail::linearise(cm, pp, speed), b = watch_detail::linearise(cm, pm, speed);
        d.dl = {(a.A - b.A) / (2 * step), (a.B - b.B) / (2 * step), (a.f0 - b.f0) / (2 * step)};
      }
      dirs.push_back(d);
    }
    cache.clear();
    q.assign(dirs.size(), Vec::Zero(n));
    if (x_post.size() != n) x_post = Vec::Zero(n);
    H = Mat::Zero(p, n);
    H(0, 0) = 1;
    if (p == 2) H(1, 1) = 1;
  }

  const Step& at(double dt) {
    const long key = std::lround(dt * 1e5);
    auto it = cache.find(key);
    if (it != cache.end()) return it->second;
    Step s;
    s.d = watch_detail::discretise(lin, dt);
    for (const auto& d : dirs) {
      if (d.delay) {
        s.dd.push_back({Mat::Zero(n, n), Vec::Zero(n), Vec::Zero(n)});
        continue;
      }
      const double e = 1.0;  // (the map is linear in the perturbation to first order: central difference)
      const Linear a{lin.A + 1e-4 * e * d.dl.A, lin.B + 1e-4 * d.dl.B, lin.f0 + 1e-4 * d.dl.f0};
      const Linear b{lin.A - 1e-4 * e * d.dl.A, lin.B - 1e-4 * d.dl.B, lin.f0 - 1e-4 * d.dl.f0};
      const Discrete da = watch_detail::discretise(a, dt), db = watch_detail::discretise(b, dt);
      s.dd.push_back({(da.Ad - db.Ad) / 2e-4, (da.Bd - db.Bd) / 2e-4, (da.cd - db.cd) / 2e-4});
    }
    // the steady-state filter: the process noise a white equivalent rudder angle per sample
    const double su = o.process_noise_deg * kRad;
    const Mat Q = s.d.Bd * s.d.Bd.transpose() * su * su + Mat::Identity(n, n) * 1e-14;
    Mat R = Mat::Zero(p, p);
    R(0, 0) = r_psi * r_psi;
    if (p == 2) R(1, 1) = r_r * r_r;
    Mat P = Q * 100;
    Mat S, K;
    for (int i = 0; i < 2000; ++i) {
      S = H * P * H.transpose() + R;
      K = P * H.transpose() * S.inverse();
      const Mat Pp = (Mat::Identity(n, n) - K * H) * P;
      const Mat Pn = s.d.Ad * Pp * s.d.Ad.transpose() + Q;
      const double change = (Pn - P).cwiseAbs().maxCoeff();
      P = Pn;
      if (change <= 1e-12 * P.cwiseAbs().maxCoeff()) break;
    }
    S = H * P * H.transpose() + R;
    s.gain = P * H.transpose() * S.inverse();
    s.s_inv = S.inverse();
    return cache.emplace(key, std::move(s)).first->second;
  }

  void start_filter(double heading, double r, double u) {
    x_post = Vec::Zero(n);
    x_post[0] = heading;
    x_post[1] = r;
    // nomoto2's z: at rest in r' (z follows the rudder)
    if (n == 3 && lin.A(1, 2) != 0)
      x_post[2] = -(lin.A(1, 0) * heading + lin.A(1, 1) * r + lin.B[1] * u + lin.f0[1]) / lin.A(1, 2);
    for (auto& v : q) v = Vec::Zero(n);
  }

  /// One sample through the filter; `score`: the block scores are kept.
  void filter(double t, double psi, double r, double u, bool score) {
    const double dt = t - t_prev;
    if (!(dt > 0)) return;  // (a repeated time: nothing new)
    const Step& s = at(dt);
    const Vec prior = s.d.Ad * x_post + s.d.Bd * u_prev + s.d.cd;
    Vec nu(p);
    nu[0] = wrap_pi(psi - prior[0]);
    if (p == 2) nu[1] = r - prior[1];
    Vec z(static_cast<int>(dirs.size())), f(static_cast<int>(dirs.size()));
    const Vec xdot = lin.A * prior + lin.B * u + lin.f0;
    for (size_t j = 0; j < dirs.size(); ++j) {
      const Discrete& dd = s.dd[j];
      const Vec sj = s.d.Ad * q[j] + dd.Ad * x_post + dd.Bd * u_prev + dd.cd;
      Vec w = H * sj;
      Vec m = Vec::Zero(p);
      if (dirs[j].delay) m = -(H * xdot);  // psi(t - tau) = psi - tau psi'
      w += m;
      z[static_cast<int>(j)] = w.dot(s.s_inv * nu);
      f[static_cast<int>(j)] = w.dot(s.s_inv * w);
      q[j] = sj - s.gain * (H * sj + m);
    }
    x_post = prior + s.gain * nu;
    t_prev = t;
    u_prev = u;
    if (score) add_score(t, z, f);
  }

  void add_score(double t, const Vec& z, const Vec& f) {
    const long b = static_cast<long>(std::floor((t - t_scores) / o.block_s));
    if (b != block) {
      if (block >= 0 && zsum.size() == z.size()) close_block(t_scores + (block + 1) * o.block_s);
      block = b;
      zsum = Vec::Zero(z.size());
      fsum = Vec::Zero(z.size());
    }
    zsum += z;
    fsum += f;
  }

  DetectorStep last;
  void close_block(double t_end) {
    if (!ready) {
      warm.push_back(zsum);
      warm_f.push_back(fsum);
      if (t_end >= t_warm - 1e-9 && warm.size() >= 20) finish_warm_up();
      return;
    }
    const Vec zeta = (chol_inv * (zsum - mu)).cwiseQuotient(infl);
    for (int i = 0; i < zeta.size(); ++i) {
      cp[i] = std::max(0.0, cp[i] + zeta[i] - o.cusum_k);
      cn[i] = std::max(0.0, cn[i] - zeta[i] - o.cusum_k);
      if (cp[i] == 0) cp0[i] = t_end;
      if (cn[i] == 0) cn0[i] = t_end;
      const double st = std::max(cp[i], cn[i]);
      if (st > last.statistic) last.statistic = st;
      if (st > h && !last.alarm) {
        last.alarm = true;
        last.began_s = cp[i] > cn[i] ? cp0[i] : cn0[i];
        last.direction = dirs[static_cast<size_t>(i)].name;
      }
    }
  }

  void finish_warm_up() {
    const int m = static_cast<int>(warm.front().size());
    mu = Vec::Zero(m);
    for (const auto& v : warm) mu += v;
    mu /= static_cast<double>(warm.size());
    Mat C = Mat::Zero(m, m);
    for (const auto& v : warm) C += (v - mu) * (v - mu).transpose();
    C /= static_cast<double>(warm.size() - 1);
    C += Mat::Identity(m, m) * 1e-12 * std::max(1e-300, C.diagonal().maxCoeff());
    const Mat L = Eigen::LLT<Eigen::MatrixXd>(C).matrixL().toDenseMatrix();
    chol_inv = L.inverse();
    // the long-run variance of a sum of blocks: the blocks' autocorrelation
    // to a minute (Bartlett's weights), which a sea's slow envelope needs
    infl = Vec::Ones(m);
    std::vector<Vec> w;
    for (const auto& v : warm) w.push_back(chol_inv * (v - mu));
    for (int i = 0; i < m; ++i) infl[i] = std::sqrt(long_run_factor(w, i, o.block_s));
    // per direction, unwhitened: a block's information and its score's long-run variance
    fb = Vec::Zero(m);
    for (const auto& v : warm_f) fb += v;
    fb /= static_cast<double>(warm_f.size());
    lr_var = Vec::Zero(m);
    std::vector<Vec> raw;
    for (const auto& v : warm) raw.push_back(v - mu);
    for (int i = 0; i < m; ++i) lr_var[i] = C(i, i) * long_run_factor(raw, i, o.block_s);
    ready = true;
    reset_cusums(t_prev);
  }

  void reset_cusums(double t) {
    const size_t m = dirs.size();
    cp.assign(m, 0.0);
    cn.assign(m, 0.0);
    cp0.assign(m, t);
    cn0.assign(m, t);
    h = cusum_threshold(o.false_alarms_per_day, o.cusum_k, 2 * static_cast<int>(m), o.block_s);
  }
};

std::vector<std::string> Detector::directions() const {
  std::vector<std::string> out;
  for (const auto& d : impl_->dirs) out.push_back(d.name);
  return out;
}

Detector::Detector(const std::string& spec, const std::vector<double>& params, const WatchOptions& options,
                   bool yaw_rate, double speed_mps)
    : impl_(std::make_unique<Impl>()) {
  impl_->o = options;
  impl_->yaw_rate = yaw_rate;
  impl_->speed = speed_mps;
  impl_->p = yaw_rate ? 2 : 1;
  if (!(options.block_s > 0) || !(options.warm_up_s > options.settle_s) || !(options.cusum_k > 0))
    throw std::invalid_argument("watch options: block_s > 0, warm_up_s > settle_s and cusum_k > 0");
  impl_->build(spec, params);
  impl_->reset_cusums(0.0);
}

Detector::~Detector() = default;
Detector::Detector(Detector&&) noexcept = default;
Detector& Detector::operator=(Detector&&) noexcept = default;

double Detector::threshold() const { return impl_->h; }

std::array<double, 3> Detector::state_deg() const {
  const Impl& d = *impl_;
  if (!d.filtering) return {NAN, NAN, NAN};
  const Vec xdot = d.lin.A * d.x_post + d.lin.B * d.u_prev + d.lin.f0;
  return {d.x_post[0] * kDeg, d.x_post[1] * kDeg, xdot[1] * kDeg};
}

double Detector::seaway_se(const std::string& effect, double window_s) const {
  const Impl& d = *impl_;
  if (!d.ready || !(window_s > 0)) return NAN;
  for (size_t j = 0; j < d.dirs.size(); ++j) {
    const int i = static_cast<int>(j);
    if (d.dirs[j].name != effect || i >= d.fb.size() || !(d.fb[i] > 0)) continue;
    const double nb = window_s / d.o.block_s;
    const double analytic = std::sqrt(d.lr_var[i]) / (std::sqrt(nb) * d.fb[i]);
    // the spread of the estimate sum z / sum f over the warm-up's windows as long
    const size_t n = std::max<size_t>(1, static_cast<size_t>(std::lround(nb)));
    if (d.warm.size() < n + 10) return analytic;
    std::vector<double> e;
    for (size_t k = 0; k + n <= d.warm.size(); ++k) {
      double z = 0, f = 0;
      for (size_t b = k; b < k + n; ++b) z += d.warm[b][i], f += d.warm_f[b][i];
      if (f > 0) e.push_back(z / f);
    }
    double mean = 0, var = 0;
    for (double v : e) mean += v / static_cast<double>(e.size());
    for (double v : e) var += (v - mean) * (v - mean) / static_cast<double>(e.size() - 1);
    return std::max(analytic, std::sqrt(var));
  }
  return NAN;
}

DetectorStep Detector::step(double t, double heading_deg, double yaw_rate_degps, double rudder_deg) {
  Impl& d = *impl_;
  const double psi = heading_deg * kRad, r = d.yaw_rate ? yaw_rate_degps * kRad : 0.0, u = rudder_deg * kRad;
  d.last = DetectorStep{};
  if (!std::isfinite(psi) || !std::isfinite(r) || !std::isfinite(u)) return d.last;  // a lost sample
  if (!d.started) {
    d.started = true;
    d.t0 = t;
    d.t_warm = t + d.o.warm_up_s;
    d.t_scores = t + d.o.settle_s;
  }
  if (!d.filtering) {
    d.buf_t.push_back(t);
    d.buf_psi.push_back(d.buf_psi.empty() ? psi : d.buf_psi.back() + wrap_pi(psi - d.buf_psi.back()));
    d.buf_r.push_back(r);
    d.buf_u.push_back(u);
    if (t - d.t0 < std::min(d.o.settle_s, 60.0) || d.buf_t.size() < 20) return d.last;
    // the measurement noise: given, else measured on these samples (white-noise level, floored)
    d.r_psi = d.o.heading_noise_deg > 0 ? d.o.heading_noise_deg * kRad : std::max(noise_level(d.buf_psi), 0.005 * kRad);
    d.r_r = d.o.yaw_rate_noise_degps > 0 ? d.o.yaw_rate_noise_degps * kRad
                                         : std::max(d.yaw_rate ? noise_level(d.buf_r) : 0.0, 0.001 * kRad);
    d.filtering = true;
    d.start_filter(d.buf_psi[0], d.buf_r[0], d.buf_u[0]);
    d.t_prev = d.buf_t[0];
    d.u_prev = d.buf_u[0];
    for (size_t i = 1; i < d.buf_t.size(); ++i) d.filter(d.buf_t[i], d.buf_psi[i], d.buf_r[i], d.buf_u[i], false);
    d.buf_t.clear(), d.buf_psi.clear(), d.buf_r.clear(), d.buf_u.clear();
    return d.last;
  }
  d.filter(t, psi, r, u, t >= d.t_scores);
  d.last.ready = d.ready;
  if (d.ready) {
    for (size_t i = 0; i < d.cp.size(); ++i) d.last.statistic = std::max({d.last.statistic, d.cp[i], d.cn[i]});
  }
  return d.last;
}

void Detector::rebase(const std::string& spec, const std::vector<double>& params, double resume_s) {
  Impl& d = *impl_;
  const size_t m = d.dirs.size();
  d.build(spec, params);
  d.t_scores = std::max(d.t_prev + d.o.settle_s, resume_s);
  d.block = -1;
  if (d.dirs.size() != m) {
    rewarm(d.t_prev);
    return;
  }
  d.reset_cusums(d.t_scores);
}

void Detector::rewarm(double t) {
  Impl& d = *impl_;
  d.ready = false;
  d.warm.clear();
  d.warm_f.clear();
  d.block = -1;
  d.t_scores = t + d.o.settle_s;
  d.t_warm = t + d.o.warm_up_s;
  d.reset_cusums(d.t_scores);
}

}  // namespace nomoto
