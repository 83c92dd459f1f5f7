#include "verb.hpp"

#include <algorithm>
#include <map>
#include <stdexcept>
#include <tuple>

namespace nomoto::cli {
namespace {
struct Entry {
  int order;
  std::string name;
  VerbFactory make;
};
std::vector<Entry>& table() {
  static std::vector<Entry> t;
  return t;
}
}  // namespace

bool register_verb(const std::string& name, int order, VerbFactory make) {
  for (const auto& e : table())
    if (e.name == name) throw std::logic_error("verb " + name + " registered twice");
  table().push_back({order, name, std::move(make)});
  return true;
}

std::vector<std::pair<std::string, VerbFactory>> registered_verbs() {
  auto t = table();
  std::sort(t.begin(), t.end(), [](const Entry& a, const Entry& b) { return std::tie(a.order, a.name) < std::tie(b.order, b.name); });
  std::vector<std::pair<std::string, VerbFactory>> out;
  for (auto& e : t) out.emplace_back(e.name, e.make);
  return out;
}

}  // namespace nomoto::cli
