#pragma once
// The diagnosis report: DIR/report.html, one page, with gnuplot PNGs beside it.
#include <string>

#include "nomoto/diagnose/diagnose.hpp"
#include "nomoto/model/time_series.hpp"

namespace nomoto::cli {

/// Writes DIR/report.html and its PNGs; returns the page's path. Throws
/// std::runtime_error naming a file that cannot be written; a plot gnuplot
/// cannot draw is named on stderr and left out of the page.
std::string write_report(const Diagnosis& d, const std::vector<TimeSeries>& files, const std::string& dir);

/// The short text summary (what the verb prints).
std::string summary_text(const Diagnosis& d);

}  // namespace nomoto::cli
