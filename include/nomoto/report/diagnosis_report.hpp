#pragma once
// The diagnosis report: DIR/report.html, one page, with gnuplot PNGs beside it.
#include <cmath>
#include <string>
#include <vector>

#include "nomoto/diagnose/diagnose.hpp"
#include "nomoto/model/time_series.hpp"

namespace nomoto {

/// Writes DIR/report.html and its PNGs; returns the page's path. Throws
/// std::runtime_error naming a file that cannot be written; a plot gnuplot
/// cannot draw is named on stderr and left out of the page.
std::string write_report(const Diagnosis& d, const std::vector<TimeSeries>& files, const std::string& dir,
                         double length_m = NAN, double speed_mps = NAN);

/// The short text summary (what the verb prints); with the ship's length and
/// speed it gives the nondimensional indices too.
std::string summary_text(const Diagnosis& d, double length_m = NAN, double speed_mps = NAN);

/// The final model in the user's words: the residual helm as an angle and a
/// side (per file where it is per file), a measurement delay, and K', T'
/// (T1', T2', T3') where the length and speed are given.
std::vector<std::string> in_words(const Diagnosis& d, double length_m = NAN, double speed_mps = NAN);

}  // namespace nomoto
