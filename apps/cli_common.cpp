#include "cli_common.hpp"

#include <csignal>

namespace nomoto::cli {
namespace {
extern "C" void on_signal(int) { nomoto::request_stop(); }
}  // namespace

void install_stop_handlers() {
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGTERM, &sa, nullptr);
  sigaction(SIGINT, &sa, nullptr);
  std::signal(SIGPIPE, SIG_IGN);
}

}  // namespace nomoto::cli
