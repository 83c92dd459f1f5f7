// The watch's benchmark (seeded): N one-hour runs in a seaway with instrument
// noise, each with one change at a random time (a 1 deg helm of either sign,
// K down 20 %, a 1 s sensor delay), on two ships (Nomoto's freighter, Fujino's course-unstable
// ship), two autopilots (Nomoto's relay, a PID) and two sea states, and
// clean hours; the watch replays each from the ship's own model, as
// `nomoto watch` does. Prints a table.
//   ./bench/watch_bench [--runs 40] [--clean 10] [--seed 2026] [--law hysteresis|pid|both]
//                       [--block 10] [--k 0.5] [--warm-up 1200] [--delay-direction 0|1]   (the watch's options)
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "nomoto/core/units.hpp"
#include "nomoto/io/ship_file.hpp"
#include "nomoto/pilot/law_spec.hpp"
#include "nomoto/sim/closed_loop.hpp"
#include "nomoto/sim/sensors.hpp"
#include "nomoto/watch/watch.hpp"

using namespace nomoto;

namespace {

WatchOptions g_options;  // (--block, --k, --warm-up)

struct Case {
  std::string ship, law, kind;  // kind: "helm", "K", "delay", "clean"
  double sea_rms = 2, change_s = NAN;
  unsigned seed = 1;
};

struct Outcome {
  Case c;
  bool detected = false, named = false, covered = false;  // covered: the truth within the alarm's ci95
  double delay_s = NAN;
  int false_alarms = 0;
  double clean_hours = 0;
  std::vector<double> tick_us;
};

LawSpec law_for(const Case& c) {
  LawSpec l;
  l.law = c.law;
  const bool unstable = c.ship.find("unstable") != std::string::npos;
  if (c.law == "hysteresis") l.values = {{"delta", 5.0}, {"psi", 1.0}};
  else l.values = unstable ? std::map<std::string, double>{{"kp", 3.0}, {"ki", 0.005}, {"kd", 40.0}}
                           : std::map<std::string, double>{{"kp", 1.5}, {"ki", 0.002}, {"kd", 30.0}};
  return l;
}

Outcome run_case(const Case& c, bool time_ticks) {
  const std::string path = std::string(NOMOTO_SHIPS_DIR) + "/" + c.ship;
  const std::vector<std::string> sea = {"rudder_bias.bias_deg=0", "sensor_delay.delay_s=0", "sea.rms_deg=" + std::to_string(c.sea_rms),
                                        "sea.omega=0.6", "sea.zeta=0.1", "sea.seed=" + std::to_string(c.seed),
                                        "sensor_noise.heading_deg=0.05"};
  const Ship ship = load_ship(path, "nomoto2+rudder_bias+sensor_delay", sea);
  const Ship model = load_ship(path, "nomoto2");
  LoopOptions o = loop_options(0.1, 3600.0, 0.0, NAN);
  double ship_bias = 0;
  if (c.kind != "clean") {
    auto p = ship.params;
    std::mt19937 g(c.seed * 7 + 1);
    ship_bias = g() % 2 ? 1.0 : -1.0;
    if (c.kind == "helm") p[*ship.model.find_param("rudder_bias.bias_deg")] = ship_bias;
    else if (c.kind == "delay") p[*ship.model.find_param("sensor_delay.delay_s")] = 1.0;
    else p[*ship.model.find_param("K")] *= 0.8;
    o.param_changes.push_back({c.change_s, p});
  }
  auto law = law_for(c).make();
  TimeSeries ts = run_law(ship, *law, o).series;
  std::mt19937 gen(c.seed);
  add_instrument_noise(ts, {0.1, 0.01, false}, gen);
  ts.source = c.ship;
  const WatchOptions wo = g_options;
  Outcome out;
  out.c = c;
  const WatchResult r = watch_series(ts, "nomoto2", model.params, wo);
  const double end = ts.t_s.back();
  const double clean_until = c.kind == "clean" ? end : c.change_s;
  out.clean_hours = (clean_until - std::min(wo.warm_up_s, clean_until)) / 3600.0;
  const std::string want = c.kind == "helm" ? "rudder_bias" : c.kind == "delay" ? "sensor_delay" : "nomoto2";
  if (std::getenv("WATCH_BENCH_VERBOSE")) {
    std::fprintf(stderr, "%s %s %s sea %g change %.0f:", c.ship.c_str(), c.law.c_str(), c.kind.c_str(), c.sea_rms,
                 c.change_s);
    for (const auto& a : r.alarms)
      std::fprintf(stderr, " [%.0f det %.0f began %.0f %s by %s %s]", a.t_s, a.detected_s, a.began_s, a.effect.c_str(), a.direction.c_str(),
                   a.params.empty() ? "" : std::to_string(a.params[0].value).c_str());
    std::fprintf(stderr, "\n");
  }
  for (const auto& a : r.alarms) {
    if (a.detected_s < clean_until) {
      ++out.false_alarms;
    } else if (!out.detected && a.t_s <= c.change_s + 300) {
      out.detected = true;
      out.delay_s = a.t_s - c.change_s;
      out.named = a.effect == want;
      const double truth = c.kind == "helm"    ? ship_bias
                           : c.kind == "delay" ? 1.0
                                               : 0.8 * model.params[*model.model.find_param("K")];
      for (const auto& p : a.params) out.covered = out.named && p.ci95_low <= truth && truth <= p.ci95_high;
    }
  }
  if (time_ticks) {  // the 10 Hz path alone: the detector, without the naming fits
    Detector d("nomoto2", model.params, wo, true, ship.speed_mps);
    out.tick_us.reserve(ts.size());
    for (size_t i = 0; i < ts.size(); ++i) {
      const auto t0 = std::chrono::steady_clock::now();
      d.step(ts.t_s[i], ts.heading_deg[i], ts.yaw_rate_degps[i], ts.rudder_deg[i]);
      out.tick_us.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
    }
  }
  return out;
}

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(std::floor(q * (v.size() - 1) + 0.5)))];
}

void row(const char* name, const std::vector<Outcome>& all, const std::vector<Outcome>& clean) {
  int n = 0, det = 0, named = 0, covered = 0, fa = 0;
  double hours = 0;
  std::vector<double> delays, ticks;
  for (const auto& o : all) {
    ++n;
    det += o.detected;
    named += o.detected && o.named;
    covered += o.covered;
    if (o.detected) delays.push_back(o.delay_s);
    fa += o.false_alarms;
    hours += o.clean_hours;
  }
  for (const auto& o : clean) {
    fa += o.false_alarms;
    hours += o.clean_hours;
    ticks.insert(ticks.end(), o.tick_us.begin(), o.tick_us.end());
  }
  std::printf("| %-27s | %4d | %6.1f %% | %7.1f s | %6.1f %% | %6.1f %% | %6.2f (%d in %.1f h) | %s |\n", name, n,
              n ? 100.0 * det / n : NAN, quantile(delays, 0.95), det ? 100.0 * named / det : NAN,
              named ? 100.0 * covered / named : NAN,
              hours > 0 ? 24.0 * fa / hours : NAN, fa, hours,
              ticks.empty() ? "" : (std::to_string(quantile(ticks, 0.99)).substr(0, 5) + " us").c_str());
}

}  // namespace

int main(int argc, char** argv) {
  int runs = 40, clean = 10;
  unsigned seed = 2026;
  std::string laws = "both";
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--runs")) runs = std::atoi(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--clean")) clean = std::atoi(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--seed")) seed = static_cast<unsigned>(std::atoi(argv[i + 1]));
    else if (!std::strcmp(argv[i], "--law")) laws = argv[i + 1];
    else if (!std::strcmp(argv[i], "--block")) g_options.block_s = std::atof(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--k")) g_options.cusum_k = std::atof(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--warm-up")) g_options.warm_up_s = std::atof(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--delay-direction")) g_options.delay_direction = std::atoi(argv[i + 1]) != 0;
    else {
      std::fprintf(stderr, "watch_bench: unknown option %s\n", argv[i]);
      return 2;
    }
  }
  const std::vector<std::string> ships = {"nomoto_freighter.toml", "fujino_table2_unstable.toml"};
  std::vector<std::string> law_names = {"hysteresis", "pid"};
  if (laws != "both") law_names = {laws};
  std::mt19937 g(seed);
  // (a change within the warm-up is the norm by design: each comes at least 5 min after it)
  std::uniform_real_distribution<double> when(g_options.warm_up_s + 300.0, 3300.0);
  std::vector<Outcome> changes, cleans;
  for (int i = 0; i < runs; ++i) {
    const char* kinds[] = {"helm", "K", "delay"};
    Case c{ships[i % 2], law_names[(i / 2) % law_names.size()], kinds[(i / 4) % 3],
           (i / 8) % 2 ? 3.0 : 2.0, when(g), seed + 1000 + static_cast<unsigned>(i)};
    changes.push_back(run_case(c, false));
  }
  for (int i = 0; i < clean; ++i) {
    Case c{ships[i % 2], law_names[(i / 2) % law_names.size()], "clean", (i / 4) % 2 ? 3.0 : 2.0, NAN,
           seed + 5000 + static_cast<unsigned>(i)};
    cleans.push_back(run_case(c, true));
  }
  std::printf("| runs                        |    N | detected | delay p95 | named ok | in ci95  | false alarms / 24 h  | tick p99 |\n");
  std::printf("|---|---|---|---|---|---|---|---|\n");
  row("all", changes, cleans);
  for (const std::string kind : {"helm", "K", "delay"})
    for (const auto& law : law_names) {
      std::vector<Outcome> sel;
      for (const auto& o : changes)
        if (o.c.kind == kind && o.c.law == law) sel.push_back(o);
      row(((kind == "helm" ? "helm 1 deg / " : kind == "K" ? "K -20 % / " : "delay 1 s / ") + law).c_str(), sel, {});
    }
  for (const auto& ship : ships) {
    std::vector<Outcome> sel, cl;
    for (const auto& o : changes)
      if (o.c.ship == ship) sel.push_back(o);
    for (const auto& o : cleans)
      if (o.c.ship == ship) cl.push_back(o);
    row(ship.substr(0, ship.find('.')).c_str(), sel, cl);
  }
  for (const auto& law : law_names) {
    std::vector<Outcome> sel;
    for (const auto& o : cleans)
      if (o.c.law == law) sel.push_back(o);
    row(("clean hours / " + law).c_str(), {}, sel);
  }
  return 0;
}
