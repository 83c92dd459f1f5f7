// nomoto setpoint and nomoto convert: an operator's course orders on
// HEADING_SETPOINT, and an LCM recording of a run to the CSV.
//
//   courses (arguments or stdin) --> SetpointSender --> HEADING_SETPOINT
//   LCM log --> read_lcm_log, log_gaps --> CSV
#include <cmath>
#include <cstdio>
#include <iostream>

#include "../cli_common.hpp"
#include "../verb.hpp"
#include "nomoto/io/csv.hpp"
#include "nomoto/lcm/log.hpp"
#include "nomoto/lcm/nodes.hpp"

namespace nomoto::cli {
namespace {

class SetpointVerb final : public Verb {
 public:
  CLI::App* add(CLI::App& app) override {
    auto* sp = app.add_subcommand("setpoint", "operator: publish HEADING_SETPOINT course orders to the autopilot "
                                              "(the courses given, or one per line from stdin)");
    sp->add_option("courses", courses_, "courses to steer [deg]");
    sp->add_option("--lcm-url", node_.common.lcm_url, "LCM URL (default: LCM's default)");
    sp->add_option("--ch-heading-setpoint", node_.common.channels.heading_setpoint, "channel")->capture_default_str();
    return sp;
  }

  int run() override {
    SetpointSender s(node_.common);
    if (!s.good()) throw std::runtime_error("cannot open LCM");
    auto send = [&](double c) {
      if (!std::isfinite(c) || std::abs(c) > 1e5)
        throw std::invalid_argument("course " + std::to_string(c) + " deg: must be a finite number within +-1e5 deg");
      s.send(c);
      std::printf("HEADING_SETPOINT %.3f deg sent\n", c);
      std::fflush(stdout);
    };
    if (!courses_.empty()) {
      for (double c : courses_) send(c);
      return 0;
    }
    std::string line;
    while (std::getline(std::cin, line)) {
      if (line.empty() || line[0] == '#') continue;
      char* end = nullptr;
      const double c = std::strtod(line.c_str(), &end);
      if (end == line.c_str()) {
        std::fprintf(stderr, "nomoto: '%s' is not a course in degrees; ignored\n", line.c_str());
        continue;
      }
      send(c);
    }
    return 0;
  }

 private:
  std::vector<double> courses_;
  NodeArgs node_;
};

class ConvertVerb final : public Verb {
 public:
  CLI::App* add(CLI::App& app) override {
    auto* convert = app.add_subcommand("convert", "LCM recording of a run to the CSV (README, \"Data format\")");
    convert->add_option("log", in_, "LCM log file (lcm-logger or nomoto-record)")->required();
    convert->add_option("--csv", csv_, "output CSV")->required();
    return convert;
  }

  int run() override {
    LogReadReport rep;
    auto ts = read_lcm_log(in_, Channels{}, &rep);
    long missing = 0, jumps = 0;
    for (const auto& g : log_gaps(in_))
      if (g.source == rep.ship_source || g.source == rep.pilot_source) missing += g.missing, jumps += g.jumps;
    write_csv(ts, csv_);
    std::printf("%s: %s; %ld sequence gaps%s in the authoritative streams -> %s\n", in_.c_str(),
                rep.summary().c_str(), missing, jumps ? (", " + std::to_string(jumps) + " jumps").c_str() : "",
                csv_.c_str());
    return 0;
  }

 private:
  std::string in_, csv_;
};

}  // namespace

NOMOTO_REGISTER_VERB(setpoint, 80, SetpointVerb);
NOMOTO_REGISTER_VERB(convert, 90, ConvertVerb);

}  // namespace nomoto::cli
