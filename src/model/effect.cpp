#include "nomoto/model/effect.hpp"

#include <algorithm>
#include <map>
#include <stdexcept>

#include "nomoto/model/plugin.hpp"
#include "nomoto/model/suggest.hpp"

namespace nomoto {
namespace {
struct Entry {
  EffectFactory factory;
  std::string origin;
};
std::map<std::string, Entry>& registry() {
  static std::map<std::string, Entry> r;
  return r;
}
}  // namespace

bool register_effect(EffectFactory factory) { return register_effect(factory, "built-in"); }

bool register_effect(EffectFactory factory, const std::string& origin) {
  const std::string name = factory()->name();
  auto [it, inserted] = registry().emplace(name, Entry{factory, origin});
  if (!inserted && it->second.factory != factory) {
    throw std::logic_error("effect '" + name + "' registered twice (" + it->second.origin + " and " +
                           origin + ")");
  }
  return true;
}

bool effect_registered(const std::string& name) { return registry().count(name) > 0; }

std::vector<std::string> effect_names() {
  std::vector<std::string> names;
  for (const auto& [name, e] : registry()) names.push_back(name);
  return names;
}

std::vector<std::string> builtin_effect_names() {
  std::vector<std::string> names;
  for (const auto& [name, e] : registry())
    if (e.origin == "built-in") names.push_back(name);
  return names;
}

std::string effect_origin(const std::string& name) {
  auto it = registry().find(name);
  return it == registry().end() ? std::string() : it->second.origin;
}

std::unique_ptr<Effect> make_effect(const std::string& name) {
  auto it = registry().find(name);
  if (it == registry().end()) {
    std::string known = "nomoto1, nomoto2";
    std::vector<std::string> names = {"nomoto1", "nomoto2"};
    for (const auto& n : effect_names()) known += ", " + n, names.push_back(n);
    throw std::invalid_argument("unknown model part '" + name + "': " + did_you_mean(name, names) + "known: " + known +
                                " (an effect from a plugin needs --plugin LIB.so)");
  }
  return it->second.factory();
}

}  // namespace nomoto
