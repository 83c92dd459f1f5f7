// libFuzzer target: the CSV reader (scripts/fuzz --libfuzzer csv SECONDS).
#include <cstddef>
#include <cstdint>
#include <exception>
#include <string>

#include "fuzz_checks.hpp"
#include "nomoto/io/csv.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    nomoto::fuzz_checks::check_series(nomoto::parse_csv(text, "fuzz.csv"));
  } catch (const std::exception&) {  // refused, with a message: fine
  }
  return 0;
}
