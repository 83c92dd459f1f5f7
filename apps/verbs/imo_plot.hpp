#pragma once
// nomoto imo --plot: the estimate's manoeuvres with each criterion's limit
// and the point where its value is read (apps/verbs/imo_plot.cpp).
#include <string>
#include <vector>

#include "nomoto/analysis/imo.hpp"

namespace nomoto::cli {

/// Writes the 2 x 2 PNG: each zigzag's heading and rudder with the overshoot
/// limits and the overshoots read at their peaks; the 10 deg turn with the
/// heading of 10 deg read against the 2.5 L limit; the turning circle's
/// track with advance (at 90 deg of heading) and tactical diameter (at 180
/// deg) read against their limits. Returns the lines saying what it marked
/// (empty if gnuplot failed).
std::vector<std::string> plot_imo(const ImoResult& r, double L, double V, const std::string& title,
                                  const std::string& png);

}  // namespace nomoto::cli
