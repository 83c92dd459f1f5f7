#pragma once
// The verdicts on what the final model leaves, private to src/diagnose/.
#include <string>
#include <vector>

#include "nomoto/diagnose/diagnose.hpp"

namespace nomoto::diagnose_detail {

/// Each segment's verdict on the final model `final_spec` (explained at the
/// noise; beyond a Nomoto model where the speed has halved and the
/// speed-scaled indices were tried: those of `testable` that need the speed,
/// or those in the model; else what the model misses), and the speed hint
/// of each unexplained window where a quarter of the speed was lost.
void write_verdicts(const std::vector<std::string>& testable, const std::string& final_spec, Diagnosis* D);

}  // namespace nomoto::diagnose_detail
