// DIR/report.html: what the diagnosis found, with plots rendered by gnuplot.
#include "nomoto/report/diagnosis_report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "nomoto/report/plot.hpp"
#include "nomoto/core/format.hpp"
#include "nomoto/ident/fit.hpp"

namespace nomoto {
namespace {


std::string esc(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '<') o += "&lt;";
    else if (c == '>') o += "&gt;";
    else if (c == '&') o += "&amp;";
    else if (c == '"') o += "&quot;";
    else o += c;
  }
  return o;
}

std::string stem(const std::string& f) { return std::filesystem::path(f).filename().string(); }

/// Rows and columns for n panels.
std::pair<int, int> layout(size_t n) {
  const int cols = n > 4 ? 2 : 1;
  return {static_cast<int>((n + cols - 1) / cols), cols};
}

bool plot_headings(const Evaluation& e, const std::vector<TimeSeries>& files, const std::string& png) {
  const auto [rows, cols] = layout(files.size());
  Gnuplot g(png, 1000 * cols, std::max(300, 260 * rows));
  g.line("set multiplot layout " + std::to_string(rows) + "," + std::to_string(cols) + " title " +
         Gnuplot::quote(e.label + ": measured and simulated heading"));
  g.line("set grid\nset ylabel 'heading [deg]'\nset xlabel 't [s]'\nset key outside right top vertical");
  for (size_t f = 0; f < files.size() && f < e.fit.files.size(); ++f) {
    const auto& mh = e.fit.files[f].model_heading_deg;
    if (mh.size() != files[f].size()) continue;
    const std::string name = "d" + std::to_string(f);
    g.data(name, {files[f].t_s, unwrap_deg(files[f].heading_deg), mh, files[f].rudder_deg});
    g.line("set title " + Gnuplot::quote(stem(files[f].source) + "  (RMS " +
                                         cell(e.fit.files[f].sim_rms_heading_deg, 3) + " deg)"));
    // the rudder beside the heading, on its own axis: what the ship was answering
    double rmax = 1;
    for (double r : files[f].rudder_deg)
      if (std::isfinite(r)) rmax = std::max(rmax, std::abs(r));
    g.line("set y2tics\nset ytics nomirror\nset y2label 'rudder [deg]'\nset y2range [" + cell(-1.3 * rmax, 3) + ":" +
           cell(1.3 * rmax, 3) + "]");
    g.line("plot $" + name + " using 1:2 with lines lw 2 title 'measured', $" + name +
           " using 1:3 with lines lw 1 dt 2 title 'model', $" + name +
           " using 1:4 axes x1y2 with lines lw 1 lc rgb '#999999' title 'rudder'");
  }
  g.line("unset multiplot");
  return g.run();
}

bool plot_residuals(const Diagnosis& d, const std::string& png) {
  const auto [rows, cols] = layout(d.residuals.size());
  Gnuplot g(png, 1000 * cols, std::max(300, 240 * rows));
  g.line("set multiplot layout " + std::to_string(rows) + "," + std::to_string(cols) + " title " +
         Gnuplot::quote(d.final.label + ": residual (measured - model); shaded: where the error concentrates"));
  g.line("set grid\nset ylabel 'residual [deg]'\nset xlabel 't [s]'");
  for (size_t f = 0; f < d.residuals.size(); ++f) {
    const auto& r = d.residuals[f];
    const std::string name = "r" + std::to_string(f);
    g.data(name, {r.t_s, r.residual_deg});
    g.line("unset object");
    int k = 1;
    for (const auto& u : d.unexplained)
      if (u.kind == FindingKind::kWindow && u.file == r.file)
        g.line("set object " + std::to_string(k++) + " rect from " + cell(u.t0_s, 8) + ", graph 0 to " +
               cell(u.t1_s, 8) + ", graph 1 fc rgb '#ffbbbb' fs solid 0.5 behind");
    g.line("set title " + Gnuplot::quote(stem(r.file) + "  (RMS " + cell(r.rms_deg, 3) + " deg, noise " +
                                         cell(r.noise_deg, 2) + " deg)"));
    g.line("plot $" + name + " using 1:2 with lines notitle");
  }
  g.line("unset multiplot");
  return g.run();
}

bool plot_periodogram(const Diagnosis& d, const std::string& png) {
  if (d.periodogram.period_s.empty()) return false;
  Gnuplot g(png, 900, 450);
  g.data("p", {d.periodogram.period_s, d.periodogram.amplitude_deg});
  g.line("set grid\nset logscale x\nset xlabel 'period [s]'\nset ylabel 'amplitude [deg]'");
  g.line("set title " + Gnuplot::quote("periodogram of the final residual (pooled over the files)"));
  for (const auto& u : d.unexplained)
    if (u.kind == FindingKind::kPeriodic || u.kind == FindingKind::kManoeuvreHarmonic)
      g.line("set arrow from " + cell(u.period_s, 8) + ", graph 0 to " + cell(u.period_s, 8) +
             ", graph 1 nohead lc rgb 'red' dt 2");
  g.line("plot $p using 1:2 with lines lw 2 title 'amplitude', " + cell(d.periodogram.median_amplitude_deg, 8) +
         " with lines dt 3 title 'median'");
  return g.run();
}

bool plot_validation(const Diagnosis& d, const std::string& png) {
  Gnuplot g(png, 900, 450);
  std::vector<double> x, v, fit;
  std::string tics;
  for (size_t i = 0; i < d.accepted_path.size(); ++i) {
    x.push_back(static_cast<double>(i));
    v.push_back(d.accepted_path[i].validation_rms_heading_deg);
    fit.push_back(d.accepted_path[i].rms_heading_deg);
    const std::string lab = i == 0 ? d.accepted_path[i].label : "+ " + d.accepted_path[i].effect +
                                                                   (d.accepted_path[i].form == "per file" ? " (per file)" : "");
    tics += (i ? ", " : "") + Gnuplot::quote(lab) + " " + std::to_string(i);
  }
  g.data("v", {x, v, fit});
  g.line("set grid y\nset style fill solid 0.6\nset boxwidth 0.35\nset ylabel 'RMS heading error [deg]'");
  g.line("set title 'validation error, step by step (leave one manoeuvre out)'");
  g.line("set xtics (" + tics + ")\nset xrange [-0.6:" + std::to_string(d.accepted_path.size() - 0.4) + "]");
  // errors spanning a decade or more (8 deg down to the noise's 0.05): a log
  // scale, so that the last step's bar is seen beside the first's
  double lo = INFINITY, hi = 0;
  for (const auto& vals : {v, fit})
    for (double y : vals)
      if (std::isfinite(y) && y > 0) lo = std::min(lo, y), hi = std::max(hi, y);
  if (hi / lo >= 10) {
    g.line("set logscale y\nset yrange [" + cell(lo / 2, 3) + ":" + cell(hi * 2, 3) + "]");
    g.line("set title 'validation error, step by step (leave one manoeuvre out; log scale)'");
  } else {
    g.line("set yrange [0:*]");
  }
  g.line("plot $v using ($1-0.18):2 with boxes title 'validation', $v using ($1+0.18):3 with boxes title 'fit (all files)'");
  return g.run();
}

/// What the validation plot's scale is, in words.
std::string validation_caption(const Diagnosis& d) {
  double lo = INFINITY, hi = 0;
  for (const auto& e : d.accepted_path)
    for (double y : {e.validation_rms_heading_deg, e.rms_heading_deg})
      if (std::isfinite(y) && y > 0) lo = std::min(lo, y), hi = std::max(hi, y);
  return hi / lo >= 10 ? "The errors span " + cell(hi / lo, 2) + " times: the bars are on a log scale, from " +
                             cell(hi, 3) + " deg down to " + cell(lo, 3) + " deg."
                       : "The bars are on a linear scale from 0.";
}

void params_table(std::ostream& h, const Evaluation& e) {
  h << "<table><tr><th>parameter</th><th>value</th><th>standard error</th></tr>\n";
  for (size_t i = 0; i < e.fit.names.size(); ++i) {
    h << "<tr><td>" << esc(e.fit.names[i]) << "</td><td>" << cell(e.fit.params[i], 6) << "</td><td>"
      << (e.fit.fixed[i] ? "fixed" : cell(e.fit.stderr_[i], 3)) << (e.fit.at_bound[i] ? " (at its bound)" : "")
      << "</td></tr>\n";
    for (size_t k = 0; k < e.fit.per_file.size(); ++k)
      if (e.fit.per_file[k] == e.fit.names[i])
        for (const auto& f : e.fit.files)
          h << "<tr><td>&nbsp;&nbsp;" << esc(e.fit.names[i] + "@" + stem(f.file)) << "</td><td>"
            << cell(f.per_file_values[k], 6) << "</td><td>" << cell(f.per_file_stderr[k], 3) << "</td></tr>\n";
  }
  h << "</table>\n";
}

}  // namespace

std::string summary_text(const Diagnosis& d, double L, double U) {
  std::ostringstream o;
  const char* v = d.in_sample ? "in-sample" : "validation";
  o << "diagnosis of " << d.inputs.size() << " files (" << d.fits << " fits):\n";
  if (d.in_sample)
    o << "  one manoeuvre: none can be held out, so nothing is validated; every error below is the fit's own\n"
         "  (in sample), and an effect may fit this one run without being the ship's\n";
  o << "  base " << d.base.label << ": RMS " << cell(d.base.rms_heading_deg, 3) << " deg, " << v << " "
    << cell(d.base.validation_rms_heading_deg, 3) << " deg\n";
  for (size_t s = 0; s < d.steps.size(); ++s) {
    const auto& S = d.steps[s];
    o << "  " << (S.backward ? "backward step from " : "step " + std::to_string(s + 1) + " from ") << S.from << " ("
      << v << " " << cell(S.from_validation_rms_deg, 3) << " deg):\n";
    for (const auto& c : S.candidates)
      o << "    " << (c.accepted ? "* " : "  ") << c.label << ": " << v << " "
        << (c.validation_stopped ? ">= " : "") << cell(c.validation_rms_heading_deg, 3) << " deg; " << c.verdict << "\n";
  }
  o << "  missing effects: ";
  if (d.missing_effects.empty())
    o << (d.unexplained.empty() ? "none (the base model explains the data)"
                                : "none accepted (the base model does not explain the data: see unexplained)");
  for (size_t i = 0; i < d.missing_effects.size(); ++i) o << (i ? ", " : "") << d.missing_effects[i];
  o << "\n  final " << d.final.label << ": RMS " << cell(d.final.rms_heading_deg, 3) << " deg, " << v << " "
    << cell(d.final.validation_rms_heading_deg, 3) << " deg (noise " << cell(d.noise_deg, 2) << " deg)\n";
  for (size_t i = 0; i < d.final.fit.names.size(); ++i) {
    const auto& f = d.final.fit;
    size_t k = f.per_file.size();
    for (size_t q = 0; q < f.per_file.size(); ++q)
      if (f.per_file[q] == f.names[i]) k = q;
    if (k == f.per_file.size()) {
      o << "    " << f.names[i] << " = " << cell(f.params[i], 6) << " +- " << cell(f.stderr_[i], 3) << "\n";
      continue;
    }
    // per file: each file's value, never one mean for all
    o << "    " << f.names[i] << ", per file:";
    for (const auto& ff : f.files)
      o << " " << stem(ff.file) << " " << cell(ff.per_file_values[k], 4) << " +- " << cell(ff.per_file_stderr[k], 2) << ";";
    o << "\n";
  }
  if (const std::string n = describe(norrbin_form(d.final.fit)); !n.empty()) o << "    " << n << "\n";
  for (const auto& w : in_words(d, L, U)) o << "    " << w << "\n";
  for (const auto& u : d.untestable) o << "  untestable: " << u.effect << ": " << u.reason << "\n";
  for (const auto& x : d.indistinguishable) o << "  indistinguishable: " << x.a << " and " << x.b << ": " << x.reason << "\n";
  if (d.finalists.size() == 1 && !d.next_trial.manoeuvre.empty()) o << "  next measurement: " << d.next_trial.manoeuvre << "\n";
  if (d.finalists.size() > 1) {
    o << "  finalists (these data cannot tell them apart):";
    for (const auto& f : d.finalists) o << " " << f.label << " (" << cell(f.validation_rms_heading_deg, 3) << " deg)";
    o << "\n  next trial: " << d.next_trial.manoeuvre;
    if (std::isfinite(d.next_trial.duration_s))
      o << " (" << cell(d.next_trial.duration_s, 4) << " s): predicted to separate them by "
        << cell(d.next_trial.separation_noise, 3) << " times the heading noise";
    o << "\n";
  }
  for (const auto& b : d.branches)
    o << "  branch at step " << b.step << ": " << b.took << " instead of " << b.instead_of << " -> " << b.final_label
      << ", " << v << " " << cell(b.final_validation_rms_deg, 3) << " deg" << (b.chosen ? " (reported)" : "") << ": "
      << b.why << "\n";
  for (const auto& r : d.residuals)  // the segments the model cannot reach
    for (const auto& s : r.segments)
      if (s.verdict_class == SegmentVerdict::kBeyondNomoto)
        o << "  segment " << stem(r.file) << " " << to_string(s.kind) << " " << cell(s.t0_s, 4) << "-" << cell(s.t1_s, 4)
          << " s: " << s.verdict << "\n";
  if (d.unexplained.empty()) o << "  unexplained: nothing (the residual is at the noise level)\n";
  for (const auto& u : d.unexplained) {
    o << "  unexplained " << to_string(u.kind) << ": ";
    if (u.kind == FindingKind::kPeriodic || u.kind == FindingKind::kManoeuvreHarmonic)
      o << "period " << cell(u.period_s, 3) << " s, amplitude " << cell(u.amplitude_deg, 3) << " deg";
    else if (u.kind == FindingKind::kWindow) o << stem(u.file) << " " << cell(u.t0_s, 4) << "-" << cell(u.t1_s, 4) << " s, RMS " << cell(u.rms_deg, 3) << " deg";
    else if (u.kind == FindingKind::kSensorDrift) o << stem(u.file) << " " << cell(u.rate_degps, 3) << " deg/s";
    else o << "RMS " << cell(u.rms_deg, 3) << " deg";
    o << " -- " << u.hint << "\n";
  }
  return o.str();
}

namespace {

/// The ladder's steps as tables, and what the data cannot test or tell apart.
void ladder_html(std::ostream& h, const Diagnosis& d, const char* v) {
  h << "<h2>The ladder</h2>\n<p>Rule: " << esc(d.rule) << ".</p>\n";
  for (size_t s = 0; s < d.steps.size(); ++s) {
    const auto& S = d.steps[s];
    h << "<h3>" << (S.backward ? std::string("Backward step") : "Step " + std::to_string(s + 1)) << ": from <code>"
      << esc(S.from) << "</code> (" << v << " "
      << cell(S.from_validation_rms_deg, 3) << " deg)</h3>\n";
    h << "<table><tr><th>candidate</th><th>RMS [deg]</th><th>" << v << " [deg]</th><th>Wald / threshold</th>"
         "<th>added params</th><th>verdict</th></tr>\n";
    for (const auto& c : S.candidates)
      h << "<tr" << (c.accepted ? " class=\"acc\"" : "") << "><td>" << esc(c.label) << "</td><td>"
        << cell(c.rms_heading_deg, 3) << "</td><td>" << (c.validation_stopped ? "&ge; " : "")
        << cell(c.validation_rms_heading_deg, 3) << "</td><td>"
        << (std::isfinite(c.wald) ? cell(c.wald, 3) + " / " + cell(c.wald_threshold, 3) : std::string("-"))
        << "</td><td>" << c.added_parameters << "</td><td>" << esc(c.verdict) << "</td></tr>\n";
    h << "</table>\n";
  }
  if (!d.untestable.empty()) {
    h << "<h2>Effects these data cannot test</h2>\n<ul>\n";
    for (const auto& u : d.untestable) h << "<li><code>" << esc(u.effect) << "</code>: " << esc(u.reason) << "</li>\n";
    h << "</ul>\n";
  }
  if (!d.branches.empty()) {
    h << "<h2>Paths explored beside this one</h2>\n<p>Where a step's best candidates were look-alikes "
         "(within the margin of each other), each was taken on a path of its own and the ladder run to its end; "
         "the whole paths' " << v << " errors decide.</p>\n<table><tr><th>step</th><th>took</th><th>instead of</th>"
         "<th>final model</th><th>" << v << " [deg]</th><th>free params</th><th>fits</th><th>why</th></tr>\n";
    for (const auto& b : d.branches)
      h << "<tr" << (b.chosen ? " class=\"acc\"" : "") << "><td>" << b.step << "</td><td>" << esc(b.took)
        << "</td><td>" << esc(b.instead_of) << "</td><td>" << esc(b.final_label) << "</td><td>"
        << cell(b.final_validation_rms_deg, 3) << "</td><td>" << b.free_parameters << "</td><td>" << b.fits
        << "</td><td>" << esc((b.chosen ? "reported: " : "not reported: ") + b.why) << "</td></tr>\n";
    h << "</table>\n";
  }
  if (!d.indistinguishable.empty()) {
    h << "<h2>Effects these data cannot tell apart</h2>\n<ul>\n";
    for (const auto& x : d.indistinguishable)
      h << "<li><code>" << esc(x.a) << "</code> and <code>" << esc(x.b) << "</code>: " << esc(x.reason) << "</li>\n";
    h << "</ul>\n";
  }
}

/// Where the final model still fails: the unexplained findings, the
/// residual's plots, its correlations, each file's segments (the last
/// table is left open for the caller to close).
void failures_html(std::ostream& h, const Diagnosis& d, bool res_ok, bool per_ok) {
  h << "<h2>Where the final model still fails</h2>\n";
  if (d.unexplained.empty()) h << "<p>Nothing: the residual is at the noise level.</p>\n";
  else {
    h << "<table><tr><th>kind</th><th>where / what</th><th>size</th><th>hint</th></tr>\n";
    for (const auto& u : d.unexplained) {
      h << "<tr><td>" << esc(to_string(u.kind)) << "</td><td>";
      if (u.kind == FindingKind::kPeriodic || u.kind == FindingKind::kManoeuvreHarmonic) h << "period " << cell(u.period_s, 3) << " s</td><td>amplitude " << cell(u.amplitude_deg, 3) << " deg (power " << cell(u.power_ratio, 3) << " x median)";
      else if (u.kind == FindingKind::kWindow) h << esc(stem(u.file)) << " " << cell(u.t0_s, 4) << "-" << cell(u.t1_s, 4) << " s</td><td>RMS " << cell(u.rms_deg, 3) << " deg";
      else h << "whole campaign</td><td>RMS " << cell(u.rms_deg, 3) << " deg (noise " << cell(u.amplitude_deg, 2) << " deg)";
      h << "</td><td>" << esc(u.hint) << "</td></tr>\n";
    }
    h << "</table>\n";
  }
  if (res_ok) h << "<img src=\"residuals.png\" alt=\"residuals\">\n";
  if (per_ok) h << "<img src=\"periodogram.png\" alt=\"periodogram\">\n";
  h << "<h3>Correlation of the residual's rate with candidate regressors</h3>\n<table><tr><th>regressor</th>"
       "<th>correlation</th><th>suggests</th></tr>\n";
  for (const auto& c : d.correlations)
    h << "<tr" << (c.significant ? " class=\"acc\"" : "") << "><td>" << esc(c.regressor) << "</td><td>"
      << cell(c.correlation, 3) << "</td><td>" << esc(c.hint) << "</td></tr>\n";
  h << "</table>\n<h3>Per file and per manoeuvre segment (final model)</h3>\n<table><tr><th>file</th><th>segment</th>"
       "<th>t [s]</th><th>RMS [deg]</th><th>max [deg]</th><th>speed loss</th><th>verdict</th></tr>\n";
  for (const auto& r : d.residuals) {
    h << "<tr><td>" << esc(stem(r.file)) << "</td><td>whole run</td><td></td><td>" << cell(r.rms_deg, 3)
      << "</td><td></td><td></td><td></td></tr>\n";
    for (const auto& s : r.segments)
      h << "<tr><td></td><td>" << esc(to_string(s.kind)) << "</td><td>" << cell(s.t0_s, 4) << "-" << cell(s.t1_s, 4) << "</td><td>"
        << cell(s.rms_heading_deg, 3) << "</td><td>" << cell(s.max_heading_deg, 3) << "</td><td>"
        << (std::isfinite(s.speed_loss) ? (std::abs(s.speed_loss) < 5e-4 ? std::string("0 %") : cell(100 * s.speed_loss, 2) + " %")
                                        : std::string())
        << "</td><td>"
        << esc(s.verdict) << "</td></tr>\n";
  }
}

}  // namespace

std::string write_report(const Diagnosis& d, const std::vector<TimeSeries>& files, const std::string& dir,
                         double L, double U) {
  namespace fs = std::filesystem;
  fs::create_directories(dir);
  std::vector<std::string> heading_pngs;
  for (size_t k = 0; k < d.accepted_path.size(); ++k) {
    const std::string png = "heading_step" + std::to_string(k) + ".png";
    if (plot_headings(d.accepted_path[k], files, (fs::path(dir) / png).string())) heading_pngs.push_back(png);
  }
  const bool res_ok = plot_residuals(d, (fs::path(dir) / "residuals.png").string());
  const bool per_ok = plot_periodogram(d, (fs::path(dir) / "periodogram.png").string());
  const bool val_ok = plot_validation(d, (fs::path(dir) / "validation.png").string());

  const std::string path = (fs::path(dir) / "report.html").string();
  std::ofstream h(path);
  if (!h) throw std::runtime_error("cannot write " + path);
  h << "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>nomoto diagnosis</title>\n"
       "<style>body{font-family:sans-serif;max-width:1100px;margin:2em auto;line-height:1.4}"
       "table{border-collapse:collapse;margin:0.5em 0}td,th{border:1px solid #bbb;padding:2px 8px;text-align:left}"
       "th{background:#eee}.acc{background:#dfd}img{max-width:100%;border:1px solid #ddd;margin:0.5em 0}"
       "code{background:#f4f4f4}</style></head><body>\n";
  h << "<h1>Diagnosis</h1>\n<p>" << d.inputs.size() << " files: ";
  for (size_t i = 0; i < d.inputs.size(); ++i) h << (i ? ", " : "") << "<code>" << esc(stem(d.inputs[i])) << "</code>";
  h << ". " << d.fits << " fits.</p>\n";
  const char* v = d.in_sample ? "in-sample" : "validation";
  if (d.in_sample)
    h << "<p><b>One manoeuvre: none can be held out, so nothing is validated.</b> Every error below is the "
         "fit's own (in sample); an effect may fit this one run without being the ship's.</p>\n";
  h << "<h2>Result</h2>\n<p>Missing effects: <b>";
  if (d.missing_effects.empty())
    h << (d.unexplained.empty() ? "none: the base model explains the data"
                                : "none accepted: the base model does not explain the data (see what is unexplained)");
  for (size_t i = 0; i < d.missing_effects.size(); ++i) h << (i ? ", " : "") << esc(d.missing_effects[i]);
  h << "</b>. Final model <code>" << esc(d.final.label) << "</code>: RMS heading error "
    << cell(d.final.rms_heading_deg, 3) << " deg, " << v << " " << cell(d.final.validation_rms_heading_deg, 3)
    << " deg (base " << esc(d.base.label) << ": " << cell(d.base.validation_rms_heading_deg, 3)
    << " deg); heading noise " << cell(d.noise_deg, 2) << " deg.</p>\n";
  if (val_ok) h << "<img src=\"validation.png\" alt=\"validation error by step\">\n";
  if (val_ok) h << "<p class=\"caption\">" << esc(validation_caption(d)) << "</p>\n";
  h << "<h2>Final parameters</h2>\n";
  params_table(h, d.final);
  if (const std::string n = describe(norrbin_form(d.final.fit)); !n.empty()) h << "<p>" << esc(n) << ".</p>\n";
  h << "<h2>In words</h2>\n<ul>\n";
  for (const auto& w : in_words(d, L, U)) h << "<li>" << esc(w) << "</li>\n";
  for (const auto& w : verdict_words(d)) h << "<li class=\"verdict\">" << esc(w) << "</li>\n";
  h << "</ul>\n";
  h << "<p>" << esc(d.stderr_method) << ".</p>\n";
  ladder_html(h, d, v);
  h << "<h2>Measured and simulated heading, step by step</h2>\n<p class=\"caption\">Each file's measured heading "
       "(solid), the model's (dashed) and the rudder angle (grey, right axis), at each accepted step.</p>\n";
  for (size_t k = 0; k < heading_pngs.size(); ++k)
    h << "<img src=\"" << heading_pngs[k] << "\" alt=\"heading at step " << k << "\">\n";
  failures_html(h, d, res_ok, per_ok);
  h << "</table>\n<p>Machine-readable: <a href=\"diagnosis.json\">diagnosis.json</a>.</p>\n";
  // a plot that did not load says so on the page (and marks itself for tests)
  h << "<script>window.addEventListener('load', function () {\n"
       "  var bad = 0;\n"
       "  document.querySelectorAll('img').forEach(function (im) {\n"
       "    var ok = im.complete && im.naturalWidth > 0;\n"
       "    im.setAttribute('data-loaded', ok ? 'yes' : 'no');\n"
       "    if (!ok) { bad++; var p = document.createElement('p'); p.textContent = 'plot missing: ' + im.getAttribute('src');\n"
       "      im.parentNode.insertBefore(p, im); }\n"
       "  });\n"
       "  document.body.setAttribute('data-images-missing', String(bad));\n"
       "});</script>\n</body></html>\n";
  if (!h) throw std::runtime_error("cannot write " + path);
  return path;
}

}  // namespace nomoto
