#pragma once
// Recordings as the analysis verbs read them (nomoto's own objects, not the
// processes': the check of units and signs is the identification's).
#include <memory>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "nomoto/model/time_series.hpp"

namespace nomoto {
struct SigningKey;
}

namespace nomoto::cli {

/// A recording (CSV or LCM log) as every analysis verb reads it: through
/// read_series, then check_recording_units (a heading in radians, a yaw rate
/// in rad/s or of the wrong sign is refused, naming the file and column).
/// An LCM log is verified with `key` where given (a signed loop's recording).
TimeSeries read_recording(const std::string& path, std::shared_ptr<const SigningKey> key = nullptr);
/// Several recordings; the same content given twice (the same manoeuvre
/// twice: a held-out file validated against itself) is refused, naming both.
std::vector<TimeSeries> read_recordings(const std::vector<std::string>& paths,
                                        std::shared_ptr<const SigningKey> key = nullptr);

/// A verb's --key FILE: the rig's key, to verify signed LCM logs with.
struct KeyArg {
  std::string path;
  void add(CLI::App* app);
  /// The key (null without --key); CLI::ValidationError naming --key.
  std::shared_ptr<const SigningKey> get() const;
};

}  // namespace nomoto::cli
