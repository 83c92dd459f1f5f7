#include "processes.hpp"

#include <limits.h>
#include <signal.h>
#include <spawn.h>

#include <algorithm>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <thread>

#include "nomoto/lcm/log.hpp"
#include "nomoto/lcm/nodes.hpp"

extern char** environ;

namespace nomoto::cli {
namespace {

pid_t spawn(const std::string& exe, const std::vector<std::string>& args) {
  std::vector<char*> argv;
  argv.push_back(const_cast<char*>(exe.c_str()));
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  pid_t pid = 0;
  const int rc = posix_spawnp(&pid, exe.c_str(), nullptr, nullptr, argv.data(), environ);
  if (rc != 0)
    throw std::runtime_error("cannot start " + exe + ": " + std::strerror(rc) +
                             (exe == "lcm-logger" ? " (Debian's liblcm-bin: scripts/setup installs it)" : ""));
  return pid;
}

void stop(pid_t pid, int sig) {
  if (pid <= 0) return;
  kill(pid, sig);
  for (int i = 0; i < 50; ++i) {
    int status = 0;
    if (waitpid(pid, &status, WNOHANG) == pid) return;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  kill(pid, SIGKILL);
  waitpid(pid, nullptr, 0);
}

/// The recorder listens on the run's URL with the largest kernel receive buffer
/// allowed (4 MiB here), so that bursts are not dropped.
std::string logger_url(const std::string& url) {
  std::string u = url;
  if (u.empty()) {
    const char* env = std::getenv("LCM_DEFAULT_URL");
    u = env && *env ? env : "udpm://239.255.76.67:7667?ttl=0";
  }
  if (u.rfind("udpm://", 0) != 0 || u.find("recv_buf_size") != std::string::npos) return u;
  return u + (u.find('?') == std::string::npos ? "?" : "&") + "recv_buf_size=4194304";
}

/// Every process `r` starts is found in `dir` before any starts, and a
/// missing one's message says the command that builds (or installs) it.
void check_processes(const ProcessRun& r, const std::string& dir) {
  std::vector<std::string> needed = {"nomoto-ship", "nomoto-gear"};
  if (!r.nmea_commands) needed.push_back("nomoto-pilot");
  if (!r.record.empty() && r.recorder == "nomoto-record") needed.push_back("nomoto-record");
  if (!r.nmea_argv.empty()) needed.push_back("nomoto-nmea");
  for (const auto& exe : needed)
    if (access((dir + "/" + exe).c_str(), X_OK) != 0) throw std::runtime_error(missing_process(dir, exe));
}

}  // namespace

std::string missing_process(const std::string& dir, const std::string& exe) {
  std::string how = "install it with nomoto (cmake --install BUILD --prefix PREFIX puts every process in PREFIX/bin)";
#if defined(NOMOTO_BUILD_TREE) && defined(NOMOTO_SOURCE_DIR)
  std::error_code ec;
  if (std::filesystem::equivalent(dir, NOMOTO_BUILD_TREE, ec))
    how = std::string("build it with: scripts/build ") + exe + " (from the clone, " + NOMOTO_SOURCE_DIR +
          "; scripts/build alone builds everything)";
#endif
  return "cannot find " + exe + " next to nomoto in " + dir + ": " + how;
}

std::string self_dir() {
  char buf[PATH_MAX];
  const ssize_t n = readlink("/proc/self/exe", buf, sizeof buf - 1);
  if (n <= 0) return ".";
  std::string p(buf, n);
  return p.substr(0, p.find_last_of('/'));
}

int run_processes(const ProcessRun& r) {
  const std::string dir = self_dir();
  std::vector<std::string> url;
  if (!r.lcm_url.empty()) url = {"--lcm-url", r.lcm_url};
  auto with_url = [&](std::vector<std::string> a) {
    a.insert(a.end(), url.begin(), url.end());
    return a;
  };
  check_processes(r, dir);
  // Every child started so far is stopped if a later start (or anything else)
  // fails: a failed `run --processes` never leaves processes behind.
  struct Children {
    std::vector<std::pair<pid_t, int>> started;  // pid, signal that stops it
    ~Children() {
      for (auto it = started.rbegin(); it != started.rend(); ++it) stop(it->first, it->second);
    }
    pid_t add(pid_t pid, int sig) {
      started.emplace_back(pid, sig);
      return pid;
    }
    /// Waits up to `seconds` for `pid` to end by itself; true (and forgotten) if it did.
    bool ended_within(pid_t pid, double seconds) {
      for (int i = 0; i * 0.02 < seconds; ++i) {
        int st = 0;
        if (waitpid(pid, &st, WNOHANG) == pid) {
          started.erase(std::remove_if(started.begin(), started.end(), [&](const auto& c) { return c.first == pid; }),
                        started.end());
          return true;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
      }
      return false;
    }
    void stop_now(pid_t pid) {
      for (auto it = started.begin(); it != started.end(); ++it)
        if (it->first == pid) {
          stop(it->first, it->second);
          started.erase(it);
          return;
        }
    }
  } children;
  pid_t logger = 0;
  if (!r.record.empty() && r.recorder == "nomoto-record") {
    std::vector<std::string> la = {r.record};
    if (!r.key_file.empty()) la.insert(la.end(), {"--key", r.key_file});
    logger = children.add(spawn(dir + "/nomoto-record", with_url(la)), SIGTERM);
  } else if (!r.record.empty()) {
    std::vector<std::string> la = {"-q", "-f"};
    la.push_back("--lcm-url=" + logger_url(r.lcm_url));
    la.push_back(r.record);
    logger = children.add(spawn("lcm-logger", la), SIGINT);
    std::this_thread::sleep_for(std::chrono::milliseconds(500));  // the stock logger has no handshake
  }
  // the bridge first: it listens before the ship's first state (a lockstep
  // ship does not pass it before the gear and the autopilot, started after, answer)
  const pid_t nmea = r.nmea_argv.empty() ? 0 : children.add(spawn(dir + "/nomoto-nmea", with_url(r.nmea_argv)), SIGTERM);
  const pid_t gear = children.add(spawn(dir + "/nomoto-gear", with_url(r.gear_argv)), SIGTERM);
  // a bridge taking a heading controller's orders is the command's authority: no nomoto-pilot
  const pid_t pilot = r.nmea_commands ? 0 : children.add(spawn(dir + "/nomoto-pilot", with_url(r.pilot_argv)), SIGTERM);
  const pid_t ship = spawn(dir + "/nomoto-ship", with_url(r.ship_argv));
  // SIGTERM/SIGINT to nomoto stops the scenario: pass it to the ship, then stop the rest as usual.
  int rc = -1;
  const auto started = std::chrono::steady_clock::now();
  for (;;) {
    if (r.on_wait) r.on_wait(std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count());
    int status = 0;
    const pid_t w = waitpid(ship, &status, WNOHANG);
    if (w == ship) {
      rc = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      break;
    }
    if (nomoto::stop_requested()) kill(ship, SIGTERM);
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(200));  // last answers reach the recorder
  // the bridge ends by itself after the ship's last state; else it is stopped
  // (a bridge on a line drains it first, for as long as its reader makes progress)
  if (nmea && !children.ended_within(nmea, r.nmea_line ? 120.0 : 2.0)) children.stop_now(nmea);
  if (pilot) children.stop_now(pilot);
  children.stop_now(gear);
  if (logger) {
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    children.stop_now(logger);
  }
  if (rc != 0) std::fprintf(stderr, "nomoto: the ship process ended with code %d\n", rc);
  if (!r.record.empty() && !r.record_is_temporary) {
    long missing = 0, messages = 0;
    for (const auto& g : log_gaps(r.record)) {
      missing += g.missing;
      messages += g.messages;
    }
    std::printf("recorded %ld messages on the loop's channels to %s: %ld sequence gaps (a recorder's own total "
                "also counts its RECORDER_ACKs)\n",
                messages, r.record.c_str(), missing);
  }
  return rc;
}

}  // namespace nomoto::cli
