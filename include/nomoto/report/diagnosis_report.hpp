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
/// side (per file where it is per file), a measurement delay, every other
/// accepted effect (effect_words), and K', T' (T1', T2', T3') where the
/// length and speed are given.
std::vector<std::string> in_words(const Diagnosis& d, double length_m = NAN, double speed_mps = NAN);

/// Each accepted effect's meaning for the ship, with its fitted values: the
/// second order's two stages, the cubic's course stability (stable or not,
/// the spiral loop's yaw rate and width in rudder angle), the rudder's lift,
/// the speed effects, the gear's rate; a plugin's effect by its physics.
/// (Part of in_words.)
std::vector<std::string> effect_words(const Diagnosis& d);

/// The diagnosis's verdicts in words: what the ladder achieved, what is left
/// unexplained, what these data cannot test or tell apart (the report's "In words").
std::vector<std::string> verdict_words(const Diagnosis& d);

}  // namespace nomoto
