// nomoto zigzag: Kempf zigzag analysis, Nomoto 1957 eqs. (10)-(15), with the
// residual-helm correction; K*, T* of Fujino's modified zigzags.
//
//   CSV / LCM log --> analyse_zigzag --> report, JSON
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "../cli_common.hpp"
#include "../recordings.hpp"
#include "../verb.hpp"
#include "nomoto/ident/zigzag.hpp"
#include "nomoto/report/json.hpp"
#include "nomoto/lcm/log.hpp"

namespace nomoto::cli {
namespace {

class ZigzagVerb final : public Verb {
 public:
  CLI::App* add(CLI::App& app) override {
    auto* zz = app.add_subcommand("zigzag", "Kempf zigzag analysis (Nomoto 1957 eqs. 10-15, residual-helm correction)");
    zz->add_option("file", file_, "recording: CSV or LCM log")->required();
    zz->add_option("--json", json_, "write the result as JSON here ('-': stdout)")->check(output_file());
    zz->add_option("--length", length_, "ship length L [m], for K', T'");
    zz->add_option("--speed", speed_, "speed U [m/s], for K', T' (default: the speed_mps column)");
    return zz;
  }

  int run() override {
    const auto ts = read_recording(file_);
    const auto z = analyse_zigzag(ts);
    if (!std::isfinite(z.K) || !std::isfinite(z.T))
      throw std::runtime_error(file_ + ": the zigzag analysis found no finite K, T (K = " + std::to_string(z.K) +
                               ", T = " + std::to_string(z.T) + "): is this a zigzag of a ship at speed?");
    FILE* out = json_ == "-" ? stderr : stdout;
    std::fprintf(out, "%s: %s", file_.c_str(), z.report().c_str());
    double U = speed_;
    if (!std::isfinite(U) && ts.has_speed()) U = ts.speed_mps.front();
    if (std::isfinite(length_) && std::isfinite(U) && U > 0)
      std::fprintf(out, "  nondimensional (L = %g m, U = %g m/s): K' = %.4g, T' = %.4g\n", length_, U,
                   z.K * length_ / U, z.T * U / length_);
    std::fflush(out);
    warn_implausible_result({"nomoto1.K", "nomoto1.T"}, {z.K, z.T}, length_, U, "Kempf's analysis of " + file_);
    write_json(to_json(z, file_, length_, U), json_);
    return 0;
  }

 private:
  std::string file_, json_;
  double length_ = NAN, speed_ = NAN;
};

}  // namespace

NOMOTO_REGISTER_VERB(zigzag, 30, ZigzagVerb);

}  // namespace nomoto::cli
