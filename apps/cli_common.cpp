#include "cli_common.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include <algorithm>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <system_error>

#include "nomoto/lcm/log.hpp"
#include "nomoto/lcm/signing.hpp"
#include "nomoto/model/plausibility.hpp"
#include "processes.hpp"

namespace nomoto::cli {
namespace {
extern "C" void on_signal(int) { nomoto::request_stop(); }
extern "C" void on_handover(int) { nomoto::request_handover(); }
}  // namespace

void install_stop_handlers() {
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGTERM, &sa, nullptr);
  sigaction(SIGINT, &sa, nullptr);
  std::signal(SIGPIPE, SIG_IGN);
  struct sigaction ho {};
  ho.sa_handler = on_handover;
  sigemptyset(&ho.sa_mask);
  sigaction(SIGUSR1, &ho, nullptr);
}

std::shared_ptr<const SigningKey> read_key_option(const std::string& path) {
  try {
    return read_key(path);
  } catch (const std::exception& e) {
    throw CLI::ValidationError("--key", e.what());
  }
}

}  // namespace nomoto::cli

#include "nomoto/model/plugin.hpp"

namespace nomoto::cli {
void PluginArgs::load() const {
  for (const auto& p : paths) load_plugin(p);
}
}  // namespace nomoto::cli

namespace nomoto::cli {
namespace fs = std::filesystem;

std::string installed_ships_dir() {
  const std::string bin = self_dir();
  if (bin.empty()) return {};
  return (fs::path(bin).parent_path() / "share" / "nomoto" / "ships").lexically_normal().string();
}

std::vector<std::string> ship_search_dirs() {
  std::vector<std::string> dirs;
  if (const std::string d = installed_ships_dir(); !d.empty()) dirs.push_back(d);
#if defined(NOMOTO_BUILD_TREE) && defined(NOMOTO_SOURCE_SHIPS_DIR)
  // a binary still in its build tree finds the clone's ships/ (an installed one never does)
  std::error_code ec;
  if (fs::equivalent(self_dir(), NOMOTO_BUILD_TREE, ec)) dirs.push_back(NOMOTO_SOURCE_SHIPS_DIR);
#endif
  return dirs;
}

std::string find_ship_file(const std::string& name) {
  std::error_code ec;
  const fs::path given(name);
  // a bare name (no folder in it) is looked up in the ship folders
  if (fs::exists(given, ec) || given.is_absolute() || given.has_parent_path()) return name;
  std::string looked;
  for (const auto& d : ship_search_dirs()) {
    const fs::path p = fs::path(d) / name;
    if (fs::is_regular_file(p, ec)) return p.string();
    looked += (looked.empty() ? "" : ", ") + d;
  }
  throw ShipError("cannot open ship file " + name + ": not in the working directory (" +
                  fs::current_path(ec).string() + ")" +
                  (looked.empty() ? std::string() : " nor in the ship files of this nomoto (" + looked + ")"));
}

namespace {
/// "" if `dir` is a folder this process may write into, else why not. A
/// file is made in it and removed (a read-only or virtual file system, such
/// as /proc, refuses it where access() would not, for root among others).
std::string writable_folder(const fs::path& dir, const std::string& path) {
  std::error_code ec;
  const fs::path d = dir.empty() ? fs::path(".") : dir;
  if (!fs::exists(d, ec))
    return path + ": folder " + d.string() + " does not exist (nothing above the path given is created: make it first)";
  if (!fs::is_directory(d, ec)) return path + ": " + d.string() + " is not a folder";
  if (::access(d.c_str(), W_OK | X_OK) != 0) return path + ": folder " + d.string() + " is not writable";
  const std::string probe = (d / (".nomoto-probe-" + std::to_string(::getpid()))).string();
  const int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0600);
  if (fd < 0 && errno != EEXIST)
    return path + ": cannot write in folder " + d.string() + " (" + std::strerror(errno) + ")";
  if (fd >= 0) {
    ::close(fd);
    ::unlink(probe.c_str());
  }
  return {};
}

/// "" if the file `path` (absent, in an existing folder) can be made: it is
/// made and removed at once; else why not.
std::string can_make_file(const std::string& path) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd < 0) return errno == EEXIST ? std::string() : path + ": cannot be written (" + std::strerror(errno) + ")";
  ::close(fd);
  ::unlink(path.c_str());
  return {};
}
}  // namespace

CLI::Validator output_file() {
  return CLI::Validator(
      [](std::string& path) -> std::string {
        if (path == "-") return {};
        std::error_code ec;
        if (path.empty()) return "empty output path";
        if (fs::is_directory(path, ec)) return path + " is a folder, not a file";
        if (fs::exists(path, ec)) {
          if (::access(path.c_str(), W_OK) != 0) return path + " exists and is not writable";
          if (!fs::is_regular_file(path, ec)) return {};  // a device or a pipe: written as it is
          const int fd = ::open(path.c_str(), O_WRONLY | O_CLOEXEC);  // (never truncated by the check)
          if (fd < 0) return path + " exists and cannot be written (" + std::strerror(errno) + ")";
          ::close(fd);
          return {};
        }
        if (auto why = writable_folder(fs::path(path).parent_path(), path); !why.empty()) return why;
        return can_make_file(path);
      },
      "FILE (writable)", "output_file");
}

CLI::Validator output_dir() {
  return CLI::Validator(
      [](std::string& path) -> std::string {
        std::error_code ec;
        if (path.empty()) return "empty output folder";
        fs::path p = fs::absolute(path, ec).lexically_normal();
        if (!p.has_filename()) p = p.parent_path();  // "diag/"
        if (fs::exists(p, ec)) return fs::is_directory(p, ec) ? writable_folder(p, path) : path + " is not a folder";
        // only the folder itself is made, never one above it: its parent must exist
        if (auto why = writable_folder(p.parent_path(), path); !why.empty()) return why;
        // probed by making it (and a file in it), then removed: the check leaves nothing
        if (::mkdir(p.c_str(), 0755) != 0) return path + ": cannot make the folder (" + std::strerror(errno) + ")";
        const std::string why = writable_folder(p, path);
        ::rmdir(p.c_str());
        return why;
      },
      "DIR (writable)", "output_dir");
}

CLI::Validator output_prefix() {
  return CLI::Validator(
      [](std::string& prefix) -> std::string {
        const fs::path p(prefix);
        // "dir/" is a prefix inside dir; "dir/compare_" one in dir
        return writable_folder(prefix.empty() || prefix.back() == '/' ? p : p.parent_path(), prefix);
      },
      "PREFIX (writable folder)", "output_prefix");
}

}  // namespace nomoto::cli

namespace nomoto::cli {

NamedLaw parse_named_law(const std::string& text, const std::string& option) {
  const auto colon = text.find(':');
  if (colon == std::string::npos || colon == 0)
    throw CLI::ValidationError(option, "'" + text + "': expected 'NAME: --law L OPTIONS'");
  NamedLaw e;
  e.name = text.substr(0, colon);
  while (!e.name.empty() && e.name.back() == ' ') e.name.pop_back();
  while (!e.name.empty() && e.name.front() == ' ') e.name.erase(0, 1);
  if (e.name.empty() || e.name.find_first_of(" \t\"") != std::string::npos)
    throw CLI::ValidationError(option, "'" + text + "': NAME must be one word");
  CLI::App sub{option + " " + e.name};
  LawArgs args;
  auto* law_opt = LawArgs::add_law_flag(&sub, args.law);
  args.add(&sub, false);
  std::vector<std::string> tokens;
  std::istringstream in(text.substr(colon + 1));
  for (std::string tok; in >> tok;) tokens.push_back(tok);
  std::reverse(tokens.begin(), tokens.end());  // CLI11 takes the arguments in reverse
  guard_numbers(sub);
  try {
    sub.parse(tokens);
  } catch (const CLI::ParseError& ex) {
    throw CLI::ValidationError(option, "'" + text + "': " + ex.what());
  }
  if (law_opt->count() == 0) throw CLI::ValidationError(option, "'" + text + "': give its --law");
  e.law = args.spec();
  e.law.make();  // its options are valid
  return e;
}

Ship ship_of_model(const std::string& model, const std::string& ship_file, const std::vector<std::string>& overrides,
                   FittedModel* fitted) {
  const bool model_is_ship = model.size() > 5 && model.compare(model.size() - 5, 5, ".toml") == 0;
  const std::string model_path = model_is_ship ? find_ship_file(model) : model;
  const FittedModel m = load_fitted_model(model_path);
  Ship ship;
  if (!ship_file.empty()) ship = load_ship(find_ship_file(ship_file), "", overrides);
  else if (model_is_ship) ship = load_ship(model_path, "", overrides);
  else if (!overrides.empty()) ship = ship_from_args(m.spec, [&] {
      std::vector<std::string> all = overrides;
      all.push_back("allow_unstable=true");
      const auto names = Model::parse(m.spec).param_names();
      for (size_t i = 0; i < names.size(); ++i) all.push_back(names[i] + "=" + flag_number(m.params[i]));
      return all;
    }());
  ship.allow_unstable = true;  // (the fitted model is what it is)
  ship.model = Model::parse(m.spec);
  ship.params = m.params;
  ship.source = model;
  if (fitted) *fitted = m;
  print_warnings(plausibility_warnings(ship, "the model " + model));
  return ship;
}

}  // namespace nomoto::cli

namespace nomoto::cli {

void print_warnings(const std::vector<std::string>& warnings) {
  for (const auto& w : warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
}

void warn_implausible_result(const std::vector<std::string>& names, const std::vector<double>& values, double L,
                             double U, const std::string& source) {
  PlausibilityInput in;
  first_order_indices(names, values, &in.K, &in.T);
  in.L = L;
  in.U = U;
  in.length_name = "--length";
  in.speed_name = "the recording's speed_mps";
  in.source = source;
  in.result = true;
  print_warnings(plausibility_warnings(in));
}

void ShipArgs::warn_implausible(const Ship& s) const {
  PlausibilityInput in;
  first_order_indices(s.model.param_names(), s.params, &in.K, &in.T);
  in.L = s.length_m;
  in.U = s.speed_mps;
  bool speed_overridden = std::isfinite(speed), length_overridden = std::isfinite(length);
  for (const auto& p : params) {
    speed_overridden |= p.rfind("speed_mps", 0) == 0;
    length_overridden |= p.rfind("length_m", 0) == 0;
  }
  in.speed_name = std::isfinite(speed) ? "--speed" : speed_overridden ? "--param speed_mps" : "speed_mps";
  in.length_name = std::isfinite(length) ? "--length" : length_overridden ? "--param length_m" : "length_m";
  in.source = ship_file.empty() ? "the command line's ship" : "the ship " + ship_file;
  if (!ship_file.empty() && speed_overridden) {
    try {  // the file's own speed: an override equal to it in knots was meant in knots
      in.file_speed = load_ship(find_ship_file(ship_file), "", {}).speed_mps;
    } catch (const std::exception&) {
    }
  }
  print_warnings(plausibility_warnings(in));
}

std::vector<ParamChange> param_changes(const ShipArgs& args, const Ship& base, const std::vector<std::string>& specs) {
  struct Item {
    double t;
    std::string assign, text;
  };
  std::vector<Item> items;
  for (const auto& text : specs) {
    const size_t at = text.rfind('@'), eq = text.find('=');
    if (at == std::string::npos || eq == std::string::npos || eq > at)
      throw CLI::ValidationError("--param-at", "'" + text + "': expected NAME=VALUE@T_S, e.g. K=0.07@600");
    std::string name = text.substr(0, eq);
    if (name.size() > 3 && name.compare(name.size() - 3, 3, "_nd") == 0) name.resize(name.size() - 3);
    const auto index = base.model.find_param(name);
    if (!index)
      throw CLI::ValidationError("--param-at", "'" + text + "': " + name + " is not a parameter of the model " +
                                 base.model.spec() + " (gear, length, speed and sea do not change mid-run)");
    if (base.model.param_info(*index).role == ParamRole::kRudderRate)
      throw CLI::ValidationError("--param-at", "'" + text + "': the gear's rate does not change mid-run");
    double t = NAN;  // (the one number parser: no hex, exponent-free text only where it is a decimal)
    if (!number_error(text.substr(at + 1), false, &t).empty() || !(t >= 0.0))
      throw CLI::ValidationError("--param-at", "'" + text + "': the time after @ must be a number of seconds >= 0");
    items.push_back({t, text.substr(0, at), text});
  }
  std::stable_sort(items.begin(), items.end(), [](const Item& a, const Item& b) { return a.t < b.t; });
  std::vector<ParamChange> out;
  ShipArgs a = args;
  a.warn = false;
  for (const auto& it : items) {
    a.params.push_back(it.assign);
    try {
      out.push_back({it.t, a.build().params});
    } catch (const std::exception& e) {
      throw CLI::ValidationError("--param-at", "'" + it.text + "': " + e.what());
    }
  }
  return out;
}

}  // namespace nomoto::cli
