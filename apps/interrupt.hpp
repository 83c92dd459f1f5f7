#pragma once
// Ctrl-C in a long verb (diagnose, fit, keep, tune): the verb says what it
// was doing and what it keeps, instead of dying by the signal.
//
// The first SIGINT (or SIGTERM) asks the verb to stop (exit 128 + the signal): a verb that polls
// (`requested()`, in the library's progress and on_fit callbacks, which
// throw `Interrupted`) stops at its next poll and keeps what is complete; a
// verb that cannot poll prints its `doing` line and exits 130 at once, as a
// second SIGINT always does.
#include <string>

namespace nomoto::cli {

/// Thrown from a polled callback: not a std::exception, so that no catch of
/// a failed fit inside the library takes it for one.
struct Interrupted {};

class Interrupt {
 public:
  /// Installs the handlers for `verb` ("diagnose"); `polled`: the verb polls.
  Interrupt(const std::string& verb, bool polled);
  ~Interrupt();
  Interrupt(const Interrupt&) = delete;
  Interrupt& operator=(const Interrupt&) = delete;
  /// What the verb is doing now, for the message of an exit at once
  /// ("refining the law on 4 seas: nothing written").
  void doing(const std::string& what);
  /// A stop was asked (the first Ctrl-C).
  static bool requested();
  /// The exit code of a verb that stopped: 128 + the signal (130 for Ctrl-C).
  static int exit_code();
  /// Throws Interrupted if a stop was asked (for the library's callbacks).
  static void poll() {
    if (requested()) throw Interrupted{};
  }
};

}  // namespace nomoto::cli
