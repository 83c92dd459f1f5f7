#pragma once
// A child process for the integration tests: started with posix_spawnp,
// waited for with a bound, stopped (SIGTERM, then SIGKILL) when it goes out of scope.
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <string>
#include <thread>
#include <vector>

extern char** environ;

namespace nomoto::test {

struct Proc {
  pid_t pid = 0;
  Proc() = default;
  explicit Proc(const std::string& exe, const std::vector<std::string>& args) {
    std::vector<char*> argv{const_cast<char*>(exe.c_str())};
    for (auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    if (posix_spawnp(&pid, exe.c_str(), nullptr, nullptr, argv.data(), environ) != 0) pid = 0;
  }
  /// The same, its stderr written to `stderr_path` (created or truncated).
  Proc(const std::string& exe, const std::vector<std::string>& args, const std::string& stderr_path) {
    std::vector<char*> argv{const_cast<char*>(exe.c_str())};
    for (auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 2, stderr_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (posix_spawnp(&pid, exe.c_str(), &fa, nullptr, argv.data(), environ) != 0) pid = 0;
    posix_spawn_file_actions_destroy(&fa);
  }
  bool alive() const {
    if (pid <= 0) return false;
    int st = 0;
    return waitpid(pid, &st, WNOHANG) == 0;
  }
  int wait() {
    int st = 0;
    waitpid(pid, &st, 0);
    pid = 0;
    return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
  }
  /// Waits up to `seconds`; -1 if still running.
  /// The exit code if the process has ended, else -1, without waiting.
  int poll() {
    int st = 0;
    if (pid <= 0 || waitpid(pid, &st, WNOHANG) != pid) return -1;
    pid = 0;
    return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
  }
  int wait_for(double seconds) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    while (std::chrono::steady_clock::now() < end) {
      int st = 0;
      if (waitpid(pid, &st, WNOHANG) == pid) {
        pid = 0;
        return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return -1;
  }
  void stop(int sig = SIGTERM) {
    if (pid <= 0) return;
    kill(pid, sig);
    if (wait_for(5.0) == -1) {
      kill(pid, SIGKILL);
      wait();
    }
  }
  ~Proc() { stop(); }
};

}  // namespace nomoto::test
