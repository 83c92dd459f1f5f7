// A seeded mutation fuzzer over the inputs nomoto takes from outside: the
// CSV reader, the NMEA 0183 log reader, the ship-file loader, the LCM message decoders and the LCM log
// reader (what `nomoto convert` and `fit`/`diagnose` read). Each input is a
// valid seed mutated (bytes flipped, inserted, deleted, chunks repeated,
// tokens spliced in: nan, inf, 1e308, -, separators, quotes, brackets). The
// reader must either return a consistent result or throw a std::exception
// naming the problem: no crash, no other exception, no hang (ctest's timeout).
// NOMOTO_FUZZ_COUNT sets the inputs per target (default 3000 in the test
// suite; scripts/fuzz runs 10^6 each under AddressSanitizer and UBSan).
// Inputs that once broke a reader are kept in tests/data/fuzz_corpus/TARGET/
// (replayed first) or, where they are built in code, among the seeds. The
// corpora are also the libFuzzer targets' (tests/fuzz/, scripts/fuzz
// --libfuzzer TARGET SECONDS), whose checks (fuzz/fuzz_checks.hpp) every
// accepted input here passes too: issue 38's LCM events of length
// 0x7fffffff (a crash in liblcm's reader) and CSV cells of 1e308 among them.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <unistd.h>

#include <lcm/lcm-cpp.hpp>

#include "nomoto/io/csv.hpp"
#include "nomoto/io/nmea.hpp"
#include "nomoto/io/ship_file.hpp"
#include "nomoto/lcm/decode.hpp"
#include "nomoto/lcm/log.hpp"
#include "nomoto/rudder_cmd_t.hpp"
#include "nomoto/rudder_state_t.hpp"
#include "nomoto/ship_state_t.hpp"
#include "nomoto/heading_setpoint_t.hpp"
#include "nomoto/autopilot_status_t.hpp"
#include "fuzz/fuzz_checks.hpp"
#include "test_util.hpp"

namespace fs = std::filesystem;
using namespace nomoto;

namespace {

long count() {
  const char* c = std::getenv("NOMOTO_FUZZ_COUNT");
  return c ? std::max(1L, std::atol(c)) : 3000L;
}

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream o;
  o << in.rdbuf();
  return o.str();
}

/// One mutation of `s` (seeded by gen).
std::string mutate(std::string s, std::mt19937_64& gen) {
  static const std::vector<std::string> tokens = {"nan", "inf", "-inf", "1e308", "-1e308", "1e-320", "-", ",", "\n",
                                                  "\r\n", "\"", "[", "]", "=", "#", "0x1p", "99999999999999999999",
                                                  "t_s", "heading_deg", "rudder_deg", "[params]", "K", "\0", " "};
  auto pick = [&](size_t n) { return n ? std::uniform_int_distribution<size_t>(0, n - 1)(gen) : 0; };
  const int edits = 1 + static_cast<int>(pick(8));
  for (int e = 0; e < edits; ++e) {
    switch (pick(6)) {
      case 0:  // flip a byte
        if (!s.empty()) s[pick(s.size())] = static_cast<char>(pick(256));
        break;
      case 1:  // delete a run
        if (!s.empty()) {
          const size_t a = pick(s.size());
          s.erase(a, 1 + pick(std::min<size_t>(32, s.size() - a)));
        }
        break;
      case 2:  // insert a token
        s.insert(pick(s.size() + 1), tokens[pick(tokens.size())]);
        break;
      case 3:  // repeat a chunk
        if (!s.empty()) {
          const size_t a = pick(s.size()), n = 1 + pick(std::min<size_t>(200, s.size() - a));
          s.insert(pick(s.size() + 1), s.substr(a, n));
        }
        break;
      case 4:  // truncate
        if (!s.empty()) s.resize(pick(s.size()));
        break;
      default:  // replace a number-like run with a token
        if (!s.empty()) {
          const size_t a = pick(s.size());
          size_t b = a;
          while (b < s.size() && (std::isdigit(static_cast<unsigned char>(s[b])) || s[b] == '.')) ++b;
          s.replace(a, b - a, tokens[pick(tokens.size())]);
        }
    }
  }
  return s;
}

/// Replays the corpus for `target`, then `n` mutations of the seeds; `run`
/// must return normally or throw a std::exception.
struct FuzzCounts {
  long accepted = 0, refused = 0;
};

/// Runs `run` on the corpus and on n mutations of the seeds: each either
/// returns (accepted, its checks passed) or throws a std::exception with a
/// message (refused). The counts let a test check that the reader accepts
/// what it should: a reader refusing everything passes every check above.
template <class Run>
FuzzCounts fuzz(const std::string& target, const std::vector<std::string>& seeds, Run run, long n = count()) {
  std::vector<std::string> inputs;
  const fs::path corpus = fs::path(NOMOTO_TEST_DATA_DIR) / "fuzz_corpus" / target;
  if (fs::exists(corpus))
    for (const auto& e : fs::directory_iterator(corpus)) inputs.push_back(slurp(e.path().string()));
  std::mt19937_64 gen(0x6e6f6d6f746fULL ^ std::hash<std::string>{}(target));
  long accepted = 0, refused = 0;
  for (long i = 0; i < n + static_cast<long>(inputs.size()); ++i) {
    const std::string in = i < static_cast<long>(inputs.size()) ? inputs[i] : mutate(seeds[i % seeds.size()], gen);
    try {
      run(in);
      ++accepted;
    } catch (const std::exception& ex) {
      ++refused;
      if (std::getenv("NOMOTO_FUZZ_VERBOSE")) std::printf("%s: refused (input of %zu bytes): %s\n", target.c_str(), in.size(), ex.what());
      EXPECT_GT(std::string(ex.what()).size(), 0u) << target << ": an empty error message";
    } catch (...) {
      ADD_FAILURE() << target << ": input " << i << " threw something that is not a std::exception";
      return {accepted, refused};
    }
  }
  std::printf("%s: %ld inputs, %ld accepted, %ld refused with a message\n", target.c_str(), accepted + refused,
              accepted, refused);
  return {accepted, refused};
}

/// Every seed as given is accepted (and passes `run`'s checks).
template <class Run>
void expect_seeds_accepted(const std::vector<std::string>& seeds, Run run) {
  for (size_t i = 0; i < seeds.size(); ++i) {
    try {
      run(seeds[i]);
    } catch (const std::exception& ex) {
      ADD_FAILURE() << "seed " << i << " refused: " << ex.what();
    }
  }
}

std::string csv_seed() {
  std::ostringstream o;
  o << "t_s,rudder_deg,heading_deg,yaw_rate_degps,speed_mps,rudder_cmd_deg\n";
  for (int i = 0; i < 60; ++i)
    o << 0.1 * i << "," << 10.0 * std::sin(0.05 * i) << "," << 0.3 * i << "," << 0.3 << "," << 8.0 << ","
      << (i < 30 ? 10 : -10) << "\n";
  return o.str();
}

template <class M>
std::string encoded(M m) {
  std::string buf(static_cast<size_t>(m.getEncodedSize()), '\0');
  m.encode(buf.data(), 0, static_cast<int>(buf.size()));
  return buf;
}

}  // namespace

TEST(Fuzz, CsvReader) {
  auto run = [](const std::string& text) {
    const TimeSeries ts = parse_csv(text, "fuzz.csv");
    // accepted: every column the same length, time strictly increasing and finite
    const size_t n = ts.size();
    ASSERT_EQ(ts.heading_deg.size(), n);
    for (const auto* c : {&ts.rudder_deg, &ts.rudder_cmd_deg, &ts.yaw_rate_degps, &ts.speed_mps})
      ASSERT_TRUE(c->empty() || c->size() == n);
    for (size_t i = 0; i < n; ++i) {
      ASSERT_TRUE(std::isfinite(ts.t_s[i]));
      if (i) ASSERT_GT(ts.t_s[i], ts.t_s[i - 1]);
    }
    nomoto::fuzz_checks::check_series(ts);  // (the libFuzzer target's: every value within the physics)
  };
  expect_seeds_accepted({csv_seed()}, run);
  const FuzzCounts c = fuzz("csv", {csv_seed()}, run);
  EXPECT_GT(c.accepted, 0) << "a reader that refuses every mutation of a valid file";
}

TEST(Fuzz, NmeaLogReader) {
  // a logger's log: prefixed and bare lines, every sentence type the reader takes
  std::ostringstream seed, bare;
  for (int i = 0; i < 40; ++i) {
    const double t = 1798761600 + 0.1 * i;
    char p[32];
    std::snprintf(p, sizeof p, "%.1f ", t);
    seed << p << nmea_hdt("HE", 355 + 0.3 * i) << "\n" << p << nmea_rot("HE", 18) << "\n" << p << nmea_rsa("AG", i < 20 ? 10 : -10)
         << "\n" << p << nmea_vhw("VW", 0, 16) << "\n";
    bare << nmea_zda("GP", t) << "\r\n" << nmea_ths("HE", 10 + 0.1 * i, 'A') << "\r\n" << nmea_rmc("GP", t, 59, 10, 15, 90)
         << "\r\n" << nmea_sentence("HCHDG,12.0,1.0,E,2.0,W") << "\r\n" << nmea_vtg("GP", 90, 15) << "\r\n";
  }
  auto run = [](const std::string& text) {
    NmeaLogReport rep;
    const TimeSeries ts = parse_nmea_log(text, "fuzz.nmea", &rep, text.size() % 3 == 0 ? 5.0 : 0.0);
    const size_t n = ts.size();
    ASSERT_GE(n, 2u);
    for (const auto* c : {&ts.rudder_deg, &ts.yaw_rate_degps, &ts.speed_mps}) ASSERT_TRUE(c->empty() || c->size() == n);
    for (size_t i = 0; i < n; ++i) {
      ASSERT_TRUE(std::isfinite(ts.t_s[i]) && std::isfinite(ts.heading_deg[i]));
      if (i) ASSERT_GT(ts.t_s[i], ts.t_s[i - 1]);
    }
    ASSERT_LE(static_cast<size_t>(rep.bad_checksum + rep.unparseable), static_cast<size_t>(rep.lines));
    nomoto::fuzz_checks::check_series(ts);
  };
  expect_seeds_accepted({seed.str(), bare.str()}, run);
  const FuzzCounts c = fuzz("nmea", {seed.str(), bare.str()}, run);
  EXPECT_GT(c.accepted, 0) << "a reader that refuses every mutation of a valid log";
}

TEST(Fuzz, ShipFileLoader) {
  std::vector<std::string> seeds;
  for (const auto& f : {"nomoto_freighter.toml", "fujino_unstable_nonlinear.toml", "nomoto_ship_a.toml"})
    seeds.push_back(slurp(nomoto::test::ship_path(f)));
  auto run = [](const std::string& text) {
    const Ship s = parse_ship(text, "fuzz.toml");
    ASSERT_EQ(s.params.size(), s.model.num_params());
    for (double v : s.params) ASSERT_TRUE(std::isfinite(v));
  };
  // the ship files themselves load (a loader refusing everything used to pass)
  expect_seeds_accepted(seeds, run);
  const FuzzCounts c = fuzz("ship_file", seeds, run);
  EXPECT_GT(c.accepted, 0) << "a loader that refuses every mutation of a valid ship file";
}

TEST(Fuzz, MessageDecoders) {
  ship_state_t st{};
  st.seq = 7, st.t_sim = 0.7, st.heading = 0.1, st.yaw_rate = 0.01, st.speed = 8, st.rudder = 0.1;
  rudder_cmd_t cmd{};
  cmd.seq = 3, cmd.t_sim = 0.3, cmd.angle = 0.17;
  rudder_state_t rs{};
  rs.seq = 4, rs.t_sim = 0.4, rs.angle = 0.1;
  heading_setpoint_t sp{};
  sp.seq = 1, sp.setpoint = 0.5;
  // found by this fuzzer: a rudder_cmd_t whose law string has length 0 made
  // LCM's decoder throw (and took nomoto-gear down): kept as a regression
  std::string poisoned = encoded(cmd);
  const int at = first_string_offset<rudder_cmd_t>;  // fingerprint, 5 int64, 2 double
  ASSERT_EQ(at, 8 + 5 * 8 + 2 * 8);
  std::fill(poisoned.begin() + at, poisoned.begin() + at + 4, '\0');
  rudder_cmd_t p;
  EXPECT_FALSE(decode_message(&p, poisoned.data(), static_cast<int>(poisoned.size())));
  // and its length INT32_MIN, on which the decoder's length - 1 overflows (UBSan, scripts/fuzz)
  std::string overflow = poisoned;
  overflow[at] = '\x80';
  EXPECT_FALSE(decode_message(&p, overflow.data(), static_cast<int>(overflow.size())));
  autopilot_status_t as{};
  as.seq = 2, as.law = "pid", as.setpoint = 0.3;
  fuzz("messages", {encoded(st), encoded(cmd), encoded(rs), encoded(sp), encoded(as), poisoned, overflow},
       [](const std::string& b) {
    // decode_message, as every node and the log reader decode: true or false,
    // never an exception (LCM's own decoders throw std::length_error on a
    // string length of 0: found by this test, in rudder_cmd_t.law)
    ship_state_t a;
    rudder_cmd_t c;
    rudder_state_t r;
    heading_setpoint_t h;
    autopilot_status_t s;
    const int len = static_cast<int>(b.size());
    for (bool ok : {decode_message(&a, b.data(), len), decode_message(&c, b.data(), len),
                    decode_message(&r, b.data(), len), decode_message(&h, b.data(), len),
                    decode_message(&s, b.data(), len)})
      (void)ok;
    if (decode_message(&c, b.data(), len)) ASSERT_LE(c.law.size(), b.size());
  });
}

TEST(Fuzz, LcmLogReader) {
  // a small recording made by the project's own writer, then mutated on disk
  const fs::path dir = fs::temp_directory_path() / ("nomoto_fuzz_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string seed_path = (dir / "seed.lcmlog").string();
  {
    lcm::LogFile log(seed_path, "w");
    for (int k = 0; k < 20; ++k) {
      ship_state_t s{};
      s.seq = k, s.t_sim = 0.1 * k, s.heading = 0.01 * k, s.yaw_rate = 0.001, s.speed = 8, s.rudder = 0.05;
      s.status = k == 19 ? ship_state_t::END : 0;
      const std::string b = encoded(s);
      lcm::LogEvent ev{};
      ev.eventnum = k;
      ev.timestamp = 1000000 + 100000 * k;
      ev.channel = "SHIP_STATE";
      ev.datalen = static_cast<int32_t>(b.size());
      ev.data = const_cast<char*>(b.data());
      log.writeEvent(&ev);
    }
  }
  const std::string seed = slurp(seed_path);
  const std::string path = (dir / "in.lcmlog").string();
  fuzz("lcm_log", {seed}, [&](const std::string& bytes) {
    {
      std::ofstream out(path, std::ios::binary);
      out << bytes;
    }
    for (const LogRun& run : read_lcm_runs(path)) {  // every run of the ship convert would write
      const TimeSeries& ts = run.series;
      nomoto::fuzz_checks::check_series(ts);
      for (size_t i = 0; i < ts.size(); ++i) {
        ASSERT_TRUE(std::isfinite(ts.heading_deg[i]));
        if (i) ASSERT_GT(ts.t_s[i], ts.t_s[i - 1]);
      }
    }
  });
  fs::remove_all(dir);
}

TEST(Fuzz, TheCorporaHoldTheInputsThatOnceBrokeAReader) {
  // (replayed by the tests above; here only that they are there)
  const fs::path corpus = fs::path(NOMOTO_TEST_DATA_DIR) / "fuzz_corpus";
  for (const char* f : {"lcm_log/datalen_7fffffff_mid.lcmlog", "lcm_log/datalen_7fffffff_last.lcmlog",
                        "lcm_log/channellen_7fffffff.lcmlog", "csv/heading_1e308.csv",
                        "nmea/second_gyro_same_talker.nmea", "nmea/persistent_180_flip.nmea",
                        "nmea/logger_clock_back.nmea", "nmea/second_gyro_other_talker.nmea"})
    EXPECT_TRUE(fs::exists(corpus / f)) << f;
}
