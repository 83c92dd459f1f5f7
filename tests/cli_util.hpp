#pragma once
// Running the nomoto CLI from a test: its exit code and output, a scratch
// folder removed at exit.
#include <unistd.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

namespace nomoto::test {

struct Out {
  int code;
  std::string text;
  bool has(const std::string& s) const { return text.find(s) != std::string::npos; }
};
/// Runs a shell command line: its exit code and what it printed on stdout.
inline Out capture(const std::string& cmd) {
  FILE* p = popen(cmd.c_str(), "r");
  std::string text;
  std::array<char, 4096> buf{};
  while (size_t n = fread(buf.data(), 1, buf.size(), p)) text.append(buf.data(), n);
  const int status = pclose(p);
  return {WEXITSTATUS(status), text};
}
/// The nomoto under test: this build's, or NOMOTO_TEST_CLI's (another
/// build's, e.g. main's, to see a test fail on the code before a fix).
inline std::string cli_path() {
  const char* e = std::getenv("NOMOTO_TEST_CLI");
  return e && *e ? e : NOMOTO_CLI;
}
/// Runs nomoto with `args`: its stdout and stderr together (or stdout alone, or stderr alone).
enum class Stream { kBoth, kStdout, kStderr };
inline Out cli(const std::string& args, Stream s = Stream::kBoth) {
  const char* redirect = s == Stream::kBoth ? " 2>&1" : s == Stream::kStdout ? " 2>/dev/null" : " 2>&1 >/dev/null";
  return capture(cli_path() + " " + args + redirect);
}
/// A path in this process's scratch folder (made on first use, removed at exit, passed or failed).
inline std::string scratch(const std::string& name) {
  struct Dir {
    std::filesystem::path p =
        std::filesystem::temp_directory_path() / ("nomoto_cli_" + std::to_string(getpid()));
    Dir() { std::filesystem::create_directories(p); }
    ~Dir() {
      std::error_code ec;
      std::filesystem::remove_all(p, ec);
    }
  };
  static Dir dir;
  return (dir.p / name).string();
}

}  // namespace nomoto::test
