#include "nomoto/pilot/law_registry.hpp"

#include <stdexcept>

namespace nomoto {
namespace {
std::map<std::string, LawInfo>& registry() {
  static std::map<std::string, LawInfo> r;
  return r;
}
}  // namespace

LawParams::LawParams(const std::vector<LawOption>& options, const std::map<std::string, double>& given) {
  for (const auto& o : options) {
    auto it = given.find(o.name);
    values_[o.name] = it != given.end() ? it->second : o.default_value;
  }
}

double LawParams::get(const std::string& name) const {
  auto it = values_.find(name);
  if (it == values_.end()) throw std::invalid_argument("the law has no option " + name);
  return it->second;
}

bool register_law(LawInfo info) {
  auto& r = registry();
  if (r.count(info.name)) throw std::logic_error("law " + info.name + " registered twice");
  const std::string name = info.name;
  r.emplace(name, std::move(info));
  return true;
}

const LawInfo& law_info(const std::string& name) {
  auto it = registry().find(name);
  if (it != registry().end()) return it->second;
  std::string known;
  for (const auto& n : law_names()) known += (known.empty() ? "" : ", ") + n;
  throw std::invalid_argument("unknown law '" + name + "'; known: " + known);
}

std::vector<std::string> law_names() {
  std::vector<std::string> n;
  for (const auto& [k, v] : registry()) n.push_back(k);
  return n;
}

std::vector<LawOption> all_law_options() {
  std::vector<LawOption> all;
  for (const auto& [k, info] : registry())
    for (const auto& o : info.options) {
      bool seen = false;
      for (const auto& a : all) seen = seen || a.name == o.name;
      if (!seen) all.push_back(o);
    }
  return all;
}

}  // namespace nomoto
