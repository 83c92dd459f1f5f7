#pragma once
/// `nomoto watch --json`: the alarms (always present, [] when none) in time
/// order, each {file, t_s, detected_s, began_s, effect, params, ci95,
/// statistic, threshold, direction}, params and ci95 keyed as the fit's JSON
/// ({"rudder_bias": {"bias_deg": 1.0}}, {"rudder_bias": {"bias_deg": [lo, hi]}}).
#include <nlohmann/json.hpp>

#include "nomoto/watch/watch.hpp"

namespace nomoto {

nlohmann::json to_json(const WatchAlarm& a);

}  // namespace nomoto
