#pragma once
// The nomoto CLI's verbs: one file each in apps/verbs/, registered by name
// like the effects and the laws, so a new verb is one file:
//
//   class MyVerb final : public Verb { CLI::App* add(CLI::App& app) override; int run() override; };
//   NOMOTO_REGISTER_VERB(my_verb, 90, MyVerb);   // 90: its place in the help
#include <CLI/CLI.hpp>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace nomoto::cli {

class Verb {
 public:
  virtual ~Verb() = default;
  /// Adds the sub-command with its options to `app`; returns it.
  virtual CLI::App* add(CLI::App& app) = 0;
  /// Runs after a successful parse; returns the exit code. Throws
  /// CLI::ValidationError for a bad combination of options (exit 2), any other
  /// std::exception for a failure (exit 2, "nomoto: error: ...").
  virtual int run() = 0;
};

using VerbFactory = std::function<std::unique_ptr<Verb>()>;
bool register_verb(const std::string& name, int order, VerbFactory make);
/// The registered verbs, in help order.
std::vector<std::pair<std::string, VerbFactory>> registered_verbs();

}  // namespace nomoto::cli

#define NOMOTO_REGISTER_VERB(id, order, Class) \
  static const bool nomoto_verb_registered_##id = \
      ::nomoto::cli::register_verb(#id, order, [] { return std::make_unique<Class>(); })
