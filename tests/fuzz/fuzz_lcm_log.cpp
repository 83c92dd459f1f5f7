// libFuzzer target: the LCM log reader, every run convert would write and
// the gaps it reports (scripts/fuzz --libfuzzer lcm_log SECONDS). The input
// is written to a file of this process (the reader reads files).
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <string>

#include "fuzz_checks.hpp"
#include "nomoto/lcm/log.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const std::string path = [] {
    const char* dir = std::getenv("TMPDIR");
    return std::string(dir && *dir ? dir : "/tmp") + "/nomoto_fuzz_lcm_" + std::to_string(getpid()) + ".lcmlog";
  }();
  {
    std::FILE* f = std::fopen(path.c_str(), "wb");
    if (!f) return 0;
    if (size) std::fwrite(data, 1, size, f);
    std::fclose(f);
  }
  try {
    nomoto::LogReadReport rep;
    for (const nomoto::LogRun& run : nomoto::read_lcm_runs(path, {}, &rep)) nomoto::fuzz_checks::check_series(run.series);
    nomoto::fuzz_checks::require(rep.read_to_byte <= rep.file_bytes, "read within the file");
    (void)rep.summary();
  } catch (const std::exception&) {  // refused, with a message: fine
  }
  try {
    for (const auto& g : nomoto::log_gaps(path)) nomoto::fuzz_checks::require(g.messages > 0, "a stream has messages");
  } catch (const std::exception&) {
  }
  return 0;
}
