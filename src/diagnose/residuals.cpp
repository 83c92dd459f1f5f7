// Where the final model still fails: periodogram, windows, correlations, noise.
#include <algorithm>
#include <cmath>
#include <complex>
#include <sstream>

#include "nomoto/core/stats.hpp"
#include "nomoto/core/format.hpp"
#include "nomoto/core/units.hpp"
#include "nomoto/diagnose/diagnose.hpp"

namespace nomoto {
namespace {




/// Least-squares straight line removed (a heading offset and drift are the
/// initial state's business, not a disturbance's).
std::vector<double> detrend(const std::vector<double>& t, const std::vector<double>& e) {
  const size_t n = e.size();
  double st = 0, se = 0, stt = 0, ste = 0;
  for (size_t i = 0; i < n; ++i) st += t[i], se += e[i], stt += t[i] * t[i], ste += t[i] * e[i];
  const double d = n * stt - st * st;
  const double b = d != 0 ? (n * ste - st * se) / d : 0.0;
  const double a = (se - b * st) / n;
  std::vector<double> out(n);
  for (size_t i = 0; i < n; ++i) out[i] = e[i] - a - b * t[i];
  return out;
}

/// Slope by a local straight line over +-w samples.
std::vector<double> local_slope(const std::vector<double>& t, const std::vector<double>& x, int w) {
  const int n = static_cast<int>(x.size());
  std::vector<double> s(n, 0.0);
  for (int i = 0; i < n; ++i) {
    const int a = std::max(0, i - w), b = std::min(n - 1, i + w);
    double st = 0, sx = 0, stt = 0, stx = 0;
    const int m = b - a + 1;
    for (int k = a; k <= b; ++k) {
      const double dt = t[k] - t[i];
      st += dt, sx += x[k], stt += dt * dt, stx += dt * x[k];
    }
    const double d = m * stt - st * st;
    s[i] = d != 0 ? (m * stx - st * sx) / d : 0.0;
  }
  return s;
}

double pearson(const std::vector<double>& a, const std::vector<double>& b) {
  const size_t n = a.size();
  if (n < 3) return NAN;
  double ma = 0, mb = 0;
  for (size_t i = 0; i < n; ++i) ma += a[i], mb += b[i];
  ma /= n, mb /= n;
  double sab = 0, saa = 0, sbb = 0;
  for (size_t i = 0; i < n; ++i) {
    sab += (a[i] - ma) * (b[i] - mb);
    saa += (a[i] - ma) * (a[i] - ma);
    sbb += (b[i] - mb) * (b[i] - mb);
  }
  return saa > 0 && sbb > 0 ? sab / std::sqrt(saa * sbb) : 0.0;
}

/// Amplitude of the sinusoid of period P best fitting e (least squares on
/// sin and cos: exact for uneven sampling and a few cycles).
double amplitude_at(const std::vector<double>& t, const std::vector<double>& e, double P) {
  const double w = 2 * M_PI / P;
  double ss = 0, cc = 0, sc = 0, es = 0, ec = 0;
  // sin and cos by rotation from sample to sample (exact for a uniform step,
  // recomputed where the step changes and every 512 samples against drift)
  double s = 0, c = 1, rs = 0, rc = 1, step = NAN;
  for (size_t i = 0; i < e.size(); ++i) {
    if (i % 512 == 0) {
      s = std::sin(w * t[i]), c = std::cos(w * t[i]);
    } else {
      const double h = t[i] - t[i - 1];
      if (h != step) step = h, rs = std::sin(w * h), rc = std::cos(w * h);
      const double s2 = s * rc + c * rs;
      c = c * rc - s * rs;
      s = s2;
    }
    ss += s * s, cc += c * c, sc += s * c, es += e[i] * s, ec += e[i] * c;
  }
  const double det = ss * cc - sc * sc;
  if (!(std::abs(det) > 0)) return 0.0;
  const double a = (es * cc - ec * sc) / det, b = (ec * ss - es * sc) / det;
  return std::hypot(a, b);
}

/// Each file's residual, its RMS and noise, and its manoeuvre segments'
/// errors; the pooled RMS and the median noise. `count`: samples in all,
/// `shortest`: the shortest record [s], `dt_max`: the longest sampling interval.
void file_residuals(const std::vector<TimeSeries>& files, const FitResult& fit, Diagnosis* D, size_t* count_out,
                    double* shortest_out, double* dt_max_out) {
  double ss = 0;
  size_t& count = *count_out;
  count = 0;
  std::vector<double> noises;
  double& shortest = *shortest_out;
  double& dt_max = *dt_max_out;
  shortest = INFINITY, dt_max = 0;
  for (size_t f = 0; f < files.size() && f < fit.files.size(); ++f) {
    const auto& ts = files[f];
    const auto& mh = fit.files[f].model_heading_deg;
    FileResidual R;
    R.file = ts.source;
    const auto psi = unwrap_deg(ts.heading_deg);
    R.t_s = ts.t_s;
    R.residual_deg.resize(ts.size(), NAN);
    double s = 0;
    for (size_t i = 0; i < ts.size() && i < mh.size(); ++i) {
      R.residual_deg[i] = psi[i] - mh[i];
      s += R.residual_deg[i] * R.residual_deg[i];
    }
    R.rms_deg = std::sqrt(s / static_cast<double>(ts.size()));
    ss += s;
    count += ts.size();
    R.noise_deg = noise_level(psi);
    noises.push_back(R.noise_deg);
    R.segments = manoeuvre_segments(ts);
    for (auto& seg : R.segments) {
      double q = 0, mx = 0;
      size_t n = 0;
      for (size_t i = 0; i < ts.size(); ++i)
        if (ts.t_s[i] >= seg.t0_s && ts.t_s[i] <= seg.t1_s) {
          q += R.residual_deg[i] * R.residual_deg[i];
          mx = std::max(mx, std::abs(R.residual_deg[i]));
          ++n;
        }
      seg.samples = n;
      seg.rms_heading_deg = n ? std::sqrt(q / n) : NAN;
      seg.max_heading_deg = mx;
    }
    shortest = std::min(shortest, ts.t_s.back() - ts.t_s.front());
    dt_max = std::max(dt_max, (ts.t_s.back() - ts.t_s.front()) / (ts.size() - 1));
    D->residuals.push_back(std::move(R));
  }
  D->residual_rms_deg = std::sqrt(ss / std::max<size_t>(count, 1));
  D->noise_deg = median(noises);

}

/// Whose is the line at period P (pooled amplitude A)? A line at a
/// manoeuvre's own period or one of its harmonics may be the model's misfit
/// to the helm, not an outside disturbance. The campaign decides: each file
/// that carries the line (half the pooled amplitude or more, and at least the
/// noise) is asked whether its zigzag's period (twice its median half-cycle)
/// over k = 1..6 is within 2 % of P. A line carried where no manoeuvre has
/// that period (a turn, a pull-out, a zigzag of another period) is a
/// disturbance; one carried only where it is a harmonic, and absent from a
/// file whose zigzag has another period, is the manoeuvre's; where no file
/// can tell, both are said. Sets F's kind, file, harmonic and hint.
void classify_line(const Diagnosis& Dg, const std::vector<std::vector<double>>& det, double P, double A, Finding* Fp) {
  const Diagnosis* D = &Dg;
  Finding& F = *Fp;
  struct Carrier {
    size_t file;
    int harmonic;
    double own;
  };
  std::vector<Carrier> carriers;
  bool absent_where_not_harmonic = false;
  for (size_t f = 0; f < det.size(); ++f) {
    const double a = amplitude_at(D->residuals[f].t_s, det[f], P);
    // (the median half-cycle: the first is shorter, from midships, and the last is cut by the record's end)
    std::vector<double> halves;
    for (const auto& sg : D->residuals[f].segments)
      if (sg.kind == SegmentKind::kHalfCycle) halves.push_back(sg.t1_s - sg.t0_s);
    const double own = halves.size() >= 3 ? 2 * median(halves) : NAN;
    int harmonic = 0;
    for (int k = 1; k <= 6 && std::isfinite(own); ++k)
      if (std::abs(P * k / own - 1.0) < 0.02) {
        harmonic = k;
        break;
      }
    const bool carries = a >= 0.5 * A && a >= D->noise_deg;
    if (carries) carriers.push_back({f, harmonic, own});
    // a file long enough to show the line that does not carry it, and whose manoeuvre has no such harmonic
    else if (harmonic == 0 && D->residuals[f].t_s.back() - D->residuals[f].t_s.front() >= 3 * P)
      absent_where_not_harmonic = true;
  }
  const Carrier* at_harmonic = nullptr;
  bool elsewhere = false;
  for (const auto& c : carriers) {
    if (c.harmonic > 0 && !at_harmonic) at_harmonic = &c;
    if (c.harmonic == 0) elsewhere = true;
  }
  const char* nth[] = {"", "own period", "2nd harmonic", "3rd harmonic", "4th harmonic", "5th harmonic", "6th harmonic"};
  const std::string wave = "a periodic yaw the rudder does not explain: wave-induced yaw moment (encounter period " +
                           fmt(P, 3) + " s) or roll-yaw coupling; add a periodic forcing (a plugin effect)";
  if (at_harmonic && !elsewhere && absent_where_not_harmonic) {
    F.kind = FindingKind::kManoeuvreHarmonic;
    F.file = D->residuals[at_harmonic->file].file;
    F.harmonic = at_harmonic->harmonic;
    F.manoeuvre_period_s = at_harmonic->own;
    F.hint = std::string("at the ") + nth[F.harmonic] + " of the zigzag in " + F.file + " (period " +
             fmt(at_harmonic->own, 3) + " s) and absent from the files whose manoeuvres have no such period: the "
             "model's response to the helm, not waves; a misfit of the model to the manoeuvre";
  } else if (at_harmonic && !elsewhere) {
    F.file = D->residuals[at_harmonic->file].file;
    F.hint = "either " + wave + ", or the model's misfit to the helm: it sits at the " + nth[at_harmonic->harmonic] +
             " of the zigzag in " + F.file + " (period " + fmt(at_harmonic->own, 3) +
             " s) and no file of another period tells them apart (a turn or a zigzag of another period in the "
             "same sea would)";
  } else {
    F.hint = wave + (at_harmonic ? " (present also in files whose manoeuvres have no such period)" : "");
  }
}

/// The periodogram of the detrended residuals pooled over the files, and its
/// strongest line where it is one: `periodic`, or `manoeuvre_harmonic` at a
/// zigzag's own period or harmonic.
void find_line(Diagnosis* D, size_t count, double shortest, double dt_max) {
  // --- periodogram of the detrended residuals, pooled over the files ------
  // periods from 4 samples to a third of the shortest file, log-spaced
  const double pmin = std::max(4 * dt_max, 2.0), pmax = shortest / 3.0;
  Periodogram& G = D->periodogram;
  G = {};
  std::vector<std::vector<double>> det;
  for (const auto& R : D->residuals) det.push_back(detrend(R.t_s, R.residual_deg));
  // the amplitude at period Q, pooled over the files by their sample counts
  auto pooled = [&](double Q) {
    double a2 = 0;
    size_t w = 0;
    for (size_t f = 0; f < det.size(); ++f) {
      const double a = amplitude_at(D->residuals[f].t_s, det[f], Q);
      a2 += a * a * det[f].size();
      w += det[f].size();
    }
    return std::sqrt(a2 / w);
  };
  if (pmax > 2 * pmin) {
    const int n = 400;
    for (int k = 0; k < n; ++k) {
      const double P = pmin * std::pow(pmax / pmin, static_cast<double>(k) / (n - 1));
      G.period_s.push_back(P);
      G.amplitude_deg.push_back(pooled(P));
    }
    G.median_amplitude_deg = median(G.amplitude_deg);
    const size_t k = std::max_element(G.amplitude_deg.begin(), G.amplitude_deg.end()) - G.amplitude_deg.begin();
    // the grid is 1 % apart; a periodic effect needs its start period to a
    // fraction of a cycle over the record: refine the peak on a fine grid
    double A = G.amplitude_deg[k], P = G.period_s[k];
    {
      const double lo = P * 0.985, hi = P * 1.015;
      for (int j = 0; j <= 300; ++j) {
        const double Q = lo + (hi - lo) * j / 300.0;
        const double a = pooled(Q);
        if (a > A) A = a, P = Q;
      }
    }
    Finding F;
    F.kind = FindingKind::kPeriodic;
    F.period_s = P;
    F.amplitude_deg = A;
    F.power_ratio = G.median_amplitude_deg > 0 ? (A / G.median_amplitude_deg) * (A / G.median_amplitude_deg) : 0;
    // A line, not a slope: power 25 times the median, narrow (half the
    // amplitude a quarter of the period away on either side), not at the
    // longest periods (the residual of a misfit is red), and above the noise.
    auto amp_near = [&](double Q) {
      double best = 0;
      for (size_t j = 0; j < G.period_s.size(); ++j)
        if (std::abs(std::log(G.period_s[j] / Q)) < 0.02) best = std::max(best, G.amplitude_deg[j]);
      return best;
    };
    const bool narrow = amp_near(P * 0.75) < 0.5 * A && (P * 1.33 > pmax || amp_near(P * 1.33) < 0.5 * A);
    // Significant: a line (as above), detectable against the estimation error
    // of an amplitude, and of a size that matters: at least the heading noise
    // (a line a fifth of the noise is no yaw moment worth naming).
    F.significant = F.power_ratio >= 25.0 && narrow && P < pmax / 1.5 &&
                    A > 2.0 * D->noise_deg / std::sqrt(static_cast<double>(count) / 2.0) * 3.0 && A >= D->noise_deg;
    classify_line(*D, det, P, A, &F);
    if (F.significant) D->unexplained.push_back(F);
  }

}

/// The windows where the error concentrates, each with a hint from what
/// happens there.
void find_windows(const std::vector<TimeSeries>& files, Diagnosis* D) {
  // --- windows where the error concentrates ---------------------------------
  for (size_t f = 0; f < D->residuals.size(); ++f) {
    const auto& R = D->residuals[f];
    const auto& ts = files[f];
    const double dur = ts.t_s.back() - ts.t_s.front();
    const double W = std::clamp(dur / 8.0, 10.0, 60.0);
    std::vector<std::pair<double, double>> flagged;
    for (double t0 = ts.t_s.front(); t0 + W <= ts.t_s.back() + 1e-9; t0 += W / 2) {
      double q = 0;
      size_t n = 0;
      for (size_t i = 0; i < ts.size(); ++i)
        if (ts.t_s[i] >= t0 && ts.t_s[i] < t0 + W) q += R.residual_deg[i] * R.residual_deg[i], ++n;
      const double rms = n ? std::sqrt(q / n) : 0;
      if (rms > 2.0 * D->residual_rms_deg && rms > 3.0 * D->noise_deg) {
        if (!flagged.empty() && t0 <= flagged.back().second) flagged.back().second = t0 + W;
        else flagged.push_back({t0, t0 + W});
      }
    }
    for (const auto& [a, b] : flagged) {
      Finding F;
      F.kind = FindingKind::kWindow;
      F.file = R.file;
      F.t0_s = a;
      F.t1_s = b;
      double q = 0, rabs = 0, rabs_all = 0, u_min = INFINITY, u0 = NAN;
      size_t n = 0;
      for (size_t i = 0; i < ts.size(); ++i) {
        const double r = ts.has_yaw_rate() ? ts.yaw_rate_degps[i] : 0.0;
        rabs_all += std::abs(r);
        if (ts.has_speed() && !std::isfinite(u0)) u0 = ts.speed_mps[i];
        if (ts.t_s[i] >= a && ts.t_s[i] < b) {
          q += R.residual_deg[i] * R.residual_deg[i];
          rabs += std::abs(r);
          if (ts.has_speed()) u_min = std::min(u_min, ts.speed_mps[i]);
          ++n;
        }
      }
      F.rms_deg = n ? std::sqrt(q / n) : NAN;
      const SegmentError* in = nullptr;  // the segment it sits in
      for (const auto& s : R.segments)
        if (s.t0_s <= 0.5 * (a + b) && 0.5 * (a + b) <= s.t1_s) in = &s;
      const std::string kind = in ? to_string(in->kind) : "";
      F.segment = kind;
      if (ts.has_speed() && std::isfinite(u0) && u0 > 0) F.speed_loss = 1.0 - u_min / u0;
      if (ts.has_speed() && std::isfinite(u0) && u_min < 0.9 * u0)
        F.hint = "speed falls " + fmt(100 * (1 - u_min / u0), 2) + " % here: the indices change with speed "
                 "(speed_dependence; with the rudder in the propeller race, propeller_race), or a turn beyond a Nomoto model";
      else if (n && ts.has_yaw_rate() && rabs / n > 1.5 * rabs_all / ts.size())
        F.hint = "large yaw rates here: a nonlinear yaw damping (cubic or r|r|) the model lacks";
      else if (in && in->kind == SegmentKind::kTransient)
        F.hint = "the turn's transient: rudder dynamics, a rate limit or second-order yaw";
      else
        F.hint = "the error concentrates in this " + (kind.empty() ? std::string("stretch") : kind) +
                 ": look at the manoeuvre there (a disturbance, a change of condition)";
      D->unexplained.push_back(F);
    }
  }

}

/// The residual's rate against r^3, r|r|, delta', the speed change and a constant.
void correlate(const std::vector<TimeSeries>& files, Diagnosis* D) {
  // --- correlation of the residual's rate with candidate regressors --------
  std::vector<double> erate, r3, rr, ddot, du, one;
  for (size_t f = 0; f < D->residuals.size(); ++f) {
    const auto& ts = files[f];
    const auto& R = D->residuals[f];
    const double dt = (ts.t_s.back() - ts.t_s.front()) / (ts.size() - 1);
    const int w = std::max(2, static_cast<int>(std::lround(1.0 / dt)));
    const auto es = local_slope(ts.t_s, R.residual_deg, w);
    std::vector<double> r;
    if (ts.has_yaw_rate()) r = ts.yaw_rate_degps;
    else r = local_slope(ts.t_s, unwrap_deg(ts.heading_deg), w);
    const auto& d = ts.has_rudder() ? ts.rudder_deg : ts.rudder_cmd_deg;
    const auto dd = local_slope(ts.t_s, d, w);
    double u0 = 0;
    if (ts.has_speed()) u0 = ts.speed_mps.front();
    for (size_t i = 0; i < ts.size(); ++i) {
      const double rad = deg_to_rad(r[i]);
      erate.push_back(es[i]);
      r3.push_back(rad * rad * rad);
      rr.push_back(rad * std::abs(rad));
      ddot.push_back(dd[i]);
      du.push_back(ts.has_speed() ? ts.speed_mps[i] - u0 : 0.0);
      one.push_back(1.0);
    }
  }
  auto add = [&](const std::string& name, double rho, const std::string& hint) {
    Finding F;
    F.kind = FindingKind::kCorrelation;
    F.regressor = name;
    F.correlation = rho;
    F.significant = std::isfinite(rho) && std::abs(rho) >= 0.3;
    F.hint = hint;
    D->correlations.push_back(F);
  };
  add("r^3", pearson(erate, r3), "cubic yaw damping (course-stability nonlinearity, cubic_yaw)");
  add("r|r|", pearson(erate, rr), "quadratic yaw damping r|r|");
  add("delta'", pearson(erate, ddot), "the rudder-rate term K T3 delta' (second_order) or a gear lag / rate limit");
  add("speed change", pearson(erate, du), "indices that vary with speed (speed_dependence, propeller_race)");
  {  // a constant: the residual's rate has a mean, relative to its spread
    double m = 0, q = 0;
    for (double v : erate) m += v;
    m /= std::max<size_t>(erate.size(), 1);
    for (double v : erate) q += v * v;
    const double rms = std::sqrt(q / std::max<size_t>(erate.size(), 1));
    add("constant", rms > 0 ? m / rms : 0.0,
        "a steady yaw moment: a rudder bias, wind or current (rudder_bias, per file where runs differ)");
  }
}

}  // namespace

void analyse_residuals(const std::vector<TimeSeries>& files, const FitResult& fit, Diagnosis* D) {
  D->residuals.clear();
  D->unexplained.clear();
  D->correlations.clear();
  size_t count = 0;
  double shortest = INFINITY, dt_max = 0;
  file_residuals(files, fit, D, &count, &shortest, &dt_max);
  find_line(D, count, shortest, dt_max);
  find_windows(files, D);
  find_sensor_drift(files, D);
  find_side_following_helm(files, fit, D);
  correlate(files, D);
  // the residual against the noise
  Finding N;
  N.kind = FindingKind::kResidual;
  N.rms_deg = D->residual_rms_deg;
  N.amplitude_deg = D->noise_deg;
  N.significant = D->residual_rms_deg > 3.0 * D->noise_deg;
  N.hint = N.significant ? "the residual is " + fmt(D->residual_rms_deg / D->noise_deg, 2) +
                               " times the heading noise: something is still unexplained"
                         : "the residual is at the noise level (" + fmt(D->residual_rms_deg / D->noise_deg, 2) +
                               " times it): nothing is left to explain";
  if (N.significant) D->unexplained.push_back(N);
}

const char* to_string(FindingKind k) {
  switch (k) {
    case FindingKind::kPeriodic: return "periodic";
    case FindingKind::kManoeuvreHarmonic: return "manoeuvre_harmonic";
    case FindingKind::kWindow: return "window";
    case FindingKind::kCorrelation: return "correlation";
    case FindingKind::kResidual: return "residual";
    case FindingKind::kSensorDrift: return "sensor_drift";
    case FindingKind::kSideFollowingHelm: return "side_following_helm";
  }
  return "?";
}

}  // namespace nomoto
