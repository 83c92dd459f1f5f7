// nomoto: the command-line front end. Each verb (apps/verbs/, one file each,
// registered by name) parses, validates, builds and runs one thing from the
// library, printing a short report and writing files. `nomoto --help` lists
// the verbs; the README's table of them is checked against it
// (tests/verbs_test.sh).
//
// Exit codes: 0 success (and --help, --version), 2 a usage error or bad input
// (with a message, and a "did you mean" for a misspelled verb or option), as
// the verbs document otherwise; 6 a recording that is not whole (a cut or
// damaged LCM log: convert, fit, diagnose and every verb that reads one).
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>

#include "nomoto/lcm/log.hpp"
#include "nomoto/model/suggest.hpp"
#include "numbers.hpp"
#include "verb.hpp"

#ifndef NOMOTO_VERSION
#define NOMOTO_VERSION "unknown"
#endif


int main(int argc, char** argv) {
  CLI::App app{"nomoto: ship-steering simulator, autopilot and steering-quality identification "
               "(Nomoto et al. 1957; Fujino & Motora 1970). `nomoto help VERB` or `nomoto VERB --help` "
               "documents a verb; `man nomoto` has them all."};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("nomoto ") + NOMOTO_VERSION);
  std::vector<std::pair<CLI::App*, std::unique_ptr<nomoto::cli::Verb>>> verbs;
  std::vector<std::string> verb_names;
  for (auto& [name, make] : nomoto::cli::registered_verbs()) {
    auto v = make();
    CLI::App* sub = v->add(app);
    verb_names.push_back(sub->get_name());
    verbs.emplace_back(sub, std::move(v));
  }
  // `nomoto help [VERB]`: the same text as `nomoto [VERB] --help` (and the man page's)
  if (argc > 1 && std::string(argv[1]) == "help") {
    if (argc == 2) {
      std::fputs(app.help().c_str(), stdout);
      return 0;
    }
    if (argc > 3) {
      std::fprintf(stderr, "nomoto help: one verb at a time (nomoto help VERB)\n");
      return 2;
    }
    bool known = false;
    for (auto& [sub, verb] : verbs) known = known || sub->get_name() == argv[2];
    if (known) {  // exactly `nomoto VERB --help`
      static char help_flag[] = "--help";
      char* args[] = {argv[0], argv[2], help_flag, nullptr};
      try {
        app.parse(3, args);
      } catch (const CLI::ParseError& e) {
        return app.exit(e);
      }
      return 0;
    }
    const std::string guess = nomoto::closest_name(argv[2], verb_names);
    std::fprintf(stderr, "nomoto help: unknown verb '%s'%s (nomoto help lists them)\n", argv[2],
                 guess.empty() ? "" : ("; did you mean '" + guess + "'?").c_str());
    return 2;
  }
  // An unknown verb is an error even with --help after it (CLI11 would print
  // the main help and exit 0).
  if (argc > 1 && argv[1][0] != '-' &&
      std::find(verb_names.begin(), verb_names.end(), argv[1]) == verb_names.end()) {
    const std::string guess = nomoto::closest_name(argv[1], verb_names);
    std::fprintf(stderr, "nomoto: unknown verb '%s'%s; the verbs: ", argv[1],
                 guess.empty() ? "" : ("; did you mean '" + guess + "'?").c_str());
    for (size_t i = 0; i < verb_names.size(); ++i) std::fprintf(stderr, "%s%s", i ? ", " : "", verb_names[i].c_str());
    std::fprintf(stderr, " (nomoto --help)\n");
    return 2;
  }
  nomoto::cli::guard_numbers(app);  // every number through one parser (numbers.hpp)
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // a misspelled option: the suggestion first, then CLI11's own message
    if (e.get_exit_code() != 0) {
      for (auto& [sub, verb] : verbs) {
        if (!sub->parsed()) continue;
        std::vector<std::string> options;
        for (const CLI::Option* o : sub->get_options())
          for (const auto& l : o->get_lnames()) options.push_back("--" + l);
        for (const auto& extra : sub->remaining()) {
          if (extra.rfind("--", 0) != 0) continue;
          const std::string word = extra.substr(0, extra.find('='));
          const std::string guess = nomoto::closest_name(word, options);
          if (!guess.empty())
            std::fprintf(stderr, "nomoto %s: unknown option %s: did you mean %s?\n", sub->get_name().c_str(),
                         word.c_str(), guess.c_str());
        }
      }
    }
    return app.exit(e) == 0 ? 0 : 2;  // 0: --help, --version
  }
  try {
    for (auto& [sub, verb] : verbs)
      if (sub->parsed()) return verb->run();
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return 2;
  } catch (const nomoto::FlawedLog& e) {  // a recording that is not whole: as convert says it
    std::fprintf(stderr, "nomoto: error: %s: exit 6\n", e.what());
    return 6;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "nomoto: error: %s\n", e.what());
    return 2;
  }
  return 0;
}
