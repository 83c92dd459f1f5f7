#pragma once
/// The diagnosis as JSON: schema `nomoto.diagnosis/1` (docs/diagnosis.md
/// lists every key). Parameters are keyed {"block": {"name": value}} with the
/// catalog's names; a per-file parameter holds its mean, with its value in
/// each file beside it as "NAME@FILE".

#include <nlohmann/json.hpp>

#include "nomoto/diagnose/diagnose.hpp"

namespace nomoto {

nlohmann::json to_json(const Evaluation& e);
nlohmann::json to_json(const Finding& f);
nlohmann::json to_json(const Diagnosis& d);

}  // namespace nomoto
