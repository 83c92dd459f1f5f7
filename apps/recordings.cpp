// Recordings as the analysis verbs read them (recordings.hpp).
#include "recordings.hpp"

#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "cli_common.hpp"
#include "nomoto/ident/recording_check.hpp"
#include "nomoto/lcm/log.hpp"

namespace nomoto::cli {

TimeSeries read_recording(const std::string& path, std::shared_ptr<const SigningKey> key) {
  TimeSeries ts = read_series(path, std::move(key));
  if (ts.source.empty()) ts.source = path;
  for (const auto& n : ts.notes) std::fprintf(stderr, "note: %s: %s\n", path.c_str(), n.c_str());
  check_recording_units(ts);
  return ts;
}

std::vector<TimeSeries> read_recordings(const std::vector<std::string>& paths, std::shared_ptr<const SigningKey> key) {
  std::vector<std::string> contents;
  for (size_t i = 0; i < paths.size(); ++i) {
    std::ifstream in(paths[i], std::ios::binary);
    std::ostringstream ss;
    if (in) ss << in.rdbuf();
    contents.push_back(ss.str());
    if (!in) continue;  // read_series says why
    for (size_t j = 0; j < i; ++j)
      if (!contents[i].empty() && contents[i] == contents[j])
        throw std::invalid_argument(paths[j] + " and " + paths[i] + " have the same content: the same manoeuvre twice " +
                                    "(a file held out would be validated against itself); give each once");
  }
  std::vector<TimeSeries> out;
  for (const auto& p : paths) out.push_back(read_recording(p, key));
  return out;
}

void KeyArg::add(CLI::App* app) {
  app->add_option("--key", path,
                  "the rig's key (nomoto keygen): read an LCM log's loop messages only where signed with it (the "
                  "rest, and copies, dropped and counted); a hole in the signed stream is a flawed recording (exit 6)");
}

std::shared_ptr<const SigningKey> KeyArg::get() const { return path.empty() ? nullptr : read_key_option(path); }

}  // namespace nomoto::cli
