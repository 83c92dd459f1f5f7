// libFuzzer target: the NMEA 0183 log reader, as read and resampled
// (scripts/fuzz --libfuzzer nmea SECONDS).
#include <cstddef>
#include <cstdint>
#include <exception>
#include <string>

#include "fuzz_checks.hpp"
#include "nomoto/io/nmea.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  for (double rate : {0.0, 5.0}) {
    try {
      nomoto::NmeaLogReport rep;
      const nomoto::TimeSeries ts = nomoto::parse_nmea_log(text, "fuzz.nmea", &rep, rate);
      nomoto::fuzz_checks::check_series(ts);
      nomoto::fuzz_checks::require(ts.size() >= 2, "two rows at least");
      (void)rep.summary();
    } catch (const std::exception&) {  // refused, with a message: fine
    }
  }
  return 0;
}
