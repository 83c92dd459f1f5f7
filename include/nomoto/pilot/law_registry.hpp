#pragma once
/// Autopilot laws by name, like the model effects: a law is one file that
/// defines its class and registers it with its options (name, default, help;
/// degrees at the edge). The CLI, the autopilot process and the in-process
/// loop build every law through this registry, so a new law needs nothing
/// else:
///
///   NOMOTO_REGISTER_LAW(my_law, {"my_law", "one line of what it does",
///       {{"my_gain", 1.0, "my_law: gain [deg/deg]"}},
///       [](const nomoto::LawParams& p) { return std::make_unique<MyLaw>(p.get("my_gain")); },
///       [](const nomoto::LawParams& p) { return "my_law: gain " + std::to_string(p.get("my_gain")); }});

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "nomoto/pilot/laws.hpp"

namespace nomoto {

/// One option of a law: the CLI flag is --name. A NaN default means "not
/// given" (the law then derives it, e.g. psi* = delta*).
struct LawOption {
  std::string name;
  double default_value;
  std::string help;
};

/// The option values a law is built from: those given, else the defaults.
class LawParams {
 public:
  LawParams(const std::vector<LawOption>& options, const std::map<std::string, double>& given);
  /// The value of an option of this law; std::invalid_argument for another name.
  double get(const std::string& name) const;

 private:
  std::map<std::string, double> values_;
};

struct LawInfo {
  std::string name;
  std::string summary;
  std::vector<LawOption> options;
  std::function<std::unique_ptr<Law>(const LawParams&)> make;
  std::function<std::string(const LawParams&)> describe;
};

/// Registers a law (at static initialisation). Throws on a duplicate name.
bool register_law(LawInfo info);
/// The law of this name; std::invalid_argument listing the known ones.
const LawInfo& law_info(const std::string& name);
std::vector<std::string> law_names();
/// Every option of every law, each name once (laws may share an option).
std::vector<LawOption> all_law_options();

}  // namespace nomoto

#define NOMOTO_REGISTER_LAW(id, ...) \
  static const bool nomoto_law_registered_##id = ::nomoto::register_law(::nomoto::LawInfo __VA_ARGS__)
