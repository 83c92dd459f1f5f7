#pragma once
// Progress of long work on stderr, for every verb that can take more than a
// few seconds (diagnose, keep, fit, a realtime run):
//
//  - on a terminal: one line, rewritten at most once a second, with what is
//    done, what is left and the time left ("diagnose: 12 of ~40 fits,
//    step 2: nomoto1+cubic_yaw, about 35 s left"), erased when the work ends;
//  - with --progress (Mode::kLines): a plain line per unit of work (a fit, a
//    run, a seed), for logs;
//  - otherwise (stderr redirected, no --progress): nothing.
//
// Thread-safe: workers report as they finish.
#include <chrono>
#include <cstdio>
#include <mutex>
#include <string>

namespace CLI {
class App;
}

namespace nomoto::cli {

class Progress {
 public:
  enum class Mode { kOff, kTerminal, kLines };
  /// kLines if `lines` (--progress), else kTerminal if stderr is a terminal, else kOff.
  Progress(std::string verb, bool lines);
  Progress(std::string verb, Mode mode);
  ~Progress();
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  /// `done` units of `total` (0: not known) are finished; `what` names the
  /// units and the last one ("fits, last nomoto1+cubic_yaw"): the line reads
  /// "VERB: DONE of TOTAL WHAT (ELAPSED, TIME LEFT)". `total_is_estimate`
  /// prints "~" before the total. With --progress a count is printed once.
  void update(size_t done, size_t total, const std::string& what, bool total_is_estimate = false);
  /// A line of its own (kLines: printed; kTerminal: printed above the progress line).
  void note(const std::string& line);
  /// Erases the terminal line (the destructor does it too).
  void finish();
  Mode mode() const { return mode_; }
  /// The time left from the rate so far, as "about 35 s left" ("" if unknown).
  static std::string time_left(double elapsed_s, size_t done, size_t total);

 private:
  void clear_line_locked();
  std::string verb_;
  Mode mode_;
  std::mutex m_;
  std::chrono::steady_clock::time_point start_, last_draw_{};
  bool drawn_ = false, drawn_count_ = false;
  size_t last_done_ = 0;
  size_t width_ = 0;
};

/// Adds the --progress flag (plain progress lines on stderr) to `app`.
void add_progress_flag(CLI::App* app, bool& target);

}  // namespace nomoto::cli
