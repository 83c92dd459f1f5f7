#include "nomoto/pilot/law_spec.hpp"

namespace nomoto {

double LawSpec::get(const std::string& option) const {
  const LawInfo& info = law_info(law);
  return LawParams(info.options, values).get(option);
}

std::unique_ptr<Law> LawSpec::make() const {
  const LawInfo& info = law_info(law);
  return info.make(LawParams(info.options, values));
}

std::string LawSpec::describe() const {
  const LawInfo& info = law_info(law);
  return info.describe(LawParams(info.options, values));
}

}  // namespace nomoto
