#include "interrupt.hpp"

#include <unistd.h>

#include <atomic>
#include <csignal>
#include <cstring>

namespace nomoto::cli {
namespace {

// The handler reads only these: lock-free atomics and two fixed buffers,
// written by the verb's thread one after the other (the handler reads the
// one `current` points at).
std::atomic<bool> g_polled{false};
volatile std::sig_atomic_t g_requested = 0;
char g_buf[2][1024];
std::atomic<int> g_current{-1};
char g_verb[64];
struct sigaction g_old_int, g_old_term;

void say(const char* s) {
  for (size_t n = std::strlen(s); n > 0;) {
    const ssize_t w = ::write(2, s, n);
    if (w <= 0) return;
    s += w, n -= static_cast<size_t>(w);
  }
}

extern "C" void on_interrupt(int sig) {
  const char* by = sig == SIGTERM ? " (SIGTERM)" : " (Ctrl-C)";
  if (g_polled.load() && !g_requested) {
    g_requested = sig;
    say("\nnomoto ");
    say(g_verb);
    say(": interrupted");
    say(by);
    say(": stopping after the work under way, keeping what is complete (Ctrl-C again to quit at once)\n");
    return;
  }
  say("\nnomoto ");
  say(g_verb);
  say(": interrupted");
  say(by);
  const int c = g_current.load();
  if (c >= 0) {
    say(" while ");
    say(g_buf[c]);
  }
  say("\n");
  ::_exit(128 + sig);
}

}  // namespace

Interrupt::Interrupt(const std::string& verb, bool polled) {
  std::strncpy(g_verb, verb.c_str(), sizeof g_verb - 1);
  g_polled = polled;
  g_requested = 0;
  struct sigaction sa {};
  sa.sa_handler = on_interrupt;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, &g_old_int);
  sigaction(SIGTERM, &sa, &g_old_term);
}

Interrupt::~Interrupt() {
  sigaction(SIGINT, &g_old_int, nullptr);
  sigaction(SIGTERM, &g_old_term, nullptr);
}

void Interrupt::doing(const std::string& what) {
  const int next = g_current.load() == 0 ? 1 : 0;
  std::strncpy(g_buf[next], what.c_str(), sizeof g_buf[next] - 1);
  g_buf[next][sizeof g_buf[next] - 1] = '\0';
  g_current = next;
}

bool Interrupt::requested() { return g_requested != 0; }

int Interrupt::exit_code() { return 128 + (g_requested ? static_cast<int>(g_requested) : SIGINT); }

}  // namespace nomoto::cli
