// nomoto: the command-line front end. Each verb (apps/verbs/, one file each,
// registered by name) parses, validates, builds and runs one thing from the
// library, printing a short report and writing files.
//
//   nomoto run      closed loop in process (law or helm programme) or over LCM -> CSV
//   nomoto indices  Fujino Table 2 hydrodynamic derivatives -> T1', T2', T3', K'
//   nomoto zigzag   Kempf zigzag analysis, Nomoto eqs. (10)-(15)
//   nomoto fit      output-error fit of a model spec to recordings
//   nomoto freq     frequency response points and K, T1, T2, T3
//   nomoto limit-cycle / kstar   describing function vs simulation, K*, T* (Fujino & Motora)
//   nomoto setpoint operator's course orders (HEADING_SETPOINT)
//   nomoto convert  LCM recording -> CSV
#include <CLI/CLI.hpp>
#include <cstdio>

#include "verb.hpp"

int main(int argc, char** argv) {
  CLI::App app{"nomoto: ship-steering simulator, autopilot and steering-quality identification "
               "(Nomoto et al. 1957; Fujino & Motora 1970)"};
  app.require_subcommand(1);
  std::vector<std::pair<CLI::App*, std::unique_ptr<nomoto::cli::Verb>>> verbs;
  for (auto& [name, make] : nomoto::cli::registered_verbs()) {
    auto v = make();
    CLI::App* sub = v->add(app);
    verbs.emplace_back(sub, std::move(v));
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  try {
    for (auto& [sub, verb] : verbs)
      if (sub->parsed()) return verb->run();
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "nomoto: error: %s\n", e.what());
    return 2;
  }
  return 0;
}
