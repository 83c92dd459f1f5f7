#pragma once
/// Is a recording in the units and signs the analyses assume? A heading in
/// radians in the heading_deg column, a yaw rate in rad/s, a heading and a
/// yaw rate measured positive to opposite sides, would each be fitted and
/// reported with confidence as a ship it is not (K 57 times too small, a
/// zigzag "modified" at psi* = 0.17 deg). Every verb that reads a recording
/// checks it first and refuses, naming the file and the column.

#include <string>

#include "nomoto/model/time_series.hpp"

namespace nomoto {

/// Throws std::invalid_argument naming `ts.source` and the column when:
///  - the heading's change disagrees with the integrated yaw rate (over 10 s
///    strides, where the record turns at least 10 deg in all): by a factor
///    of about 57 (heading_deg in radians, or yaw_rate_degps in rad/s) or in
///    sign (one of them positive to port);
///  - the rudder command is a relay (at +-delta0 nearly all the time) whose
///    reversals come at headings below 5 % of delta0: no zigzag is run with
///    psi* < 0.05 delta* (Fujino's smallest ratio is 0.1); headings in radians
///    against a rudder in degrees look so.
/// A recording that cannot be judged (no yaw rate, too little turning, no
/// relay) passes.
void check_recording_units(const TimeSeries& ts);

}  // namespace nomoto
