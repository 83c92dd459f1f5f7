#include "nomoto/report/watch_json.hpp"

#include "nomoto/report/json.hpp"

namespace nomoto {

nlohmann::json to_json(const WatchAlarm& a) {
  nlohmann::json params = nlohmann::json::object(), ci = nlohmann::json::object();
  for (const auto& p : a.params) {
    params[p.block][p.name] = num_or_null(p.value);
    ci[p.block][p.name] = {num_or_null(p.ci95_low), num_or_null(p.ci95_high)};
  }
  return {{"file", a.file},          {"t_s", a.t_s},        {"detected_s", a.detected_s},
          {"began_s", a.began_s},    {"effect", a.effect},  {"params", params},
          {"ci95", ci},              {"statistic", num_or_null(a.statistic)},
          {"threshold", num_or_null(a.threshold)}, {"direction", a.direction}};
}

}  // namespace nomoto
