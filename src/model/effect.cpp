#include "nomoto/model/effect.hpp"

#include <algorithm>
#include <map>
#include <stdexcept>

namespace nomoto {
namespace {
std::map<std::string, EffectFactory>& registry() {
  static std::map<std::string, EffectFactory> r;
  return r;
}
}  // namespace

bool register_effect(EffectFactory factory) {
  const std::string name = factory()->name();
  auto [it, inserted] = registry().emplace(name, factory);
  if (!inserted && it->second != factory) {
    throw std::logic_error("effect '" + name + "' registered twice");
  }
  return true;
}

std::vector<std::string> effect_names() {
  std::vector<std::string> names;
  for (const auto& [name, f] : registry()) names.push_back(name);
  return names;
}

std::unique_ptr<Effect> make_effect(const std::string& name) {
  auto it = registry().find(name);
  if (it == registry().end()) {
    std::string known = "nomoto1, nomoto2";
    for (const auto& n : effect_names()) known += ", " + n;
    throw std::invalid_argument("unknown model part '" + name + "'; known: " + known);
  }
  return it->second();
}

}  // namespace nomoto
