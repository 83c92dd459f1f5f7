#include "imo_plot.hpp"

#include <algorithm>
#include <cmath>

#include "nomoto/core/format.hpp"
#include "nomoto/report/plot.hpp"

namespace nomoto::cli {
namespace {

double limit_of(const ImoResult& r, const std::string& key) {
  for (const auto& c : r.criteria)
    if (c.key == key) return c.limit;
  return NAN;
}
/// The criterion's own value (the table's), NaN where it has none.
double value_of(const ImoResult& r, const std::string& key) {
  for (const auto& c : r.criteria)
    if (c.key == key && c.assessable) return c.value;
  return NAN;
}

/// The first time `v` crosses `level` going away from its start (linear between samples), or -1.
long crossing(const std::vector<double>& v, double level, double* frac) {
  for (size_t i = 1; i < v.size(); ++i)
    if ((v[i - 1] - level) * (v[i] - level) <= 0 && v[i] != v[i - 1]) {
      *frac = (level - v[i - 1]) / (v[i] - v[i - 1]);
      return static_cast<long>(i - 1);
    }
  return -1;
}

/// The peak of the lobe of `h` beyond +level (sign +1) or below -level (-1), from index `from`: its index, or -1.
long peak_beyond(const std::vector<double>& h, double level, int sign, size_t from) {
  size_t i = from;
  while (i < h.size() && sign * h[i] <= level) ++i;
  if (i == h.size()) return -1;
  size_t best = i;
  for (; i < h.size() && sign * h[i] > level; ++i)
    if (sign * h[i] > sign * h[best]) best = i;
  return static_cast<long>(best);
}

/// A point marked on the panel with its words.
void mark(Gnuplot& g, int& n, double x, double y, const std::string& text) {
  g.line("set label " + std::to_string(++n) + " " + Gnuplot::quote(text) + " at " + cell(x, 8) + "," + cell(y, 8) +
         " point pt 7 ps 1.5 lc rgb 'black' offset 1,-1 font ',9'");
}
int g_limit_tag = 100;  // the limits' labels: tags of their own, never a marked point's
void hline(Gnuplot& g, double y, const std::string& what) {
  g.line("set arrow from graph 0, first " + cell(y, 8) + " to graph 1, first " + cell(y, 8) +
         " nohead lc rgb 'red' dt 2 lw 2\nset label " + std::to_string(++g_limit_tag) + " " + Gnuplot::quote(what) +
         " at graph 0.01, first " + cell(y, 8) +
         " offset 0,0.6 tc rgb 'red' font ',9'");
}
void vline(Gnuplot& g, double x, const std::string& what, bool left_of_it = false) {
  g.line("set arrow from first " + cell(x, 8) + ", graph 0 to first " + cell(x, 8) +
         ", graph 1 nohead lc rgb 'red' dt 2 lw 2\nset label " + std::to_string(++g_limit_tag) + " " +
         Gnuplot::quote(what) + " at first " + cell(x, 8) +
         ", graph 0.95 " + (left_of_it ? "right offset -0.5,0" : "offset 0.5,0") + " tc rgb 'red' font ',9'");
}

void zigzag_panel(Gnuplot& g, const ImoManoeuvre& m, const ImoResult& r, std::vector<std::string>& said) {
  const bool ten = m.name.rfind("10/10", 0) == 0;
  const double psi = ten ? 10 : 20;
  const std::string key = ten ? "zigzag_10_10_" : "zigzag_20_20_";
  int n = 0;
  const double l1 = limit_of(r, key + "first_overshoot_deg");
  if (std::isfinite(l1)) hline(g, psi + l1, "limit of the first overshoot, " + cell(l1, 3) + " deg");
  const long p1 = peak_beyond(m.heading_deg, psi, +1, 0);
  if (p1 >= 0) {
    const std::string t = "1st overshoot " + cell(value_of(r, key + "first_overshoot_deg"), 4) + " deg";
    mark(g, n, m.t_s[p1], m.heading_deg[p1], t);
    said.push_back(m.name + ": " + t + " (past the heading at the first reversal) read at its peak, t = " + cell(m.t_s[p1], 4) + " s, against the limit " +
                   cell(l1, 3) + " deg (red)");
  }
  const double l2 = ten ? limit_of(r, key + "second_overshoot_deg") : NAN;
  // the range holds the limits (gnuplot does not clip arrows)
  double lo = -psi, hi = psi;
  for (double h : m.heading_deg) lo = std::min(lo, h), hi = std::max(hi, h);
  if (std::isfinite(l1)) hi = std::max(hi, psi + l1);
  if (std::isfinite(l2)) lo = std::min(lo, -(psi + l2));
  g.line("set yrange [" + cell(lo - 0.08 * (hi - lo), 4) + ":" + cell(hi + 0.15 * (hi - lo), 4) + "]");
  if (std::isfinite(l2)) hline(g, -(psi + l2), "limit of the second overshoot, " + cell(l2, 3) + " deg");
  const long p2 = p1 >= 0 ? peak_beyond(m.heading_deg, psi, -1, static_cast<size_t>(p1)) : -1;
  if (ten && p2 >= 0) {
    const std::string t = "2nd overshoot " + cell(value_of(r, key + "second_overshoot_deg"), 4) + " deg";
    mark(g, n, m.t_s[p2], m.heading_deg[p2], t);
    said.push_back(m.name + ": " + t + " read at its trough, t = " + cell(m.t_s[p2], 4) + " s, against the limit " +
                   cell(l2, 3) + " deg (red)");
  }
}

void turn_panel(Gnuplot& g, const ImoManoeuvre& m, const ImoResult& r, double L, double V,
                std::vector<std::string>& said) {
  int n = 0;
  const double lim = 2.5;  // L, MSC.137(76) 5.3.2
  vline(g, lim * L / V, "limit: 2.5 L run at " + cell(lim * L / V, 3) + " s");
  double f = 0;
  const long i = crossing(m.heading_deg, 10.0, &f);
  if (i >= 0) {
    const double t = m.t_s[i] + f * (m.t_s[i + 1] - m.t_s[i]);
    const double run = value_of(r, "initial_turning_distance_L");
    mark(g, n, t, 10.0, "10 deg of heading: " + cell(run, 4) + " L run");
    said.push_back(m.name + ": 10 deg of heading read at t = " + cell(t, 4) + " s, " + cell(run, 4) +
                   " L run, against the limit 2.5 L (red)");
  }
}

void circle_panel(Gnuplot& g, const ImoManoeuvre& m, const ImoResult& r, double L, std::vector<std::string>& said) {
  int n = 0;
  double xlo = 0, xhi = 5.0, ylo = 0, yhi = 4.5;  // (the limits inside the range)
  for (size_t i = 0; i < m.x_m.size(); ++i) {
    xlo = std::min(xlo, m.y_m[i] / L), xhi = std::max(xhi, m.y_m[i] / L);
    ylo = std::min(ylo, m.x_m[i] / L), yhi = std::max(yhi, m.x_m[i] / L);
  }
  g.line("set xrange [" + cell(xlo - 0.3, 4) + ":" + cell(xhi + 0.5, 4) + "]\nset yrange [" + cell(ylo - 0.3, 4) + ":" +
         cell(yhi + 0.5, 4) + "]");
  hline(g, 4.5, "advance limit 4.5 L");
  vline(g, 5.0, "tactical diameter limit 5 L", true);
  const double h0 = m.heading_deg.empty() ? 0 : m.heading_deg.front();
  for (const auto& [turn, what] : {std::pair<double, std::string>{90, "advance"}, {180, "tactical diameter"}}) {
    double f = 0;
    std::vector<double> turned;
    for (double h : m.heading_deg) turned.push_back(std::abs(h - h0));
    const long i = crossing(turned, turn, &f);
    if (i < 0) continue;
    const double x = (m.x_m[i] + f * (m.x_m[i + 1] - m.x_m[i])) / L, y = (m.y_m[i] + f * (m.y_m[i + 1] - m.y_m[i])) / L;
    const double v = value_of(r, turn == 90 ? "advance_L" : "tactical_diameter_L");
    mark(g, n, y, x, what + " " + cell(v, 4) + " L (at " + cell(turn, 3) + " deg)");
    said.push_back(m.name + ": " + what + " read at " + cell(turn, 3) + " deg of heading, " + cell(v, 4) +
                   " L, against the limit " + (turn == 90 ? "4.5" : "5") + " L (red)");
  }
}

}  // namespace

std::vector<std::string> plot_imo(const ImoResult& r, double L, double V, const std::string& title,
                                  const std::string& png) {
  std::vector<std::string> said;
  Gnuplot g(png, 1200, 900);
  g.line("set multiplot layout 2,2 title " +
         Gnuplot::quote("IMO manoeuvres of " + title + " (the estimate; a yaw model: no drift, no speed loss); "
                        "red: the limits; black points: where each value is read"));
  g.line("set grid\nset key top right");
  int k = 0;
  for (const auto& m : r.manoeuvres) {
    const std::string d = "M" + std::to_string(k++);
    g.line("unset label\nunset arrow\nset autoscale xy");
    if (!m.x_m.empty() && m.name != "10 deg turn") {
      std::vector<double> x, y;
      for (size_t i = 0; i < m.x_m.size(); ++i) x.push_back(m.x_m[i] / L), y.push_back(m.y_m[i] / L);
      g.data(d, {y, x});
      circle_panel(g, m, r, L, said);
      g.line("set title " + Gnuplot::quote(m.name + ": track") + "\nset xlabel 'transfer [L]'\nset ylabel 'advance [L]'"
             "\nset size ratio -1\nplot $" + d + " using 1:2 with lines lw 2 title 'track'\nset size noratio");
      continue;
    }
    g.data(d, {m.t_s, m.heading_deg, m.rudder_deg});
    if (m.name == "10 deg turn") turn_panel(g, m, r, L, V, said);
    else zigzag_panel(g, m, r, said);
    g.line("set title " + Gnuplot::quote(m.name) + "\nset xlabel 't [s]'\nset ylabel '[deg]'\nplot $" + d +
           " using 1:2 with lines lw 2 title 'heading', $" + d + " using 1:3 with lines lw 1 title 'rudder'");
  }
  g.line("unset multiplot");
  if (!g.run()) return {};
  return said;
}

}  // namespace nomoto::cli
