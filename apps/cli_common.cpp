#include "cli_common.hpp"

#include <csignal>

namespace nomoto::cli {
namespace {
extern "C" void on_signal(int) { nomoto::request_stop(); }
extern "C" void on_handover(int) { nomoto::request_handover(); }
}  // namespace

void install_stop_handlers() {
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGTERM, &sa, nullptr);
  sigaction(SIGINT, &sa, nullptr);
  std::signal(SIGPIPE, SIG_IGN);
  struct sigaction ho {};
  ho.sa_handler = on_handover;
  sigemptyset(&ho.sa_mask);
  sigaction(SIGUSR1, &ho, nullptr);
}

}  // namespace nomoto::cli

#include "nomoto/model/plugin.hpp"

namespace nomoto::cli {
void PluginArgs::load() const {
  for (const auto& p : paths) load_plugin(p);
}
}  // namespace nomoto::cli
