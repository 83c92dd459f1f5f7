// The NMEA 0183 bridge (nomoto-nmea) in a real loop over LCM, in a private
// network namespace: a lockstep run's sentences over UDP equal its
// recording to the sentences' printed precision, the dead-reckoned position
// included; a serial line's byte budget is checked.
#include <arpa/inet.h>
#include <fcntl.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <cctype>
#include <cmath>
#include <fstream>
#include <map>
#include <mutex>
#include <sstream>
#include <thread>

#include "nomoto/ident/fit.hpp"
#include "nomoto/io/csv.hpp"
#include "nomoto/io/nmea.hpp"
#include "proc_util.hpp"
#include "test_util.hpp"

using namespace nomoto;
using nomoto::test::Proc;

namespace {

const std::string kBin = NOMOTO_BIN_DIR;

/// A file in this test process's own fresh folder (mkdtemp): a run never
/// reads what an earlier run left (the pty's path of a run before once made
/// the next two fail in 0.02 s: pids repeat across runs).
std::string scratch(const std::string& name) {
  static const std::string dir = [] {
    std::string t = ::testing::TempDir() + "nmea_it_XXXXXX";
    if (!mkdtemp(t.data())) throw std::runtime_error("mkdtemp " + t + ": " + std::strerror(errno));
    return t + "/";
  }();
  return dir + name;
}

/// Sentences arriving on a socket or a terminal, read by a thread.
struct Collector {
  std::vector<std::string> lines;
  std::mutex mu;
  std::atomic<bool> stop{false};
  std::thread th;
  std::string partial;
  void take(const char* data, size_t n) {
    std::lock_guard<std::mutex> l(mu);
    partial.append(data, n);
    size_t p;
    while ((p = partial.find("\r\n")) != std::string::npos) {
      lines.push_back(partial.substr(0, p));
      partial.erase(0, p + 2);
    }
  }
  void read_fd(int fd) {
    th = std::thread([this, fd] {
      char buf[65536];
      while (!stop) {
        const ssize_t n = read(fd, buf, sizeof buf);
        if (n > 0) take(buf, static_cast<size_t>(n));
        else std::this_thread::sleep_for(std::chrono::milliseconds(2));
      }
    });
  }
  ~Collector() {
    stop = true;
    if (th.joinable()) th.join();
  }
};

/// The run's recording against the sentences: heading, rate of turn, rudder
/// and speed at each ZDA's tick, the position against the run dead reckoned
/// here. Returns the HDT count.
long check_against(const std::vector<std::string>& lines, const TimeSeries& ts, double lat0, double lon0) {
  std::map<long, size_t> row_at;  // t in ms -> row
  for (size_t i = 0; i < ts.size(); ++i) row_at[std::lround(ts.t_s[i] * 1000)] = i;
  // the dead reckoning, independently: trapezoid of U (cos psi, sin psi)
  std::vector<double> x(ts.size(), 0.0), y(ts.size(), 0.0);
  for (size_t i = 1; i < ts.size(); ++i) {
    const double h = ts.t_s[i] - ts.t_s[i - 1];
    const double a = ts.heading_deg[i - 1] * M_PI / 180, b = ts.heading_deg[i] * M_PI / 180;
    x[i] = x[i - 1] + 0.5 * h * (ts.speed_mps[i - 1] * std::cos(a) + ts.speed_mps[i] * std::cos(b));
    y[i] = y[i - 1] + 0.5 * h * (ts.speed_mps[i - 1] * std::sin(a) + ts.speed_mps[i] * std::sin(b));
  }
  long hdt = 0;
  long row = -1;
  for (const auto& line : lines) {
    NmeaSentence s;
    std::string why;
    EXPECT_TRUE(parse_nmea(line, &s, &why)) << line << ": " << why;
    const auto& f = s.fields;
    if (s.type == "ZDA") {
      const double tod = std::stod(f[0].substr(0, 2)) * 3600 + std::stod(f[0].substr(2, 2)) * 60 + std::stod(f[0].substr(4));
      auto it = row_at.find(std::lround(tod * 1000));
      EXPECT_NE(it, row_at.end()) << line;
      row = it == row_at.end() ? -1 : static_cast<long>(it->second);
      continue;
    }
    if (row < 0) continue;
    const size_t i = static_cast<size_t>(row);
    double heading = std::fmod(ts.heading_deg[i], 360.0);
    if (heading < 0) heading += 360;
    auto near_heading = [&](double v) { const double d = std::abs(v - heading); return std::min(d, 360 - d) <= 0.005 + 1e-6; };
    if (s.type == "HDT") {
      ++hdt;
      EXPECT_TRUE(near_heading(std::stod(f[0]))) << line << " vs " << heading;
    }
    if (s.type == "THS") EXPECT_TRUE(near_heading(std::stod(f[0])) && f[1] == "S") << line;  // S: simulator mode
    // (the CSV's 6 decimals of deg/s are 6e-5 deg/min)
    if (s.type == "ROT") EXPECT_NEAR(std::stod(f[0]), ts.yaw_rate_degps[i] * 60, 0.005 + 6e-5) << line;
    if (s.type == "RSA") EXPECT_NEAR(std::stod(f[0]), ts.rudder_deg[i], 0.005 + 1e-6) << line;
    if (s.type == "VHW") EXPECT_NEAR(std::stod(f[4]), ts.speed_mps[i] / (1852.0 / 3600), 0.005 + 1e-5) << line;
    if (s.type == "RMC" || s.type == "GGA") {
      const size_t k = s.type == "RMC" ? 2 : 1;
      const double lat = std::stod(f[k].substr(0, 2)) + std::stod(f[k].substr(2)) / 60;
      const double lon = std::stod(f[k + 2].substr(0, 3)) + std::stod(f[k + 2].substr(3)) / 60;
      const double R = 6371000.0, d = M_PI / 180;
      EXPECT_NEAR((lat - lat0) * d * R, x[i], 0.5) << line;  // (0.0001 minute of latitude: 0.19 m)
      EXPECT_NEAR((lon - lon0) * d * R * std::cos(lat0 * d), y[i], 0.5) << line;
    }
  }
  return hdt;
}

}  // namespace

TEST(NmeaBridge, ALockstepRunsSentencesOverUdpAreItsRecording) {
  // the UDP listener (OpenCPN's part), with room for the whole run
  const int sock = socket(AF_INET, SOCK_DGRAM, 0);
  ASSERT_GE(sock, 0);
  const int big = 32 << 20;
  if (setsockopt(sock, SOL_SOCKET, SO_RCVBUFFORCE, &big, sizeof big) < 0) setsockopt(sock, SOL_SOCKET, SO_RCVBUF, &big, sizeof big);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ASSERT_EQ(bind(sock, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
  socklen_t len = sizeof a;
  getsockname(sock, reinterpret_cast<sockaddr*>(&a), &len);
  const int port = ntohs(a.sin_port);
  fcntl(sock, F_SETFL, O_NONBLOCK);  // (the reader polls: it stops when told)
  Collector udp;
  udp.read_fd(sock);
  const std::string csv = scratch("run.csv");
  const std::string rates = "zda=10,hdt=10,ths=10,rot=10,rsa=10,vhw=10,rmc=1,gga=1,vtg=1";
  Proc run(kBin + "/nomoto",
           {"run", "--processes", "--clock", "lockstep", "--ship", test::ship_path("nomoto_freighter.toml"), "--law",
            "hysteresis", "--delta", "10", "--psi", "10", "--duration", "120", "--csv", csv, "--nmea",
            "--udp 127.0.0.1:" + std::to_string(port) + " --start 59.9,10.7 --rates " + rates},
           scratch("run.err"));
  ASSERT_EQ(run.wait_for(120), 0) << std::ifstream(scratch("run.err")).rdbuf();
  const TimeSeries ts = read_csv(csv);
  ASSERT_EQ(ts.size(), 1201u);
  // every datagram sent before the bridge ended is in the socket's buffer: wait until all HDTs are read
  for (int i = 0; i < 1000; ++i) {
    {
      std::lock_guard<std::mutex> l(udp.mu);
      long n = 0;
      for (const auto& s : udp.lines) n += s.compare(3, 3, "HDT") == 0;
      if (n >= 1201) break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  udp.stop = true;
  udp.th.join();
  close(sock);
  const long hdt = check_against(udp.lines, ts, 59.9, 10.7);
  EXPECT_EQ(hdt, 1201);  // one a tick
  long rmc = 0, vtg = 0;
  for (const auto& s : udp.lines) rmc += s.compare(3, 3, "RMC") == 0, vtg += s.compare(3, 3, "VTG") == 0;
  EXPECT_EQ(rmc, 121);  // 1 Hz of 120 s, and t = 0
  EXPECT_EQ(vtg, 121);
  std::printf("UDP: %zu sentences, %ld HDT, %ld RMC\n", udp.lines.size(), hdt, rmc);
  // pynmea2 (PyPI) reads every one of them, checksum included
  const std::string dump = scratch("udp.nmea");
  {
    std::ofstream f(dump);
    for (const auto& l : udp.lines) f << l << "\n";
  }
  const std::string py = std::string("BUILD_DIR=") + kBin + " " + NOMOTO_TESTS_DIR + "/../scripts/python-env";
  FILE* p = popen(py.c_str(), "r");
  char venv[4096] = {};
  ASSERT_TRUE(p && std::fgets(venv, sizeof venv, p)) << py;
  pclose(p);
  std::string python(venv);
  while (!python.empty() && std::isspace(static_cast<unsigned char>(python.back()))) python.pop_back();
  Proc reader(python, {std::string(NOMOTO_TESTS_DIR) + "/nmea_pynmea2_lines.py", dump}, scratch("pynmea2.err"));
  EXPECT_EQ(reader.wait_for(120), 0) << std::ifstream(scratch("pynmea2.err")).rdbuf();
  // the round trip: the bridge's output read back as a trial log is the
  // recording to the sentences' precision, and fits to the same K and T
  NmeaLogReport rep;
  const TimeSeries back = read_nmea_log(dump, &rep);
  ASSERT_EQ(back.size(), ts.size()) << rep.summary();
  for (size_t i = 0; i < ts.size(); ++i) {
    ASSERT_NEAR(back.t_s[i], ts.t_s[i], 1e-6);
    ASSERT_NEAR(back.heading_deg[i], ts.heading_deg[i], 0.005 + 1e-6) << i;
    ASSERT_NEAR(back.rudder_deg[i], ts.rudder_deg[i], 0.005 + 1e-6) << i;
  }
  const FitResult fa = fit_model({ts}, "nomoto1"), fb = fit_model({back}, "nomoto1");
  for (const char* k : {"nomoto1.K", "nomoto1.T"}) {
    const auto i = static_cast<size_t>(std::find(fa.names.begin(), fa.names.end(), k) - fa.names.begin());
    ASSERT_LT(i, fa.stderr_.size());
    EXPECT_NEAR(fb.param(k), fa.param(k), fa.stderr_[i]) << k;
    std::printf("%s: the recording's CSV %.6g +- %.2g, the bridge's sentences %.6g\n", k, fa.param(k), fa.stderr_[i], fb.param(k));
  }
}

TEST(NmeaBridge, ALockstepRunWaitsForASlowSerialLineAndLosesNoSentence) {
  // A pty (--pty) read slower than lockstep runs: some 200 kB of sentences
  // at 64 kB/s. The bridge writes each tick's sentences before it
  // acknowledges the tick (NMEA_ACK), and the ship waits for that ack
  // (--wait-nmea, which nomoto run gives it with --nmea): every sentence
  // arrives. Before the handshake, the ship ran ahead, ended, and the bridge
  // was stopped with sentences unwritten (1 to 22 of 1,201 HDTs lost).
  const std::string csv = scratch("pty.csv"), out = scratch("pty.out");
  const std::string rates = "zda=10,hdt=10,ths=10,rot=10,rsa=10,vhw=10,rmc=1,gga=1,vtg=1";
  Proc run("sh", {"-c", "exec " + kBin + "/nomoto run --processes --clock lockstep --ship " +
                            test::ship_path("nomoto_freighter.toml") +
                            " --law hysteresis --delta 10 --psi 10 --duration 120 --csv " + csv +
                            " --nmea '--pty --baud 38400 --start 59.9,10.7 --rates " + rates + "' > " + out},
           scratch("pty.err"));
  // the bridge prints the pty's path on its stdout
  std::string path;
  for (int i = 0; i < 3000 && path.empty() && run.alive(); ++i) {
    std::ifstream f(out);
    for (std::string l; std::getline(f, l);)
      if (l.rfind("pty /dev/", 0) == 0) path = l.substr(4);
    if (path.empty()) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_FALSE(path.empty()) << std::ifstream(scratch("pty.err")).rdbuf();
  const int fd = open(path.c_str(), O_RDONLY | O_NOCTTY | O_NONBLOCK);
  ASSERT_GE(fd, 0) << path;
  Collector line;
  std::atomic<long> bytes{0};
  line.th = std::thread([&] {  // 640 bytes every 10 ms: slower than the loop
    char buf[640];
    while (!line.stop) {
      const ssize_t n = read(fd, buf, sizeof buf);
      if (n > 0) line.take(buf, static_cast<size_t>(n)), bytes += n;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  });
  ASSERT_EQ(run.wait_for(300), 0) << std::ifstream(scratch("pty.err")).rdbuf();
  const TimeSeries ts = read_csv(csv);
  ASSERT_EQ(ts.size(), 1201u);
  // what the line still holds (the bridge has ended): read until it is quiet
  for (long last = -1; last != bytes;) {
    last = bytes;
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
  line.stop = true;
  line.th.join();
  close(fd);
  std::stringstream err;
  err << std::ifstream(scratch("pty.err")).rdbuf();
  EXPECT_NE(err.str().find(" 0 sentences the line could not take"), std::string::npos) << err.str();
  const long hdt = check_against(line.lines, ts, 59.9, 10.7);
  EXPECT_EQ(hdt, 1201) << err.str();  // every tick's, in order, none lost
  std::printf("pty: %zu sentences, %ld bytes, %ld HDT\n", line.lines.size(), bytes.load(), hdt);
}

TEST(NmeaBridge, ASerialLinesByteBudgetIsChecked) {
  // HDT at 50 Hz is some 1,300 bytes/s: more than a 4800 baud line's 480
  Proc p("sh", {"-c", "exec " + kBin + "/nomoto-nmea --dt 0.02 --pty --baud 4800 --rates hdt=50 2>&1 > /dev/null | head -c 2000 > " + scratch("budget.err")});
  EXPECT_EQ(p.wait_for(30), 0);
  std::stringstream err;
  err << std::ifstream(scratch("budget.err")).rdbuf();
  EXPECT_NE(err.str().find("a 4800 baud line carries 480"), std::string::npos) << err.str();
  Proc q(kBin + "/nomoto-nmea", {"--rates", "hdt=10"}, scratch("none.err"));
  EXPECT_EQ(q.wait_for(30), 2);  // no output given
  std::stringstream e2;
  e2 << std::ifstream(scratch("none.err")).rdbuf();
  EXPECT_NE(e2.str().find("no output"), std::string::npos) << e2.str();
}

namespace {

struct ExternalRun {
  int code = -1;
  std::string bridge;  // nomoto run's stderr (the bridge's among it)
  std::string out;     // its stdout
  TimeSeries ts;
  std::string summary;
  std::vector<std::string> monitor;  // the bridge's sentences on a second UDP output (HDT, HTD, ALR)
  size_t attack_from = 0;            // monitor.size() when the rogue started
  long sent = 0;                     // the rogue's datagrams
};

/// A rogue on the command port: each lane a datagram per period, from
/// address `from` (bound) to `to`:10111, its sentences in turn.
struct Lane {
  std::string from, to;
  std::vector<std::string> sentences;
};
struct Attack {
  std::vector<Lane> lanes;
  double hz = 0;         // datagrams a second on each lane (0: no rogue)
  double seconds = 8;    // for as long (wall time), once the loop is steering
};

int udp_from(const std::string& addr, int port) {
  const int fd = socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<uint16_t>(port));
  inet_pton(AF_INET, addr.c_str(), &a.sin_addr);
  if (fd < 0 || bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) return -1;
  return fd;
}

/// A realtime run of the coaster steered by tests/nmea_controller.py through
/// the bridge (no nomoto-pilot): HDT, ROT out on UDP 10110 (and to a
/// monitor on 10112), ROR, HTC in on 10111; the rogue's attack once the
/// monitor has seen 3 s of HDT and an HTD (the controller steering).
ExternalRun external_run(const std::string& mode, const std::string& extra, const Attack& attack = {},
                         const std::string& heading0 = "0", const std::string& command = "--command-udp 10111") {
  ExternalRun r;
  const std::string csv = scratch(mode + "_ext.csv"), summary = scratch(mode + "_ctl.json"), out = scratch(mode + "_run.out");
  const int mon = udp_from("127.0.0.1", 10112);
  EXPECT_GE(mon, 0);
  fcntl(mon, F_SETFL, O_NONBLOCK);
  Collector monitor;
  monitor.read_fd(mon);
  Proc ctl("python3", {std::string(NOMOTO_TESTS_DIR) + "/nmea_controller.py", "10110", "10111", "20", mode, summary},
           scratch(mode + "_ctl.err"));
  Proc run("sh", {"-c", "exec " + kBin + "/nomoto run --processes --clock realtime --ship " +
                            test::ship_path("nomoto_table1_coaster_44m_ballast.toml") + " --heading0 " + heading0 +
                            " --duration " + (attack.hz > 0 ? "24" : "30") + " --csv " + csv +
                            " --nmea '--udp 127.0.0.1:10110 --udp 127.0.0.1:10112 " + command + " --rates hdt=10,rot=10" + extra +
                            "' > " + out},
           scratch(mode + "_run.err"));
  if (attack.hz > 0) {
    auto steering = [&] {
      std::lock_guard<std::mutex> l(monitor.mu);
      long hdt = 0, htd = 0;
      for (const auto& s : monitor.lines) hdt += s.compare(3, 3, "HDT") == 0, htd += s.compare(3, 3, "HTD") == 0;
      return hdt >= 30 && htd > 0;
    };
    for (int i = 0; i < 6000 && !steering() && run.alive(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
    EXPECT_TRUE(steering()) << "the loop never steered";
    {
      std::lock_guard<std::mutex> l(monitor.mu);
      r.attack_from = monitor.lines.size();
    }
    std::vector<int> fds;
    std::vector<sockaddr_in> to;
    for (const auto& lane : attack.lanes) {
      fds.push_back(udp_from(lane.from, 0));
      EXPECT_GE(fds.back(), 0) << lane.from;
      sockaddr_in a{};
      a.sin_family = AF_INET;
      a.sin_port = htons(10111);
      inet_pton(AF_INET, lane.to.c_str(), &a.sin_addr);
      to.push_back(a);
    }
    const auto period = std::chrono::duration<double>(1.0 / attack.hz);
    auto next = std::chrono::steady_clock::now();
    const long n = std::lround(attack.hz * attack.seconds);
    for (long k = 0; k < n && run.alive(); ++k) {
      for (size_t i = 0; i < fds.size(); ++i) {
        const std::string& body = attack.lanes[i].sentences[static_cast<size_t>(k) % attack.lanes[i].sentences.size()];
        const std::string d = nmea_sentence(body) + "\r\n";
        sendto(fds[i], d.data(), d.size(), 0, reinterpret_cast<sockaddr*>(&to[i]), sizeof to[i]);
        ++r.sent;
      }
      next += std::chrono::duration_cast<std::chrono::steady_clock::duration>(period);
      std::this_thread::sleep_until(next);  // (pacing the flood, not waiting for a result)
    }
    for (int fd : fds) close(fd);
  }
  r.code = run.wait_for(120);
  EXPECT_EQ(ctl.wait_for(30), 0) << std::ifstream(scratch(mode + "_ctl.err")).rdbuf();
  monitor.stop = true;
  monitor.th.join();
  close(mon);
  r.monitor = monitor.lines;
  std::stringstream e, j, o;
  e << std::ifstream(scratch(mode + "_run.err")).rdbuf();
  j << std::ifstream(summary).rdbuf();
  o << std::ifstream(out).rdbuf();
  r.bridge = e.str(), r.summary = j.str(), r.out = o.str();
  if (r.code == 0) r.ts = read_csv(csv);
  return r;
}

/// The largest |HDT - 20 deg| on the monitor from line `from` on, and the HDT count.
double farthest_from_20(const ExternalRun& r, size_t from, long* hdts = nullptr) {
  double worst = 0;
  long n = 0;
  for (size_t i = from; i < r.monitor.size(); ++i) {
    NmeaSentence s;
    std::string why;
    if (!parse_nmea(r.monitor[i], &s, &why) || s.type != "HDT") continue;
    ++n;
    const double d = std::abs(std::fmod(std::stod(s.fields[0]) - 20 + 540, 360.0) - 180);
    worst = std::max(worst, d);
  }
  if (hdts) *hdts = n;
  return worst;
}

long count_after(const std::string& text, const std::string& what) {
  // "... (200 bad sentences, 100 from a foreign talker ...": the number before `what`
  const auto p = text.find(what);
  if (p == std::string::npos || p < 2) return -1;
  size_t a = p - 1;
  while (a > 0 && std::isdigit(static_cast<unsigned char>(text[a - 1]))) --a;
  return std::atol(text.c_str() + a);
}

}  // namespace

TEST(NmeaBridge, AHeadingControllerOutsideNomotoSteersTheShipToItsSetpoint) {
  // a realtime loop closed through NMEA: the controller's PD on HDT and ROT,
  // its RORs the rudder's command; its HTC answered with HTD
  const ExternalRun r = external_run("good", "");
  ASSERT_EQ(r.code, 0) << r.bridge;
  EXPECT_NE(r.bridge.find("nmea: the rudder command's authority"), std::string::npos) << r.bridge;
  EXPECT_NEAR(r.ts.heading_deg.back(), 20.0, 1.5) << r.bridge;
  EXPECT_NE(r.bridge.find(", 0 refused ("), std::string::npos) << r.bridge;
  EXPECT_NE(r.summary.find("\"htd_heading\": 20.0"), std::string::npos) << r.summary;  // HTD carries the HTC's heading
  std::printf("external controller: final heading %.3f deg; %s\n", r.ts.heading_deg.back(), r.summary.c_str());
}

TEST(NmeaBridge, GarbageAWrongChecksumAndASecondTalkerAreRefusedAndCounted) {
  // the same controller with junk among its orders: a line of garbage, a
  // ROR with a wrong checksum and a hard-over ROR from talker II, before
  // every third order. None is used: the ship still ends on its setpoint,
  // the rudder never goes hard over to port, and the bridge counts each kind.
  const ExternalRun r = external_run("garbage", " --accept-talker AG");
  ASSERT_EQ(r.code, 0) << r.bridge;
  EXPECT_NEAR(r.ts.heading_deg.back(), 20.0, 1.5) << r.bridge;
  double lowest = 0;
  for (double d : r.ts.rudder_cmd_deg) lowest = std::min(lowest, d);
  EXPECT_GT(lowest, -30.0);  // the rogue's -35 deg never commanded
  const long junk = std::atol(r.summary.c_str() + r.summary.find("\"junk\": ") + 8);
  const long bad = count_after(r.bridge, "bad sentences"), foreign = count_after(r.bridge, "from a foreign talker");
  EXPECT_GE(bad, junk * 2 / 3 * 9 / 10) << r.bridge;  // (those sent after the bridge ended are not counted)
  EXPECT_LE(bad, junk * 2 / 3);
  EXPECT_GE(foreign, junk / 3 * 9 / 10) << r.bridge;
  EXPECT_NE(r.bridge.find("from talker II (the authority is AG, named)"), std::string::npos) << r.bridge;
  std::printf("junk sent %ld: refused %ld bad sentences, %ld from a foreign talker\n", junk, bad, foreign);
}

// Issue 38, finding 2: a UDP sender with the bridge's talker id took the
// rudder ($AGROR,35.0,A,,V at 200 Hz turned a ship held at 20 deg to 138
// deg, "8599 orders taken, 0 refused", no alarm). Each test holds the
// coaster at 20 deg with the controller, then attacks the command port for
// 8 s, and watches the ship's heading on the bridge's own HDT.

long alr_count(const ExternalRun& r, const std::string& what) {
  long n = 0;
  for (const auto& l : r.monitor) n += l.find("ALR,") != std::string::npos && l.find(what) != std::string::npos;
  return n;
}

TEST(NmeaBridge, ARogueOnAnotherPeerOrAnotherAddressNeverTakesTheRudder) {
  // hard over at 200 Hz from 127.0.0.2 (not the allowed peer) to the port,
  // and at 200 Hz from the controller's own address to 127.0.0.3 (an address
  // of the host the port is not bound to: the bridge bound every interface)
  Attack a;
  a.hz = 200;
  a.lanes = {{"127.0.0.2", "127.0.0.1", {"AGROR,35.0,A,,V"}}, {"127.0.0.1", "127.0.0.3", {"AGROR,35.0,A,,V"}}};
  const ExternalRun r = external_run("peer", " --accept-talker AG --allow-peer 127.0.0.1", a, "20");
  ASSERT_EQ(r.code, 0) << r.bridge;
  long hdts = 0;
  const double worst = farthest_from_20(r, r.attack_from, &hdts);
  EXPECT_GT(hdts, 100);  // (the attack's 8 s and after)
  EXPECT_LT(worst, 1.0) << r.bridge;  // held
  double highest = 0;
  for (double d : r.ts.rudder_cmd_deg) highest = std::max(highest, d);
  EXPECT_LT(highest, 10.0);  // the rogue's 35 deg never commanded
  const long dropped = count_after(r.bridge, "datagrams from peers not allowed dropped");
  EXPECT_GE(dropped, r.sent / 2 * 9 / 10) << r.bridge;  // (one lane's: the other never reaches the socket)
  EXPECT_LE(dropped, r.sent / 2);
  EXPECT_NE(r.bridge.find("nmea: dropped a datagram from 127.0.0.2:"), std::string::npos) << r.bridge;
  EXPECT_NE(r.bridge.find("on UDP 127.0.0.1:10111, from 127.0.0.1 only"), std::string::npos) << r.bridge;
  std::printf("rogue sent %ld datagrams: %ld dropped (another peer), the rest never reached the socket; the ship within "
              "%.3f deg of 20 over %ld HDTs\n", r.sent, dropped, worst, hdts);
}

TEST(NmeaBridge, OrdersAboveTheRateFromTheAllowedPeerAreRefusedWithAnAlarmAndTheShipStaysHeld) {
  // the flood from the controller's own address and talker: above
  // --max-order-hz (20) every order is refused, the rudder midships
  Attack a;
  a.hz = 200;
  a.lanes = {{"127.0.0.1", "127.0.0.1", {"AGROR,35.0,A,,V"}}};
  const ExternalRun r = external_run("flood", "", a, "20");
  ASSERT_EQ(r.code, 0) << r.bridge;
  long hdts = 0;
  const double worst = farthest_from_20(r, r.attack_from, &hdts);
  EXPECT_GT(hdts, 100);
  EXPECT_LT(worst, 1.0) << r.bridge;  // (the code before: 2.8 deg off after these 8 s, still turning; 138 deg in the longer flood)
  const long over = count_after(r.bridge, "above the rate)");
  EXPECT_GE(over, r.sent * 9 / 10) << r.bridge;
  EXPECT_NE(r.bridge.find("nmea: orders above the rate (alarm)"), std::string::npos) << r.bridge;
  EXPECT_GE(alr_count(r, ",001,A,V,ORDERS ABOVE RATE"), 1) << "no ALR raised";
  EXPECT_GE(alr_count(r, ",001,V,V,ORDERS ABOVE RATE"), 1) << "no ALR cleared";
  EXPECT_NEAR(r.ts.heading_deg.back(), 20.0, 1.5);  // the controller steers again after the flood
  std::printf("flood of %ld RORs at 200 Hz: %ld refused above the rate; the ship within %.3f deg of 20; final %.3f deg\n",
              r.sent, over, worst, r.ts.heading_deg.back());
}

TEST(NmeaBridge, HexAndExponentNumbersAreRefusedAndTheShipStaysHeld) {
  // "0x23" and "3.5e1" are 35 to strtod: at 5 Hz between the controller's
  // orders, within the rate, they pulled the ship some 12 deg off
  Attack a;
  a.hz = 5;
  a.lanes = {{"127.0.0.1", "127.0.0.1", {"AGROR,0x23,A,,V", "AGROR,3.5e1,A,,V", "AGROR, 35,A,,V", "AGROR,inf,A,,V"}}};
  const ExternalRun r = external_run("numbers", "", a, "20");
  ASSERT_EQ(r.code, 0) << r.bridge;
  const double worst = farthest_from_20(r, r.attack_from);
  EXPECT_LT(worst, 1.0) << r.bridge;
  double hardest = 0;  // (the code before commanded 35 deg at a tick for each "0x23" or "3.5e1" it took)
  for (double d : r.ts.rudder_cmd_deg) hardest = std::max(hardest, std::abs(d));
  EXPECT_LT(hardest, 10.0);
  EXPECT_EQ(count_after(r.bridge, "with a field not a plain number"), r.sent) << r.bridge;
  EXPECT_EQ(count_after(r.bridge, "above the rate)"), 0) << r.bridge;
  EXPECT_NE(r.bridge.find("ROR field 1 (starboard rudder order) '0x23': not a plain decimal number"), std::string::npos) << r.bridge;
  std::printf("%ld orders with hex, exponent, blank, inf numbers: all refused; the ship within %.3f deg of 20\n", r.sent, worst);
}

TEST(NmeaBridge, AnHtcFlippingAt100HzMovesNoSetpoint) {
  // HTC's heading to steer flipped 0/180 deg at 100 Hz: refused above the
  // rate; the burst's first orders are undone (the heading to steer goes
  // back to the controller's 20 deg); the bridge's HTD says 20 throughout
  Attack a;
  a.hz = 100;
  a.lanes = {{"127.0.0.1", "127.0.0.1", {"AGHTC,V,,,H,N,,,,,0.0,,,T", "AGHTC,V,,,H,N,,,,,180.0,,,T"}}};
  const ExternalRun r = external_run("flip", "", a, "20");
  ASSERT_EQ(r.code, 0) << r.bridge;
  long htd = 0, not20 = 0;
  std::string last;
  for (size_t i = r.attack_from; i < r.monitor.size(); ++i) {
    NmeaSentence s;
    std::string why;
    if (!parse_nmea(r.monitor[i], &s, &why) || s.type != "HTD") continue;
    ++htd, last = s.fields[9];
    not20 += s.fields[9] != "20.0";
  }
  EXPECT_GT(htd, 100);
  EXPECT_LE(not20, 2) << r.bridge;  // (a tick or two may fall in the tenth of a second before the alarm)
  EXPECT_EQ(last, "20.0");
  const long setpoints = count_after(r.bridge, "setpoints published");
  EXPECT_LE(setpoints, 25) << r.bridge;  // (before: 1,855)
  EXPECT_GE(count_after(r.bridge, "above the rate)"), r.sent * 9 / 10) << r.bridge;
  EXPECT_GE(alr_count(r, ",001,A,V,ORDERS ABOVE RATE"), 1);
  EXPECT_LT(farthest_from_20(r, r.attack_from), 1.0);
  std::printf("%ld HTCs flipping 0/180 at 100 Hz: %ld HTDs not 20 deg of %ld, %ld setpoints published in the run\n", r.sent,
              not20, htd, setpoints);
}

// Issue 38, finding 10: `run --nmea '--command-udp=PORT ...'` (the = form)
// was not seen as a command port (run looked for the word " --command-udp "):
// it started nomoto-pilot beside the bridge, two rudder authorities (or,
// without a law, refused to run).
TEST(NmeaBridge, TheEqualsFormOfTheCommandPortRunsTheLoopWithoutAPilot) {
  const ExternalRun r = external_run("equals", "", {}, "0", "--command-udp=10111");
  ASSERT_EQ(r.code, 0) << r.bridge << r.out;
  EXPECT_NE(r.out.find("through nomoto-nmea (no nomoto-pilot)"), std::string::npos) << r.out;
  EXPECT_EQ(r.bridge.find("pilot:"), std::string::npos) << r.bridge;
  EXPECT_NEAR(r.ts.heading_deg.back(), 20.0, 1.5) << r.bridge;
}

TEST(NmeaBridge, RunRefusesAnUnparseableBridgeFlagBeforeAnythingStarts) {
  for (const std::string& bad : {std::string("--udp 127.0.0.1:10110 --command-udp=ten"), std::string("--udp 127.0.0.1:10110 --no-such-flag"),
                                 std::string("--command-udp 10111 --allow-peer 127.0.0.300"), std::string("--command-udp=10111 --max-order-hz nan")}) {
    const std::string err = scratch("bad_flag.err");
    Proc run(kBin + "/nomoto", {"run", "--processes", "--clock", "lockstep", "--ship", test::ship_path("nomoto_freighter.toml"),
                                "--law", "hysteresis", "--delta", "10", "--psi", "10", "--duration", "30", "--nmea", bad},
             err);
    EXPECT_EQ(run.wait_for(30), 2) << bad;
    std::stringstream e;
    e << std::ifstream(err).rdbuf();
    EXPECT_NE(e.str().find("--nmea: the bridge's flags: "), std::string::npos) << bad << ": " << e.str();
    for (std::string l; std::getline(e, l);)  // none started: no process said a word
      for (const char* p : {"nmea:", "ship:", "gear:", "autopilot:", "recorder:"}) EXPECT_NE(l.rfind(p, 0), 0u) << bad << ": " << l;
  }
}
