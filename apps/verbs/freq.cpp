// nomoto freq: frequency-response points by sinusoidal steering, cosine
// impulse (Nomoto 1957 sec 2.2-2.3) and limit cycles (Fujino & Motora sec 2),
// then K, T1, T2, T3 from the complex points; a Bode plot with --plot.
//
//   CSV / LCM logs --> frequency_points --> fit_transfer_function --> table, JSON, PNG
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include "nomoto/report/plot.hpp"
#include "../cli_common.hpp"
#include "../recordings.hpp"
#include "../verb.hpp"
#include "nomoto/ident/frequency.hpp"
#include "nomoto/report/json.hpp"
#include "nomoto/lcm/log.hpp"

namespace nomoto::cli {
namespace {

class FreqVerb final : public Verb {
 public:
  CLI::App* add(CLI::App& app) override {
    auto* freq = app.add_subcommand("freq", "frequency response: sinusoidal steering, cosine impulse, limit cycles; "
                                            "then K, T1, T2, T3");
    freq->add_option("files", files_, "recordings: CSV or LCM log")->required();
    freq->add_option("--route", route_, "auto | harmonic (sine or limit cycle) | impulse")
        ->check(CLI::IsMember({"auto", "harmonic", "impulse"}))
        ->capture_default_str();
    freq->add_option("--json", json_, "write the result as JSON here ('-': stdout)")->check(output_file());
    freq->add_option("--plot", plot_, "write a Bode plot (PNG, gnuplot) here")->check(output_file());
    return freq;
  }

  int run() override {
    const FrequencyRoute route = route_ == "harmonic" ? FrequencyRoute::kHarmonic
                                 : route_ == "impulse" ? FrequencyRoute::kImpulse
                                                       : FrequencyRoute::kAuto;
    std::vector<FrequencyPoint> pts;
    for (const auto& f : files_)
      for (auto& p : frequency_points(read_recording(f), route)) pts.push_back(p);
    FILE* out = json_ == "-" ? stderr : stdout;
    std::fprintf(out, "%-10s %-12s %-12s %-10s %s\n", "omega", "gain 1/s", "phase deg", "source", "file");
    nlohmann::json jp = nlohmann::json::array();
    for (const auto& p : pts) {
      std::fprintf(out, "%-10.5g %-12.6g %-12.5g %-10s %s\n", p.omega, p.gain(), p.phase_deg(), p.source.c_str(),
                   p.file.c_str());
      jp.push_back(to_json(p));
    }
    nlohmann::json j = {{"points", jp}};
    Indices fit{};
    const bool have_fit = pts.size() >= 3;
    if (have_fit) {
      fit = fit_transfer_function(pts);
      if (!std::isfinite(fit.K) || !std::isfinite(fit.T1) || !std::isfinite(fit.T2) || !std::isfinite(fit.T3))
        throw std::runtime_error("the fit of K, T1, T2, T3 to the points gave a non-finite value");
      std::fprintf(out,
                   "fit of H(jw) = K (1 + jw T3) / ((1 + jw T1)(1 + jw T2)) to %zu points: K = %.5g 1/s, T1 = %.5g s, "
                   "T2 = %.5g s, T3 = %.5g s%s\n",
                   pts.size(), fit.K, fit.T1, fit.T2, fit.T3,
                   pts.size() < 4 ? " (fewer than 4 points: poorly determined)" : "");
      j["fit"] = to_json(fit);
      std::fflush(out);
      warn_implausible_result({"nomoto2.K", "nomoto2.T1", "nomoto2.T2", "nomoto2.T3"}, {fit.K, fit.T1, fit.T2, fit.T3},
                              NAN, NAN, "the frequency response's fit");
    } else {
      std::fprintf(out, "fewer than 3 points: no fit of K, T1, T2, T3\n");
    }
    write_json(j, json_);
    if (!plot_.empty()) bode(pts, have_fit, fit, out);
    return 0;
  }

 private:
  void bode(const std::vector<FrequencyPoint>& pts, bool have_fit, const Indices& fit, FILE* out) const {
    Gnuplot g(plot_);
    std::vector<double> w, gain, phase;
    for (const auto& p : pts) w.push_back(p.omega), gain.push_back(p.gain()), phase.push_back(p.phase_deg());
    g.data("points", {w, gain, phase});
    std::string names;
    for (const auto& f : files_) names += (names.empty() ? "" : ", ") + std::filesystem::path(f).filename().string();
    if (names.size() > 90) names = names.substr(0, 87) + "...";
    g.line("set multiplot layout 2,1 title " +
           Gnuplot::quote("Bode plot of r/delta" + std::string(have_fit ? " with the fitted K, T1, T2, T3" : "") +
                          ": " + names));
    g.line("set logscale xy\nset grid\nset key outside right top vertical\nset ylabel '|r/delta| [1/s]'\nset xlabel 'omega [rad/s]'");
    if (have_fit) {
      char b[512];
      std::snprintf(b, sizeof b,
                    "H(w) = %.10g*sqrt(1+(w*%.10g)**2)/sqrt((1+(w*%.10g)**2)*(1+(w*%.10g)**2)); "
                    "P(w) = (atan(w*%.10g) - atan(w*%.10g) - atan(w*%.10g))*180/pi",
                    std::abs(fit.K), fit.T3, fit.T1, fit.T2, fit.T3, fit.T1, fit.T2);
      g.line(b);
    }
    g.line(std::string("plot $points using 1:2 with points pt 7 title 'measured'") +
           (have_fit ? ", H(x) with lines title 'fit'" : ""));
    g.line("unset logscale y\nset ylabel 'phase [deg]'");
    g.line(std::string("plot $points using 1:3 with points pt 7 title 'measured'") +
           (have_fit && fit.K > 0 && fit.T1 > 0 ? ", P(x) with lines title 'fit'" : ""));
    g.line("unset multiplot");
    if (g.run()) std::fprintf(out, "Bode plot: %s\n", plot_.c_str());
  }

  std::vector<std::string> files_;
  std::string json_, plot_, route_ = "auto";
};

}  // namespace

NOMOTO_REGISTER_VERB(freq, 50, FreqVerb);

}  // namespace nomoto::cli
