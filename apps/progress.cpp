#include "progress.hpp"

#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cmath>

namespace nomoto::cli {

Progress::Progress(std::string verb, bool lines)
    : Progress(std::move(verb), lines ? Mode::kLines : (::isatty(STDERR_FILENO) ? Mode::kTerminal : Mode::kOff)) {}

Progress::Progress(std::string verb, Mode mode)
    : verb_(std::move(verb)), mode_(mode), start_(std::chrono::steady_clock::now()) {}

Progress::~Progress() { finish(); }

std::string Progress::time_left(double elapsed_s, size_t done, size_t total) {
  if (done == 0 || total <= done || !(elapsed_s > 0)) return {};
  const double left = elapsed_s / static_cast<double>(done) * static_cast<double>(total - done);
  char b[64];
  if (left < 90) std::snprintf(b, sizeof b, "about %.0f s left", std::ceil(left));
  else std::snprintf(b, sizeof b, "about %.0f min left", std::ceil(left / 60));
  return b;
}

void Progress::update(size_t done, size_t total, const std::string& what, bool total_is_estimate) {
  if (mode_ == Mode::kOff) return;
  std::lock_guard<std::mutex> lock(m_);
  const auto now = std::chrono::steady_clock::now();
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  // plain lines: one per unit of work, never the same count twice
  if (mode_ == Mode::kLines && drawn_count_ && done == last_done_) return;
  drawn_count_ = true;
  last_done_ = done;
  std::string line = verb_ + ": " + std::to_string(done);
  if (total > 0) line += std::string(" of ") + (total_is_estimate ? "~" : "") + std::to_string(total);
  if (!what.empty()) line += " " + what;
  const std::string left = time_left(elapsed, done, total);
  char t[48];
  std::snprintf(t, sizeof t, " (%.0f s", elapsed);
  line += t + (left.empty() ? std::string(")") : ", " + left + ")");
  if (mode_ == Mode::kLines) {
    std::fprintf(stderr, "%s\n", line.c_str());
    std::fflush(stderr);
    return;
  }
  // a terminal: at most once a second, and the last unit at once
  if (drawn_ && now - last_draw_ < std::chrono::seconds(1) && !(total > 0 && done >= total)) return;
  last_draw_ = now;
  const size_t cols = 200;
  if (line.size() > cols) line = line.substr(0, cols);
  std::fprintf(stderr, "\r%s", line.c_str());
  if (line.size() < width_) std::fprintf(stderr, "%*s", static_cast<int>(width_ - line.size()), "");
  std::fflush(stderr);
  width_ = line.size();
  drawn_ = true;
}

void Progress::clear_line_locked() {
  if (!drawn_) return;
  std::fprintf(stderr, "\r%*s\r", static_cast<int>(width_), "");
  std::fflush(stderr);
  drawn_ = false;
  width_ = 0;
}

void Progress::note(const std::string& line) {
  if (mode_ == Mode::kOff) return;
  std::lock_guard<std::mutex> lock(m_);
  clear_line_locked();
  std::fprintf(stderr, "%s\n", line.c_str());
  std::fflush(stderr);
}

void Progress::finish() {
  std::lock_guard<std::mutex> lock(m_);
  clear_line_locked();
}

void add_progress_flag(CLI::App* app, bool& target) {
  app->add_flag("--progress", target,
                "progress on stderr as plain lines, one per unit of work (a fit, a run), for logs (on a terminal "
                "a progress line is shown without it)");
}

}  // namespace nomoto::cli
