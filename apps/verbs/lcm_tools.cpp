// nomoto setpoint and nomoto convert: an operator's course orders on
// HEADING_SETPOINT, and an LCM recording of a run to the CSV.
//
//   courses (arguments or stdin) --> SetpointSender --> HEADING_SETPOINT
//   LCM log --> read_lcm_log, log_gaps --> CSV
#include <poll.h>

#include <cmath>
#include <csignal>
#include <cstdio>
#include <iostream>

#include "../cli_common.hpp"
#include "../recordings.hpp"
#include "nomoto/io/nmea.hpp"
#include "../verb.hpp"
#include "nomoto/io/csv.hpp"
#include "nomoto/lcm/log.hpp"
#include "nomoto/lcm/nodes.hpp"

namespace nomoto::cli {
namespace {

/// `nomoto setpoint`: the order was sent but no autopilot's status shows it taken.
constexpr int kExitNotTaken = 4;

class SetpointVerb final : public Verb {
 public:
  CLI::App* add(CLI::App& app) override {
    auto* sp = app.add_subcommand("setpoint", "operator: publish HEADING_SETPOINT course orders to the autopilot "
                                              "(the courses given, or one per line from stdin)");
    sp->add_option("courses", courses_, "courses to steer [deg]");
    sp->add_option("--lcm-url", node_.common.lcm_url, "LCM URL (default: LCM's default)");
    sp->add_option("--key", key_.path, "the rig's key (nomoto keygen): sign the orders (an autopilot of a signed loop "
                                       "takes no other) and hear only signed statuses");
    sp->add_option("--ch-heading-setpoint", node_.common.channels.heading_setpoint, "channel")->capture_default_str();
    sp->add_option("--ch-autopilot-status", node_.common.channels.autopilot_status, "channel")->capture_default_str();
    sp->add_option("--wait", wait_s_,
                   "first wait up to this long for an autopilot to be heard on AUTOPILOT_STATUS [s] (a loop "
                   "that is still starting)")
        ->check(CLI::Range(0.0, 3600.0))
        ->capture_default_str();
    sp->add_option("--confirm", confirm_s_,
                   "after each order, wait up to this long for an autopilot's status steering it [s]; none: "
                   "exit 4, nobody took the order")
        ->check(CLI::Range(0.0, 3600.0))
        ->capture_default_str();
    sp->add_flag("--hold", hold_,
                 "keep the order: stay, and order the course again whenever an autopilot's status steers another "
                 "(a restarted autopilot back on its start course, another order), saying so; until stopped "
                 "(Ctrl-C) or, from stdin, the input ends");
    return sp;
  }

  int run() override {
    node_.common.key = key_.get();
    SetpointSender s(node_.common);
    if (!s.good()) throw std::runtime_error("cannot open LCM");
    if (wait_s_ > 0 && !s.wait_for_autopilot(wait_s_))
      std::fprintf(stderr, "nomoto setpoint: no autopilot heard on %s within %g s; sending anyway\n",
                   node_.common.channels.autopilot_status.c_str(), wait_s_);
    int rc = 0;
    long sent = 0, ignored = 0;
    auto send = [&](double c) {
      if (!std::isfinite(c) || std::abs(c) > 1e5)
        throw std::invalid_argument("course " + std::to_string(c) + " deg: must be a finite number within +-1e5 deg");
      s.send(c);
      ++sent;
      if (confirm_s_ <= 0) {
        std::printf("HEADING_SETPOINT %.3f deg sent (not confirmed: --confirm 0)\n", c);
      } else if (s.confirmed(c, confirm_s_)) {
        std::printf("HEADING_SETPOINT %.3f deg sent; the autopilot (source %lld) steers it\n", c,
                    static_cast<long long>(s.last_status_source()));
      } else {
        std::printf("HEADING_SETPOINT %.3f deg sent, but no autopilot took it: %s within %g s\n", c,
                    s.statuses_heard() == 0 ? ("nothing heard on " + node_.common.channels.autopilot_status).c_str()
                                            : "no status steering it",
                    confirm_s_);
        rc = kExitNotTaken;
      }
      std::fflush(stdout);
    };
    // --hold: the last order kept (until stopped, or until the next line)
    double held = NAN;
    long reorders = 0;
    auto keep = [&](double seconds, int fd) {
      double steered = NAN;
      while (std::isfinite(held) && !stop_requested() && s.drifted(held, seconds, fd, &steered)) {
        ++reorders;
        if (reorders <= 10 || reorders % 100 == 0)
          std::fprintf(stderr,
                       "nomoto setpoint: the autopilot (source %lld) steers %.3f deg, not the ordered %.3f deg: "
                       "ordering it again (%ld time%s)\n",
                       static_cast<long long>(s.last_status_source()), steered, held, reorders,
                       reorders == 1 ? "" : "s");
        s.send(held);
      }
    };
    if (hold_) {
      std::signal(SIGINT, [](int) { request_stop(); });
      std::signal(SIGTERM, [](int) { request_stop(); });
    }
    if (!courses_.empty()) {
      for (double c : courses_) send(c);
      if (hold_) {
        held = courses_.back();
        while (!stop_requested()) keep(1.0, -1);
      }
      return rc;
    }
    std::string line;
    for (;;) {
      if (hold_ && std::isfinite(held) && std::cin.rdbuf()->in_avail() <= 0)
        while (!stop_requested() && !stdin_ready()) keep(1.0, 0);
      if (stop_requested() || !std::getline(std::cin, line)) break;
      if (line.empty() || line[0] == '#') continue;
      // the whole line one decimal number of degrees (not "20abc", "2O", "0x10", "nan")
      const size_t a = line.find_first_not_of(" \t\r"), b = line.find_last_not_of(" \t\r");
      const std::string word = a == std::string::npos ? std::string() : line.substr(a, b - a + 1);
      if (word.empty()) continue;
      char* end = nullptr;
      const double c = std::strtod(word.c_str(), &end);
      const bool decimal = !word.empty() && word.find_first_not_of("+-.0123456789eE") == std::string::npos;
      if (!decimal || end != word.c_str() + word.size() || !std::isfinite(c) || std::abs(c) > 1e5) {
        std::fprintf(stderr, "nomoto setpoint: '%s' is not a course in degrees (a decimal number within +-1e5); "
                     "ignored, nothing sent\n", line.c_str());
        ++ignored;
        continue;
      }
      send(c);
      held = c;
    }
    if (sent == 0 && !stop_requested()) {  // an operator's order that went nowhere is never a success
      std::fprintf(stderr, "nomoto setpoint: no course sent (%s): exit 2\n",
                   ignored ? (std::to_string(ignored) + " line" + (ignored == 1 ? "" : "s") + " not a course").c_str()
                           : "no course given, and none on stdin");
      return 2;
    }
    return rc;
  }

 private:
  /// The operator's next line is there (or the input has ended).
  static bool stdin_ready() {
    pollfd p{0, POLLIN, 0};
    return ::poll(&p, 1, 0) > 0;
  }
  bool hold_ = false;
  double wait_s_ = 0.0, confirm_s_ = 2.0;
  std::vector<double> courses_;
  NodeArgs node_;
  KeyArg key_;
};

class ConvertVerb final : public Verb {
 public:
  CLI::App* add(CLI::App& app) override {
    auto* convert = app.add_subcommand("convert", "a recording to the CSV (README, \"Data format\"): an LCM log of a "
                                                  "run, or an NMEA 0183 log of a sea trial; a CSV to an NMEA log");
    convert->add_option("log", in_, "LCM log (lcm-logger or nomoto-record), NMEA 0183 log, or CSV (with --nmea)")->required();
    auto* csv = convert->add_option("--csv", csv_, "output CSV")->check(output_file());
    auto* nmea = convert->add_option("--nmea", nmea_, "output NMEA 0183 log of a CSV recording (ZDA, HDT, ROT, RSA, VHW)")
                     ->check(output_file());
    csv->excludes(nmea);
    key_.add(convert);
    convert->add_option("--rate", rate_, "resample an NMEA log's rows to this uniform rate [Hz] (default: a row per "
                                         "heading sentence); with --nmea, the sentences' rate")
        ->check(CLI::PositiveNumber);
    convert->add_option("--start-utc", start_utc_, "with --nmea: the UTC of the run's t = 0 (ISO 8601 or epoch seconds)");
    return convert;
  }

  int run() override {
    if (csv_.empty() && nmea_.empty()) throw CLI::ValidationError("convert", "give --csv OUT.csv (or --nmea OUT.nmea)");
    if (!nmea_.empty()) return to_nmea();
    if (is_nmea_log(in_)) return from_nmea();
    if (rate_ > 0) throw CLI::ValidationError("--rate", "resamples an NMEA log; " + in_ + " is an LCM log");
    LogReadReport rep;
    const auto key = key_.get();
    const std::vector<LogRun> runs = read_lcm_runs(in_, Channels{}, &rep, key);
    long missing = 0, jumps = 0;
    for (const auto& g : log_gaps(in_, Channels{}, key)) {
      bool ours = false;
      for (const auto& r : runs) {
        ours = ours || g.source == r.ship_source;
        for (long long p : r.pilot_sources) ours = ours || g.source == p;
      }
      if (ours) missing += g.missing, jumps += g.jumps;
    }
    std::vector<std::string> out;
    for (size_t i = 0; i < runs.size(); ++i) {
      out.push_back(i == 0 ? csv_ : run_file(csv_, i + 1));
      write_csv(runs[i].series, out.back());
    }
    std::printf("%s: %s; %ld sequence gaps%s in the authoritative streams -> %s\n", in_.c_str(),
                rep.summary().c_str(), missing, jumps ? (", " + std::to_string(jumps) + " jumps").c_str() : "",
                csv_.c_str());
    std::printf("  %s\n", rep.signatures().c_str());
    if (runs.size() > 1) {
      // a restart is an event, never a silent loss: each run to its own CSV
      for (size_t i = 0; i < runs.size(); ++i) {
        const auto& r = runs[i];
        std::printf("  run %zu: %zu ticks of ship source %lld, t = %.1f..%.1f s%s -> %s\n", i + 1, r.series.size(),
                    r.ship_source, r.series.t_s.empty() ? 0.0 : r.series.t_s.front(),
                    r.series.t_s.empty() ? 0.0 : r.series.t_s.back(),
                    i == 0 ? "" : (r.restart ? ", the ship restarted (RESTART) " + gap(runs[i - 1], r) + " after run " + std::to_string(i)
                                             : ", a new ship " + gap(runs[i - 1], r) + " after run " + std::to_string(i)).c_str(),
                    out[i].c_str());
      }
    }
    if (rep.incomplete()) {
      // the CSV holds what was read; the exit code says it is not the whole run
      std::fprintf(stderr, "nomoto convert: %s is not a whole recording (see above): exit 6\n", in_.c_str());
      return 6;
    }
    return 0;
  }

 private:
  int from_nmea() const {
    NmeaLogReport rep;
    const TimeSeries ts = read_nmea_log(in_, &rep, rate_);
    write_csv(ts, csv_);
    std::printf("%s: NMEA 0183, %s%s -> %s\n", in_.c_str(), rep.summary().c_str(),
                rate_ > 0 ? (", resampled to " + flag_number(rate_) + " Hz").c_str() : "", csv_.c_str());
    for (const auto& e : rep.first_errors) std::printf("  %s\n", e.c_str());
    return 0;
  }
  int to_nmea() const {
    const TimeSeries ts = read_series(in_, key_.get());
    NmeaLogOptions o;
    if (rate_ > 0) o.rate_hz = rate_;
    if (!start_utc_.empty() && !parse_utc(start_utc_, &o.start_utc_s))
      throw CLI::ValidationError("--start-utc", "'" + start_utc_ + "': expected ISO 8601 (2027-01-01T00:00:00Z) or epoch seconds");
    write_nmea_log(ts, nmea_, o);
    std::printf("%s: %zu rows -> %s: ZDA, HDT%s%s%s at %g Hz\n", in_.c_str(), ts.size(), nmea_.c_str(),
                ts.has_yaw_rate() ? ", ROT" : "", ts.has_rudder() ? ", RSA" : "", ts.has_speed() ? ", VHW" : "", o.rate_hz);
    return 0;
  }

  /// OUT.csv -> OUT.runN.csv
  static std::string run_file(const std::string& csv, size_t n) {
    const auto slash = csv.find_last_of('/');
    const auto dot = csv.find_last_of('.');
    const std::string tag = ".run" + std::to_string(n);
    if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return csv + tag;
    return csv.substr(0, dot) + tag + csv.substr(dot);
  }
  static std::string gap(const LogRun& a, const LogRun& b) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.1f s", b.log_start_s - a.log_end_s);
    return buf;
  }

  std::string in_, csv_, nmea_, start_utc_;
  KeyArg key_;
  double rate_ = 0;
};

}  // namespace

NOMOTO_REGISTER_VERB(setpoint, 80, SetpointVerb);
NOMOTO_REGISTER_VERB(convert, 90, ConvertVerb);

}  // namespace nomoto::cli
