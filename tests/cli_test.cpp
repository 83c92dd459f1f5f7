#include <gtest/gtest.h>

#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "nomoto/io/csv.hpp"
#include "cli_util.hpp"
#include "log_util.hpp"
#include "test_util.hpp"

namespace {
using nomoto::test::capture;
using nomoto::test::Out;
/// Runs nomoto with `args`: its stdout and stderr (or with stdout_only, stdout alone).
Out sh(const std::string& args, bool stdout_only = false) {
  return nomoto::test::cli(args, stdout_only ? nomoto::test::Stream::kStdout : nomoto::test::Stream::kBoth);
}
/// Files in this process's scratch folder, removed at exit, passed or failed.
std::string tmp(const std::string& name) { return nomoto::test::scratch(name); }
}  // namespace

TEST(Cli, HelpOnEveryVerb) {
  for (const char* verb : {"", "run", "indices"}) {
    auto o = sh(std::string(verb) + " --help");
    EXPECT_EQ(o.code, 0) << verb;
    EXPECT_NE(o.text.find("--"), std::string::npos) << o.text;
  }
}

TEST(Cli, RunZigzagFromShipFileWritesTheCsv) {
  const std::string csv = tmp("zz.csv");
  auto o = sh("run --ship " + nomoto::test::ship_path("nomoto_freighter.toml") +
              " --law hysteresis --delta 10 --psi 10 --duration 600 --csv " + csv);
  ASSERT_EQ(o.code, 0) << o.text;
  EXPECT_NE(o.text.find("overshoot 1"), std::string::npos) << o.text;
  auto ts = nomoto::read_csv(csv);
  EXPECT_EQ(ts.size(), 6001u);
  EXPECT_TRUE(ts.has_rudder() && ts.has_rudder_cmd() && ts.has_yaw_rate() && ts.has_speed());
  std::ifstream in(csv);
  std::string header;
  std::getline(in, header);
  EXPECT_EQ(header, "t_s,rudder_cmd_deg,rudder_deg,heading_deg,yaw_rate_degps,speed_mps");
}

TEST(Cli, ShipEntirelyOnTheCommandLine) {
  const std::string csv = tmp("cmdline.csv");
  auto o = sh("run --model nomoto1 --param K=0.05 --param T=30 --param gear.rate_degps=2.3 "
              "--law hysteresis --delta 10 --duration 100 --dt 0.2 --csv " + csv);
  ASSERT_EQ(o.code, 0) << o.text;
  auto ts = nomoto::read_csv(csv);
  EXPECT_EQ(ts.size(), 501u);
  EXPECT_FALSE(ts.has_speed());  // no speed given: no column
  EXPECT_NEAR(ts.rudder_deg[5], 2.3, 1e-6);
}

TEST(Cli, ProgrammeAndPid) {
  auto s = sh("run --model nomoto1 --param K=0.05 --param T=30 --programme sine --amplitude 5 --period 60 "
              "--duration 120");
  EXPECT_EQ(s.code, 0) << s.text;
  auto p = sh("run --model nomoto1 --param K=0.05 --param T=30 --law pid --setpoint 15 --duration 300");
  EXPECT_EQ(p.code, 0) << p.text;
}

TEST(Cli, BadInputIsAClearErrorAndANonzeroExit) {
  auto a = sh("run --model nomoto1 --param K=0.05 --param T=-3 --law hysteresis");
  EXPECT_NE(a.code, 0);
  EXPECT_NE(a.text.find("T = -3 s"), std::string::npos) << a.text;
  auto b = sh("run --model nomoto9 --param K=1 --law hysteresis");
  EXPECT_NE(b.code, 0);
  EXPECT_NE(b.text.find("nomoto1"), std::string::npos) << b.text;
  auto c = sh("run --model nomoto1 --param K=0.05 --param T=30 --law zigzag");
  EXPECT_NE(c.code, 0);
  auto d = sh("run --ship /nonexistent.toml --law hysteresis");
  EXPECT_NE(d.code, 0);
  EXPECT_NE(d.text.find("/nonexistent.toml"), std::string::npos) << d.text;
}

TEST(Cli, IndicesFromDerivatives) {
  const std::string js = tmp("ix.json");
  auto o = sh("indices --derivatives " + nomoto::test::ship_path("fujino_table2_stable_derivatives.toml") +
              " --json " + js);
  ASSERT_EQ(o.code, 0) << o.text;
  std::ifstream in(js);
  auto j = nlohmann::json::parse(in);
  EXPECT_NEAR(j["T1_nd"].get<double>(), 12.7011, 1e-4);
  EXPECT_NEAR(j["K_nd"].get<double>(), 5.82, 1e-9);
}

TEST(Cli, AnalysisVerbsWriteTheirJsonKeys) {
  const std::string ship = nomoto::test::ship_path("nomoto_ship_a.toml");
  const std::string zz = tmp("a_zz.csv"), sine = tmp("a_sine.csv"), imp = tmp("a_imp.csv"), mz = tmp("a_mz.csv");
  ASSERT_EQ(sh("run --ship " + ship + " --law hysteresis --delta 10 --duration 300 --csv " + zz).code, 0);
  ASSERT_EQ(sh("run --ship " + ship + " --programme sine --amplitude 2 --period 40 --duration 480 --csv " + sine).code, 0);
  ASSERT_EQ(sh("run --ship " + ship + " --programme cosine --amplitude 5 --t1 8 --duration 120 --csv " + imp).code, 0);
  ASSERT_EQ(sh("run --ship " + ship + " --law hysteresis --delta 5 --psi 1 --duration 600 --csv " + mz).code, 0);
  auto json = [&](const std::string& args) {
    const std::string out = tmp("out.json");
    auto o = sh(args + " --json " + out);
    EXPECT_EQ(o.code, 0) << o.text;
    std::ifstream in(out);
    return nlohmann::json::parse(in);
  };
  auto z = json("zigzag " + zz + " --length 115");
  for (const char* k : {"K", "T", "lines", "overshoots_deg", "residual_helm", "K_nd", "T_nd"})
    EXPECT_TRUE(z.contains(k)) << k;
  EXPECT_TRUE(z["residual_helm"].contains("rate_degps"));
  EXPECT_EQ(z["lines"][0]["eq"], "11.1");  // ship a answers quickly: t_e < t2 + 2 t1, the branch of eq. (11)
  auto f = json("fit " + zz + " " + mz + " --model nomoto2");
  for (const char* k : {"model", "params", "stderr", "rms_heading_deg", "per_file", "converged", "iterations"})
    EXPECT_TRUE(f.contains(k)) << k;
  EXPECT_TRUE(f["params"]["nomoto2"].contains("T3"));
  EXPECT_EQ(f["per_file"].size(), 2u);
  auto q = json("freq " + sine + " " + imp + " " + mz + " --plot " + tmp("bode.png"));
  EXPECT_EQ(q["points"].size(), 10u);
  for (const char* k : {"omega", "gain", "phase_deg", "source", "file"}) EXPECT_TRUE(q["points"][0].contains(k)) << k;
  EXPECT_NEAR(q["fit"]["K"].get<double>(), 0.1, 0.002);
  EXPECT_TRUE(std::filesystem::exists(tmp("bode.png")));
  auto l = json("limit-cycle --ship " + nomoto::test::ship_path("fujino_unstable_nonlinear.toml") +
                " --psi-star 0.8 --delta-star 5 --duration 2000");
  EXPECT_EQ(l["describing_function"].size(), 3u);
  EXPECT_NEAR(l["describing_function"][0]["omega_nd"].get<double>(), 1.00224, 1e-4);
  EXPECT_TRUE(l.contains("critical_ratio"));
  EXPECT_TRUE(l["simulated"].contains("amplitude_rad"));
}

TEST(Cli, IndicesJsonFlagAloneGoesToStdout) {
  auto o = sh("indices --derivatives " + nomoto::test::ship_path("fujino_table2_unstable_derivatives.toml") + " --json");
  ASSERT_EQ(o.code, 0) << o.text;
  const auto j = nlohmann::json::parse(o.text.substr(o.text.find('{')));
  EXPECT_NEAR(j["T1_nd"].get<double>(), -11.7797, 1e-4);
  EXPECT_NEAR(j["K_nd"].get<double>(), -6.2115, 1e-4);
}

namespace {
/// stdout only (stderr dropped): for checking that --json - is pure JSON.
Out sh_stdout(const std::string& args) { return sh(args, true); }
/// A scratch folder removed when the test ends, passed or failed.
struct Scratch {
  std::filesystem::path dir;
  explicit Scratch(const std::string& name)
      : dir(std::filesystem::temp_directory_path() / ("nomoto_cli_" + name + "_" + std::to_string(getpid()))) {
    std::filesystem::create_directories(dir);
  }
  ~Scratch() { std::filesystem::remove_all(dir); }
  std::string operator()(const std::string& f) const { return (dir / f).string(); }
};
bool has(const Out& o, const std::string& s) { return o.text.find(s) != std::string::npos; }
}  // namespace

TEST(Cli, UsageErrorsExit2WithADidYouMean) {
  auto a = sh("runn");
  EXPECT_EQ(a.code, 2) << a.text;
  EXPECT_TRUE(has(a, "did you mean 'run'")) << a.text;
  auto b = sh("nosuchverb --help");
  EXPECT_EQ(b.code, 2) << b.text;
  EXPECT_TRUE(has(b, "unknown verb 'nosuchverb'")) << b.text;
  auto c = sh("run --ship " + nomoto::test::ship_path("nomoto_freighter.toml") + " --law hysteresis --durration 5");
  EXPECT_EQ(c.code, 2) << c.text;
  EXPECT_TRUE(has(c, "did you mean --duration")) << c.text;
  auto d = sh("run --duration x");
  EXPECT_EQ(d.code, 2) << d.text;
  auto v = sh("--version");
  EXPECT_EQ(v.code, 0);
  EXPECT_TRUE(has(v, "nomoto 0.")) << v.text;
  EXPECT_EQ(sh("run --help").code, 0);
}

TEST(Cli, BadValuesAreCaughtBeforeTheRunStarts) {
  const std::string fr = nomoto::test::ship_path("nomoto_freighter.toml");
  auto a = sh("run --ship " + fr + " --law hysteresis --duration -10");
  EXPECT_EQ(a.code, 2);
  EXPECT_TRUE(has(a, "duration")) << a.text;
  EXPECT_FALSE(has(a, "Fig. 2 freighter")) << "the ship was printed before the error:\n" << a.text;
  // a relay beyond the gear saturates, and says so
  auto b = sh("run --ship " + fr + " --law hysteresis --delta 50 --duration 20");
  EXPECT_EQ(b.code, 0) << b.text;
  EXPECT_TRUE(has(b, "warning") && has(b, "saturates")) << b.text;
  // the cosine impulse's default width is the gear's rate, as its help says
  auto c = sh("run --ship " + fr + " --programme cosine --duration 60");
  EXPECT_EQ(c.code, 0) << c.text;
  // limit-cycle validates psi* and never hangs on a pure relay
  EXPECT_EQ(sh("limit-cycle --ship " + nomoto::test::ship_path("fujino_unstable_nonlinear.toml") +
               " --psi-star -1").code, 2);
  auto d = sh("limit-cycle --ship " + nomoto::test::ship_path("fujino_unstable_nonlinear.toml") +
              " --psi-star 0 --delta-star 5 --duration 200");
  EXPECT_EQ(d.code, 0) << d.text;
}

TEST(Cli, BadFilesGetTheirReason) {
  Scratch tmp("badfiles");
  auto a = sh("zigzag " + tmp("nosuch.lcmlog"));
  EXPECT_EQ(a.code, 2);
  EXPECT_TRUE(has(a, "No such file or directory")) << a.text;
  auto b = sh("convert " + tmp("nosuch.lcmlog") + " --csv " + tmp("x.csv"));
  EXPECT_EQ(b.code, 2);
  EXPECT_TRUE(has(b, "No such file or directory")) << b.text;
  std::ofstream(tmp("nan.toml")) << "name = \"x\"\nmodel = \"nomoto1\"\n[params]\nK = nan\nT = 30\n";
  auto c = sh("run --ship " + tmp("nan.toml") + " --law hysteresis --duration 10");
  EXPECT_EQ(c.code, 2);
  EXPECT_TRUE(has(c, "not a finite number") && has(c, "line 4")) << c.text;
  // a header of a million characters is not echoed whole
  {
    std::ofstream big(tmp("big.csv"));
    big << std::string(1000000, 'x') << "\n1\n";
  }
  auto d = sh("zigzag " + tmp("big.csv"));
  EXPECT_EQ(d.code, 2);
  EXPECT_LT(d.text.size(), 1000u);
  // random digits: an error, never NaN written as a result
  {
    std::ofstream r(tmp("random.csv"));
    r << "t_s,rudder_deg,heading_deg\n";
    unsigned x = 12345;
    for (int i = 0; i < 300; ++i) {
      x = x * 1103515245u + 12345u;
      r << i * 0.1 << "," << (x >> 16) % 10 << "," << (x >> 8) % 10 << "\n";
    }
  }
  auto e = sh("zigzag " + tmp("random.csv") + " --json " + tmp("r.json"));
  EXPECT_EQ(e.code, 2) << e.text;
  // a negative speed is refused with its line
  std::ofstream(tmp("speed.csv")) << "t_s,rudder_deg,heading_deg,speed_mps\n0,0,0,8\n0.1,0,0,-1\n";
  auto f = sh("fit " + tmp("speed.csv"));
  EXPECT_EQ(f.code, 2);
  EXPECT_TRUE(has(f, "line 3") && has(f, "speed_mps")) << f.text;
}

TEST(Cli, ZigzagRefusesASineAndJsonDashIsPureJson) {
  Scratch tmp("purity");
  const std::string a = nomoto::test::ship_path("nomoto_ship_a.toml");
  ASSERT_EQ(sh("run --ship " + a + " --programme sine --amplitude 5 --period 40 --duration 400 --csv " +
               tmp("sine.csv")).code, 0);
  auto z = sh("zigzag " + tmp("sine.csv"));
  EXPECT_EQ(z.code, 2);
  EXPECT_TRUE(has(z, "not a zigzag")) << z.text;
  ASSERT_EQ(sh("run --ship " + a + " --law hysteresis --delta 10 --duration 300 --csv " + tmp("zz.csv")).code, 0);
  for (const std::string& args :
       {"zigzag " + tmp("zz.csv") + " --json -", "fit " + tmp("zz.csv") + " --json -",
        "indices --derivatives " + nomoto::test::ship_path("fujino_table2_stable_derivatives.toml") + " --json -",
        "freq " + tmp("sine.csv") + " --json -"}) {
    auto o = sh_stdout(args);
    EXPECT_EQ(o.code, 0) << args;
    EXPECT_TRUE(nlohmann::json::accept(o.text)) << args << " wrote:\n" << o.text;
  }
  // a plot leaves only the picture behind
  const auto before = std::distance(std::filesystem::directory_iterator(tmp.dir), {});
  ASSERT_EQ(sh("freq " + tmp("sine.csv") + " --plot " + tmp("bode.png")).code, 0);
  EXPECT_TRUE(std::filesystem::exists(tmp("bode.png")));
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(tmp.dir), {}), before + 1);
}

TEST(Cli, CompareAndFitValidateJudgeAModelOnOtherFiles) {
  Scratch tmp("compare");
  const std::string ship = "--model nomoto1 --param K=0.06 --param T=25";
  ASSERT_EQ(sh("run " + ship + " --law hysteresis --delta 10 --duration 300 --csv " + tmp("zz10.csv")).code, 0);
  ASSERT_EQ(sh("run " + ship + " --law hysteresis --delta 20 --duration 300 --csv " + tmp("zz20.csv")).code, 0);
  auto f = sh("fit " + tmp("zz10.csv") + " --model nomoto1 --json " + tmp("fit.json") + " --validate " + tmp("zz20.csv"));
  ASSERT_EQ(f.code, 0) << f.text;
  std::ifstream in(tmp("fit.json"));
  const auto fj = nlohmann::json::parse(in);
  ASSERT_TRUE(fj.contains("validation"));
  EXPECT_GT(fj["validation"]["per_file"][0]["fit_percent"].get<double>(), 99.0);
  auto c = sh_stdout("compare " + tmp("fit.json") + " " + tmp("zz20.csv") + " --json -");
  ASSERT_EQ(c.code, 0);
  const auto cj = nlohmann::json::parse(c.text);
  for (const char* k : {"model", "params", "rms_heading_deg", "per_file"}) EXPECT_TRUE(cj.contains(k)) << k;
  for (const char* k : {"file", "rms_heading_deg", "max_heading_deg", "fit_percent", "segments"})
    EXPECT_TRUE(cj["per_file"][0].contains(k)) << k;
  EXPECT_EQ(cj["source"]["kind"], "fit");
  auto p = sh("compare " + tmp("fit.json") + " " + tmp("zz20.csv") + " --plot --plot-prefix " + tmp("c_"));
  ASSERT_EQ(p.code, 0) << p.text;
  EXPECT_TRUE(std::filesystem::exists(tmp("c_zz20.png"))) << p.text;
  EXPECT_EQ(sh("compare " + tmp("nosuch.json") + " " + tmp("zz20.csv")).code, 2);
}

TEST(Cli, DiagnoseRefusesBadCampaignsWithTheirReasonAndWritesNothing) {
  // a zigzag of a first-order ship, then broken copies of it
  const std::string zz = tmp("diag_zz.csv");
  ASSERT_EQ(sh("run --model nomoto1 --param K=0.06 --param T=25 --law hysteresis --duration 200 --csv " + zz).code, 0);
  std::vector<std::vector<std::string>> rows;
  std::vector<std::string> header;
  {
    std::ifstream in(zz);
    std::string line;
    std::getline(in, line);
    std::stringstream hs(line);
    for (std::string c; std::getline(hs, c, ',');) header.push_back(c);
    while (std::getline(in, line)) {
      std::stringstream ls(line);
      std::vector<std::string> r;
      for (std::string c; std::getline(ls, c, ',');) r.push_back(c);
      rows.push_back(r);
    }
  }
  auto col = [&](const std::string& n) { return std::find(header.begin(), header.end(), n) - header.begin(); };
  auto write = [&](const std::string& name, std::vector<std::vector<std::string>> rs, std::vector<std::string> hdr,
                   size_t n = 0) {
    std::ofstream o(tmp(name));
    for (size_t i = 0; i < hdr.size(); ++i) o << (i ? "," : "") << hdr[i];
    o << "\n";
    for (size_t k = 0; k < (n ? n : rs.size()); ++k) {
      for (size_t i = 0; i < rs[k].size(); ++i) o << (i ? "," : "") << rs[k][i];
      o << "\n";
    }
    return tmp(name);
  };
  struct Case {
    std::string file, expect;
  };
  std::vector<Case> cases;
  cases.push_back({write("d_few.csv", rows, header, 30), "30 samples; a diagnosis needs at least 50"});
  {
    std::vector<std::string> h2;
    std::vector<std::vector<std::string>> r2;
    std::vector<size_t> keep;
    for (size_t i = 0; i < header.size(); ++i)
      if (header[i] != "rudder_deg" && header[i] != "rudder_cmd_deg") keep.push_back(i), h2.push_back(header[i]);
    for (const auto& r : rows) {
      std::vector<std::string> x;
      for (size_t i : keep) x.push_back(r[i]);
      r2.push_back(x);
    }
    cases.push_back({write("d_norudder.csv", r2, h2), "neither rudder_deg nor rudder_cmd_deg"});
  }
  {
    auto r = rows;
    r[100][0] = r[99][0];
    cases.push_back({write("d_dup.csv", r, header), "line 102"});
  }
  {
    auto r = rows;
    r[50][col("heading_deg")] = "nan";
    cases.push_back({write("d_nan.csv", r, header), "line 52"});
  }
  {
    auto r = rows;
    for (auto& x : r) x[col("heading_deg")] = std::to_string(std::stod(x[col("heading_deg")]) * M_PI / 180.0);
    cases.push_back({write("d_rad.csv", r, header), "looks like radians"});
  }
  {
    auto r = rows;
    for (auto& x : r) x[col("rudder_deg")] = x[col("rudder_cmd_deg")] = "0";
    cases.push_back({write("d_still.csv", r, header), "the rudder never moves"});
  }
  for (const auto& c : cases) {
    const std::string out = tmp("diag_out_" + std::filesystem::path(c.file).stem().string());
    auto o = sh("diagnose " + c.file + " --out " + out);
    EXPECT_EQ(o.code, 2) << c.file << ": " << o.text;
    EXPECT_TRUE(has(o, c.expect)) << c.file << ": " << o.text;
    EXPECT_FALSE(std::filesystem::exists(out + "/diagnosis.json")) << c.file;
  }
}

TEST(Cli, KeepComparesLawsOnTheSameSeededSeas) {
  // Motora's claim (Nomoto 1957, appendix): a dead band with a low-pass ahead
  // of it steers more quietly in a seaway than a plain dead band. Reported
  // here (the table is printed), not asserted as a number: the test checks
  // that each law ran on the same seeds and the summary is the mean of its runs.
  const std::string out = tmp("keep.json");
  auto o = sh("keep --ship " + nomoto::test::ship_path("nomoto_freighter.toml") +
              " --sea rms_deg=5,omega=0.6,zeta=0.1 --wind steady_deg=1,gust_rms_deg=1 --sensor-noise heading_deg=0.05"
              " --seeds 3 --duration 1200 --compare 'plain: --law deadband --band 1 --gain 1'"
              " --compare 'lowpass: --law deadband --band 1 --gain 1 --lowpass 10'"
              " --compare 'pid: --law pid --kp 1.5 --ki 0.002 --kd 30' --json " + out);
  ASSERT_EQ(o.code, 0) << o.text;
  std::printf("%s", o.text.c_str());
  std::ifstream in(out);
  const auto j = nlohmann::json::parse(in);
  ASSERT_EQ(j["runs"].size(), 9u);
  const char* keys[] = {"rms_heading_deg", "max_heading_deg", "rms_rudder_deg", "reversals_per_min",
                        "rudder_travel_deg_per_h", "rate_limited_frac"};
  for (const char* law : {"plain", "lowpass", "pid"}) {
    ASSERT_TRUE(j["summary"].contains(law)) << law;
    std::vector<int> seeds;
    for (const char* k : keys) {
      double sum = 0;
      int n = 0;
      for (const auto& r : j["runs"])
        if (r["law"] == law) sum += r[k].get<double>(), ++n;
      ASSERT_EQ(n, 3);
      EXPECT_NEAR(j["summary"][law][k].get<double>(), sum / n, 1e-9) << law << " " << k;
    }
    for (const auto& r : j["runs"])
      if (r["law"] == law) seeds.push_back(r["seed"].get<int>());
    EXPECT_EQ(seeds, (std::vector<int>{1, 2, 3})) << law;
  }
  // the same sea: a law's run is reproducible to the last digit
  auto again = sh("keep --ship " + nomoto::test::ship_path("nomoto_freighter.toml") +
                  " --sea rms_deg=5,omega=0.6,zeta=0.1,seed=2 --wind steady_deg=1,gust_rms_deg=1"
                  " --sensor-noise heading_deg=0.05 --duration 1200 --law pid --kp 1.5 --ki 0.002 --kd 30 --json -",
                  true);
  ASSERT_EQ(again.code, 0);
  const auto a = nlohmann::json::parse(again.text);
  for (const auto& r : j["runs"])
    if (r["law"] == "pid" && r["seed"] == 2)
      EXPECT_EQ(a["runs"][0]["rms_heading_deg"].get<double>(), r["rms_heading_deg"].get<double>());
  // bad input names what is wrong
  auto bad = sh("keep --ship " + nomoto::test::ship_path("nomoto_freighter.toml") + " --compare 'x --law pid'");
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.text.find("NAME: --law L"), std::string::npos) << bad.text;
  bad = sh("keep --ship " + nomoto::test::ship_path("nomoto_freighter.toml") + " --sea rms=2 --law pid");
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.text.find("rms_deg, omega, zeta, seed"), std::string::npos) << bad.text;
}

TEST(Cli, StabilityWritesItsCyclesTheSimulationAndTheNyquistPlot) {
  const std::string out = tmp("stab.json"), png = tmp("nyquist.png");
  auto o = sh("stability --ship " + nomoto::test::ship_path("nomoto_freighter.toml") +
              " --law hysteresis --delta 10 --psi 10 --plot " + png + " --json " + out);
  ASSERT_EQ(o.code, 0) << o.text;
  std::ifstream in(out);
  const auto j = nlohmann::json::parse(in);
  ASSERT_EQ(j["cycles"].size(), 1u);
  for (const char* k : {"amplitude_deg", "omega_radps", "period_s", "stable"}) EXPECT_TRUE(j["cycles"][0].contains(k)) << k;
  EXPECT_TRUE(j["cycles"][0]["stable"].get<bool>());
  EXPECT_NEAR(j["cycles"][0]["amplitude_deg"].get<double>(), j["simulated"]["amplitude_deg"].get<double>(), 1.0);
  EXPECT_NEAR(j["cycles"][0]["period_s"].get<double>(), j["simulated"]["period_s"].get<double>(), 10.0);
  EXPECT_GT(std::filesystem::file_size(png), 10000u);
  // none predicted: an empty list, and the simulation's period null
  o = sh("stability --ship " + nomoto::test::ship_path("nomoto_freighter.toml") +
             " --law pid --kp 1.5 --ki 0.002 --kd 30 --json -", true);
  ASSERT_EQ(o.code, 0);
  const auto n = nlohmann::json::parse(o.text);
  EXPECT_TRUE(n["cycles"].empty());
  EXPECT_TRUE(n["simulated"]["period_s"].is_null());
}

// --- first contact (a new user's mistakes and long work) ---------------------

TEST(FirstContact, TheSuggestionComesFirstForAMisspelledOption) {
  auto o = sh("run --ship " + nomoto::test::ship_path("nomoto_freighter.toml") + " --dleta 10");
  EXPECT_EQ(o.code, 2) << o.text;
  // the first line a user reads says what to type
  EXPECT_EQ(o.text.substr(0, o.text.find('\n')), "nomoto run: unknown option --dleta: did you mean --delta?") << o.text;
}

TEST(FirstContact, AMisspelledModelPartOrShipKeyGetsADidYouMean) {
  auto m = sh("run --model nomoto1+rudder_bais --param K=0.05 --param T=30 --law hysteresis");
  EXPECT_EQ(m.code, 2) << m.text;
  EXPECT_TRUE(has(m, "unknown model part 'rudder_bais': did you mean 'rudder_bias'?")) << m.text;
  const std::string f = tmp("typo.toml");
  std::ofstream(f) << "model = \"nomoto2\"\n[params]\nK = 0.05\nTl = 30\nT2 = 1\nT3 = 1\n";
  auto k = sh("run --ship " + f + " --law hysteresis");
  EXPECT_EQ(k.code, 2) << k.text;
  EXPECT_TRUE(has(k, "ship field Tl in " + f + " line 4")) << k.text;
  EXPECT_TRUE(has(k, "did you mean 'T1'?")) << k.text;
  std::ofstream(tmp("typo2.toml")) << "modle = \"nomoto1\"\n";
  auto t = sh("run --ship " + tmp("typo2.toml") + " --law hysteresis");
  EXPECT_EQ(t.code, 2) << t.text;
  EXPECT_TRUE(has(t, "did you mean 'model'?")) << t.text;
  auto g = sh("run --ship " + nomoto::test::ship_path("nomoto_freighter.toml") + " --param gear.rate_dgps=2 --law hysteresis");
  EXPECT_EQ(g.code, 2) << g.text;
  EXPECT_TRUE(has(g, "did you mean 'gear.rate_degps'?")) << g.text;
}

TEST(FirstContact, EveryOutputPathIsCheckedBeforeTheWorkStarts) {
  const std::string ship = " --ship " + nomoto::test::ship_path("nomoto_freighter.toml");
  const std::string plain = tmp("a_plain_file");  // a file where a folder should be
  std::ofstream(plain) << "x";
  // a 100 000 s run would take minutes: the CSV's folder is refused at once, before a tick
  for (const std::string& args : std::vector<std::string>{
           "run" + ship + " --law hysteresis --duration 100000 --csv /nonexistent/dir/x.csv",
        "run" + ship + " --law hysteresis --duration 100000 --csv " + std::filesystem::temp_directory_path().string(),
        "keep" + ship + " --law pid --seeds 50 --json /nonexistent/dir/k.json",
        "zigzag x.csv --json /nonexistent/dir/z.json", "fit x.csv --json /nonexistent/dir/f.json",
        "freq x.csv --plot /nonexistent/dir/b.png", "diagnose x.csv --out " + plain + "/sub",
        "compare m.json x.csv --plot --plot-prefix /nonexistent/dir/c_", "convert x.lcmlog --csv /nonexistent/dir/x.csv",
        "stability" + ship + " --law hysteresis --plot /nonexistent/dir/n.png"}) {
    auto o = sh(args);
    EXPECT_EQ(o.code, 2) << args << "\n" << o.text;
    EXPECT_TRUE(has(o, "/nonexistent") || has(o, "is a folder") || has(o, "is not a folder")) << args << "\n" << o.text;
    EXPECT_FALSE(has(o, "ran ")) << args << ": the work started\n" << o.text;
    EXPECT_FALSE(has(o, "cannot open x")) << args << ": the input was read before the output was checked\n" << o.text;
  }
  // and a good path is neither created nor truncated by the check
  const std::string keep = tmp("keep_me.json");
  std::ofstream(keep) << "precious";
  EXPECT_EQ(sh("zigzag /nonexistent.csv --json " + keep).code, 2);
  std::ifstream in(keep);
  std::string s;
  in >> s;
  EXPECT_EQ(s, "precious");
}

TEST(FirstContact, HelpVerbGivesTheSameTextAsDashDashHelp) {
  for (const char* verb : {"run", "diagnose", "setpoint", "convert"}) {
    auto a = sh(std::string("help ") + verb, true);
    auto b = sh(std::string(verb) + " --help", true);
    EXPECT_EQ(a.code, 0) << verb;
    EXPECT_EQ(a.text, b.text) << verb;
  }
  auto u = sh("help diagnsoe");
  EXPECT_EQ(u.code, 2);
  EXPECT_TRUE(has(u, "did you mean 'diagnose'?")) << u.text;
}

TEST(FirstContact, ProgressPrintsALinePerUnitOfWork) {
  // keep: a line per run, counting to the total, with the time left
  auto k = sh("keep --ship " + nomoto::test::ship_path("nomoto_freighter.toml") +
              " --law pid --seeds 4 --duration 200 --skip 20 --sea rms_deg=2,omega=0.6,zeta=0.1 --progress");
  ASSERT_EQ(k.code, 0) << k.text;
  for (int i = 1; i <= 4; ++i) EXPECT_TRUE(has(k, "keep: " + std::to_string(i) + " of 4 runs")) << k.text;
  // without --progress and without a terminal: nothing
  auto q = sh("keep --ship " + nomoto::test::ship_path("nomoto_freighter.toml") +
              " --law pid --seeds 2 --duration 200 --skip 20");
  ASSERT_EQ(q.code, 0) << q.text;
  EXPECT_FALSE(has(q, "keep: 1 of")) << q.text;
  // fit: a line per iteration; the library itself prints nothing
  const std::string zz = tmp("progress_zz.csv");
  ASSERT_EQ(sh("run --ship " + nomoto::test::ship_path("nomoto_freighter.toml") +
               " --law hysteresis --duration 300 --csv " + zz).code, 0);
  auto f = sh("fit " + zz + " --model nomoto1 --progress");
  ASSERT_EQ(f.code, 0) << f.text;
  EXPECT_TRUE(has(f, "fit nomoto1: iteration 1 ")) << f.text;
  auto fq = sh("fit " + zz + " --model nomoto1");
  EXPECT_FALSE(has(fq, "iteration 1 ")) << fq.text;
}

TEST(FirstContact, DiagnoseProgressCountsEveryFit) {
  std::string files;
  int seed = 0;
  for (const char* z : {"--delta 10 --psi 10", "--delta 20 --psi 20"}) {
    const std::string f = tmp("dp" + std::to_string(++seed) + ".csv");
    ASSERT_EQ(sh(std::string("run --model nomoto1+rudder_bias --param K=0.05 --param T=30 ") +
                 "--param rudder_bias.bias_deg=0.5 --law hysteresis " + z + " --duration 300 --heading-noise 0.05 " +
                 "--yaw-rate-noise 0.02 --seed " + std::to_string(seed) + " --csv " + f).code, 0);
    files += " " + f;
  }
  const std::string j = tmp("dp.json");
  auto d = sh("diagnose" + files + " --effects rudder_bias --json " + j + " --out " + tmp("dp") + " --progress");
  ASSERT_EQ(d.code, 0) << d.text;
  std::ifstream in(j);
  const auto json = nlohmann::json::parse(in);
  const int fits = json["fits"].get<int>();
  ASSERT_GT(fits, 3);
  // one line per fit, each counted once, up to the diagnosis's own total
  for (int k = 1; k <= fits; ++k) {
    const std::string line = "diagnose: " + std::to_string(k) + " of ~";
    const size_t at = d.text.find(line);
    EXPECT_NE(at, std::string::npos) << line << "\n" << d.text;
    if (at != std::string::npos) EXPECT_EQ(d.text.find(line, at + 1), std::string::npos) << line << " twice";
  }
  EXPECT_FALSE(has(d, "diagnose: " + std::to_string(fits + 1) + " of")) << d.text;
}

TEST(FirstContact, AnInstalledNomotoFindsItsShipsByNameAndHasAManPage) {
  const auto build = std::filesystem::path(NOMOTO_CLI).parent_path();
  const std::string prefix = tmp("prefix");
  ASSERT_EQ(std::system(("cmake --install " + build.string() + " --prefix " + prefix + " > /dev/null").c_str()), 0);
  const std::string nomoto = prefix + "/bin/nomoto";
  auto run = [&](const std::string& args) { return capture("cd " + tmp("") + " && " + nomoto + " " + args + " 2>&1"); };
  auto o = run("run --ship nomoto_freighter.toml --law hysteresis --duration 60");
  EXPECT_EQ(o.code, 0) << o.text;
  EXPECT_TRUE(has(o, prefix + "/share/nomoto/ships/nomoto_freighter.toml")) << o.text;
  // a name found nowhere says where it looked
  auto n = run("run --ship no_such_ship.toml --law hysteresis");
  EXPECT_EQ(n.code, 2);
  EXPECT_TRUE(has(n, "not in the working directory")) << n.text;
  EXPECT_TRUE(has(n, prefix + "/share/nomoto/ships")) << n.text;
  // the man page holds every verb's --help
  const std::string man = prefix + "/share/man/man1/nomoto.1";
  ASSERT_TRUE(std::filesystem::exists(man));
  const std::string page = capture("MANPAGER=cat MANWIDTH=200 man -l " + man + " 2>&1").text;
  for (const char* s : {"nomoto diagnose", "nomoto setpoint", "--progress", "--plot-prefix", "--switching"})
    EXPECT_NE(page.find(s), std::string::npos) << s;
  for (const char* proc : {"nomoto-ship", "nomoto-gear", "nomoto-pilot", "nomoto-record"})
    EXPECT_TRUE(std::filesystem::exists(prefix + "/share/man/man1/" + proc + ".1")) << proc;
}

// --- inputs the analyses cannot judge (refused, never fitted with confidence) ---

namespace {
/// A 10/10 zigzag of the freighter, and copies of it with one column spoiled.
struct SpoiltRecordings {
  std::string good = tmp("units_good.csv"), rad_heading = tmp("units_rad_heading.csv"),
              rad_yaw = tmp("units_rad_yaw.csv"), both_rad = tmp("units_both_rad.csv"),
              flipped = tmp("units_flipped.csv"), copy = tmp("units_copy.csv");
  SpoiltRecordings() {
    EXPECT_EQ(sh("run --ship " + nomoto::test::ship_path("nomoto_freighter.toml") +
                 " --law hysteresis --delta 10 --psi 10 --duration 400 --heading-noise 0.05 --yaw-rate-noise 0.02 "
                 "--csv " + good).code, 0);
    const auto ts = nomoto::read_csv(good);
    const double k = M_PI / 180;
    auto spoil = [&](const std::string& path, double heading, double yaw) {
      auto s = ts;
      for (auto& h : s.heading_deg) h *= heading;
      for (auto& r : s.yaw_rate_degps) r *= yaw;
      nomoto::write_csv(s, path);
    };
    spoil(rad_heading, k, 1);
    spoil(rad_yaw, 1, k);
    spoil(both_rad, k, k);
    spoil(flipped, 1, -1);
    std::filesystem::copy_file(good, copy, std::filesystem::copy_options::overwrite_existing);
  }
};
}  // namespace

TEST(HonestInputs, AHeadingOrYawRateInRadiansOrOfTheWrongSignIsRefusedByEveryVerb) {
  const SpoiltRecordings r;
  const std::string sine = tmp("units_sine.csv");
  for (const auto& [file, words] : std::vector<std::pair<std::string, std::string>>{
           {r.rad_heading, "heading_deg looks like radians"},
           {r.rad_yaw, "yaw_rate_degps looks like rad/s"},
           {r.flipped, "opposite signs"},
           {r.both_rad, "heading_deg looks like radians"}}) {  // both in radians: the zigzag's psi* gives it away
    for (const std::string& verb : {std::string("fit ") + file + " --model nomoto1", "zigzag " + file,
                                    "freq " + file, "compare " + nomoto::test::ship_path("nomoto_freighter.toml") + " " + file,
                                    "diagnose " + file + " " + r.good + " --out " + tmp("units_diag")}) {
      auto o = sh(verb);
      EXPECT_EQ(o.code, 2) << verb << "\n" << o.text;
      EXPECT_TRUE(has(o, file)) << verb << ": names the file\n" << o.text;
      EXPECT_TRUE(has(o, words)) << verb << ": says which column and why\n" << o.text;
    }
  }
  // the good recording passes every verb's check
  EXPECT_EQ(sh("fit " + r.good + " --model nomoto1").code, 0);
  EXPECT_EQ(sh("zigzag " + r.good).code, 0);
}

TEST(HonestInputs, TheSameManoeuvreTwiceIsRefusedNamingBoth) {
  const SpoiltRecordings r;
  for (const std::string& verb : {"diagnose " + r.good + " " + r.copy + " --out " + tmp("dup_diag"),
                                  "fit " + r.good + " " + r.copy + " --model nomoto1",
                                  "fit " + r.good + " " + r.good + " --model nomoto1"}) {
    auto o = sh(verb);
    EXPECT_EQ(o.code, 2) << verb << "\n" << o.text;
    EXPECT_TRUE(has(o, "have the same content")) << verb << "\n" << o.text;
    EXPECT_TRUE(has(o, r.good)) << o.text;
  }
}

TEST(HonestInputs, OneManoeuvreIsNotValidatedAndSaysSo) {
  const SpoiltRecordings r;
  auto o = sh("diagnose " + r.good + " --out " + tmp("one_diag"));
  EXPECT_EQ(o.code, 2) << o.text;
  EXPECT_TRUE(has(o, "no manoeuvre can be held out")) << o.text;
  // asked for: judged in sample, and the JSON holds no validation error
  auto i = sh("diagnose " + r.good + " --in-sample --effects rudder_bias --json " + tmp("one.json") + " --out " +
              tmp("one_diag"));
  ASSERT_EQ(i.code, 0) << i.text;
  EXPECT_TRUE(has(i, "none can be held out, so nothing is validated")) << i.text;
  EXPECT_FALSE(has(i, "validation 0")) << i.text;
  std::ifstream in(tmp("one.json"));
  const auto j = nlohmann::json::parse(in);
  EXPECT_FALSE(j["held_out"].get<bool>());
  EXPECT_TRUE(j["final"]["validation_rms_heading_deg"].is_null()) << j["final"].dump();
  EXPECT_TRUE(j["base"]["validation_rms_heading_deg"].is_null());
  for (const auto& p : j["path"]) EXPECT_TRUE(p["validation_rms_heading_deg"].is_null());
}

TEST(BadFlags, TheProcessesRefuseValuesNoRunCanHave) {
  // --dt inf used to hang nomoto-ship, --duration nan report
  // "-9223372036854775807 steps" with rc 0, -5 and 1e12 die in vector::reserve
  // and bad_alloc; nomoto-pilot took --setpoint 1e300. Each is refused, exit 2,
  // before any LCM is opened (a nan or inf by the one number parser, apps/numbers.hpp).
  const auto bin = std::filesystem::path(NOMOTO_CLI).parent_path();
  const std::string ship = (bin / "nomoto-ship").string() + " --ship " + nomoto::test::ship_path("nomoto_freighter.toml");
  for (const auto& [cmd, words] : std::vector<std::pair<std::string, std::string>>{
           {ship + " --dt inf", "--dt: 'inf'"},
           {ship + " --duration nan", "--duration: 'nan'"},
           {ship + " --duration -5", "--duration -5"},
           {ship + " --duration 1e12", "--duration 1000000000000"},
           {(bin / "nomoto-pilot").string() + " --setpoint 1e300", "--setpoint: '1e300' is outside"},
           {(bin / "nomoto-gear").string() + " --timeout nan", "--timeout: 'nan'"}}) {
    const Out o = capture("timeout 20 " + cmd + " 2>&1");
    EXPECT_EQ(o.code, 2) << cmd << "\n" << o.text;
    EXPECT_NE(o.text.find(words), std::string::npos) << cmd << "\n" << o.text;
  }
}

TEST(BadFlags, SetpointOnStdinSendsOnlyWholeDecimalCourses) {
  // "20abc" was sent as 20, "0x10" as 16, "2O" as 2, and one "nan" ended the
  // input. Each is refused with a message and the input goes on (in-process
  // LCM, memq://: no network; no autopilot, so the one order sent is not taken: exit 4).
  const std::string in = tmp("courses.txt");
  std::ofstream(in) << "20abc\n0x10\n2O\nnan\n\n   \n15\n";
  auto o = sh("setpoint --lcm-url memq:// --confirm 0.1 < " + in);
  EXPECT_EQ(o.code, 4) << o.text;
  for (const char* bad : {"'20abc'", "'0x10'", "'2O'", "'nan'"})
    EXPECT_TRUE(has(o, std::string(bad) + " is not a course in degrees")) << o.text;
  EXPECT_TRUE(has(o, "HEADING_SETPOINT 15.000 deg sent")) << o.text;
  EXPECT_FALSE(has(o, "HEADING_SETPOINT 20.000")) << o.text;
  EXPECT_FALSE(has(o, "HEADING_SETPOINT 16.000")) << o.text;
  EXPECT_FALSE(has(o, "HEADING_SETPOINT 2.000")) << o.text;
}

TEST(Cli, ConvertOfACutRecordingSaysSoAndExits6) {
  // HIL finding 7: a cut recording converted with rc 0 and "nothing
  // dropped". The CSV still holds every whole tick (no data is lost by the
  // refusal); the message says what the file lost, and the exit code is 6.
  Scratch tmp("cutlog");
  const std::string log = nomoto::test::clean_log("cli_cut");
  auto whole = sh("convert " + log + " --csv " + tmp("whole.csv"));
  EXPECT_EQ(whole.code, 0) << whole.text;
  EXPECT_TRUE(has(whole, "nothing dropped")) << whole.text;
  std::filesystem::resize_file(log, std::filesystem::file_size(log) * 2 / 3);
  auto cut = sh("convert " + log + " --csv " + tmp("cut.csv"));
  EXPECT_EQ(cut.code, 6) << cut.text;
  EXPECT_TRUE(has(cut, "no END tick")) << cut.text;
  EXPECT_FALSE(has(cut, "nothing dropped")) << cut.text;
  EXPECT_GT(nomoto::read_csv(tmp("cut.csv")).size(), 700u);
  std::filesystem::remove(log);
}

TEST(Cli, TuneWritesAPilotSectionThatRunAndKeepUse) {
  // nomoto tune's [pilot] pasted into a ship file: run and keep take it when
  // no --law is given, and keep's numbers on the table's seas are the table's
  const std::string section = tmp("pilot.toml"), json = tmp("tune.json");
  auto t = sh("tune " + nomoto::test::ship_path("nomoto_freighter.toml") +
              " --evaluations 8 --train-seeds 1 --train-duration 300 --seeds 2 --duration 600 --tradeoff 2 --out " + section +
              " --json " + json);
  ASSERT_EQ(t.code, 0) << t.text;
  std::printf("%s", t.text.c_str());
  const auto j = nlohmann::json::parse(std::ifstream(json));
  ASSERT_EQ(j["law"], "pid");
  const auto& rows = j["table"];
  ASSERT_EQ(rows.size(), 2u);  // closed-form, tuned
  ASSERT_EQ(rows[1]["name"], "tuned");
  EXPECT_EQ(rows[1]["law"]["kp"], j["tuned"]["kp"]);
  EXPECT_TRUE(j["checks"]["limit_cycle"] == false);
  ASSERT_EQ(j["tradeoff"].size(), 1u);  // --tradeoff 2: one more lambda tuned
  EXPECT_EQ(j["tradeoff"][0]["lambda"], 2.0);
  const std::string ship = tmp("tuned_ship.toml");
  {
    std::ifstream a(nomoto::test::ship_path("nomoto_freighter.toml")), b(section);
    std::ofstream o(ship);
    o << a.rdbuf() << "\n" << b.rdbuf();
  }
  auto r = sh("run --ship " + ship + " --setpoint 5 --duration 60");
  ASSERT_EQ(r.code, 0) << r.text;
  EXPECT_NE(r.text.find("[pilot]"), std::string::npos) << r.text;
  EXPECT_NE(r.text.find(j["tuned"]["describe"].get<std::string>()), std::string::npos) << r.text;
  const std::string keep = tmp("keep_pilot.json");
  auto k = sh("keep --ship " + ship + " --sea rms_deg=2,omega=0.6,zeta=0.1 --seeds 2 --duration 600 --json " + keep);
  ASSERT_EQ(k.code, 0) << k.text;
  const auto kj = nlohmann::json::parse(std::ifstream(keep));
  ASSERT_TRUE(kj["summary"].contains("pilot")) << kj.dump();
  for (const char* key : {"rms_heading_deg", "rms_rudder_deg", "rate_limited_frac"})
    EXPECT_NEAR(kj["summary"]["pilot"][key].get<double>(), rows[1]["keep"][key].get<double>(), 1e-12) << key;
  // a law given on the command line still wins
  auto h = sh("run --ship " + ship + " --law hysteresis --delta 10 --psi 10 --duration 30");
  ASSERT_EQ(h.code, 0) << h.text;
  EXPECT_EQ(h.text.find("[pilot]"), std::string::npos) << h.text;
  // bad input
  auto bad = sh("tune " + nomoto::test::ship_path("nomoto_freighter.toml") + " --law hysteresis");
  EXPECT_NE(bad.code, 0);
  EXPECT_NE(bad.text.find("--law"), std::string::npos) << bad.text;
}

TEST(Cli, ImoPlotsTheEstimatesManoeuvres) {
  // --plot: a PNG of the zigzags, the 10 deg turn and the turning circle's track
  const std::string png = tmp("imo.png");
  auto o = sh("imo " + nomoto::test::ship_path("nomoto_freighter.toml") + " --draws 0 --plot " + png);
  ASSERT_EQ(o.code, 0) << o.text;
  std::ifstream in(png, std::ios::binary);
  char sig[8] = {};
  in.read(sig, 8);
  EXPECT_EQ(std::string(sig + 1, 3), "PNG") << o.text;
  EXPECT_GT(std::filesystem::file_size(png), 20000u);  // (four panels drawn, not an empty page)
}

TEST(Cli, NmeaTrialLogsConvertAndAreReadByTheAnalysisVerbs) {
  // a run's CSV as an NMEA log and back; fit, zigzag and compare read the
  // log directly; a damaged line is counted with its line number
  const std::string csv = tmp("nm_zz.csv"), log = tmp("nm_zz.nmea"), back = tmp("nm_back.csv");
  ASSERT_EQ(sh("run --ship " + nomoto::test::ship_path("nomoto_freighter.toml") +
               " --law hysteresis --delta 10 --psi 10 --duration 400 --csv " + csv).code, 0);
  auto w = sh("convert " + csv + " --nmea " + log + " --start-utc 2027-06-01T08:00:00Z");
  ASSERT_EQ(w.code, 0) << w.text;
  EXPECT_NE(w.text.find("ZDA, HDT, ROT, RSA, VHW at 10 Hz"), std::string::npos) << w.text;
  {  // a bad checksum on line 7
    std::ifstream in(log);
    std::stringstream ss;
    ss << in.rdbuf();
    std::string text = ss.str();
    size_t at = 0;
    for (int i = 0; i < 6; ++i) at = text.find('\n', at) + 1;
    text[text.find('*', at) - 1] ^= 1;
    std::ofstream(log) << text;
  }
  auto c = sh("convert " + log + " --csv " + back);
  ASSERT_EQ(c.code, 0) << c.text;
  EXPECT_NE(c.text.find("1 bad checksums"), std::string::npos) << c.text;
  EXPECT_NE(c.text.find("line 7: bad checksum"), std::string::npos) << c.text;
  EXPECT_NE(c.text.find("time from ZDA"), std::string::npos) << c.text;
  auto f1 = sh("fit " + csv + " --model nomoto1", true), f2 = sh("fit " + log + " --model nomoto1", true);
  ASSERT_EQ(f1.code, 0) << f1.text;
  ASSERT_EQ(f2.code, 0) << f2.text;
  auto K = [](const std::string& t) { return std::stod(t.substr(t.find("nomoto1.K = ") + 12)); };
  EXPECT_NEAR(K(f2.text), K(f1.text), 0.02 * K(f1.text)) << f1.text << f2.text;
  auto z = sh("zigzag " + log);
  ASSERT_EQ(z.code, 0) << z.text;
  EXPECT_NE(z.text.find("NMEA 0183"), std::string::npos) << z.text;
  auto r = sh("convert " + log + " --csv " + tmp("nm_2hz.csv") + " --rate 2");
  ASSERT_EQ(r.code, 0) << r.text;
  EXPECT_NE(r.text.find("resampled to 2 Hz"), std::string::npos) << r.text;
  EXPECT_NE(sh("convert " + csv).code, 0);  // neither --csv nor --nmea
  auto bad = sh("convert " + csv + " --nmea " + tmp("x.nmea") + " --start-utc yesterday");
  EXPECT_NE(bad.code, 0);
  EXPECT_NE(bad.text.find("--start-utc"), std::string::npos) << bad.text;
}
