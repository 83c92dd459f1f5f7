#pragma once
// The zigzag analysis's reading of a record, private to src/ident/
// (zigzag.cpp solves the lines; zigzag_events.cpp reads the events they are
// solved at): the helm's start, its reversals and t1, read about the helm's
// centre, and the heading's extremes, zero crossings and values at the
// reversals.
#include <utility>
#include <vector>

#include "nomoto/ident/zigzag.hpp"

namespace nomoto::zigzag_detail {

struct Extracted {
  ZigzagTimes times;
  double s0 = 1.0;  // side of the first helm
};

/// Line fit x = a + b t over samples; returns (a, b).
std::pair<double, double> line_fit(const std::vector<double>& t, const std::vector<double>& x);

/// Extremes, zero crossings and headings at reversal from theta(t) [rad]; the
/// extreme time is the zero of the yaw rate `r` where recorded (a line fitted
/// over +-1.5 s), else of a local quadratic of theta. zeros_t[j] is NaN where
/// the heading does not cross its initial course after extreme j.
void heading_events(const std::vector<double>& t, const std::vector<double>& th, ZigzagTimes* z, double s0,
                    const std::vector<double>* r = nullptr);

/// The helm read from the record's measured rudder (about its centre, which
/// it returns in center_deg), the time relative to the start of helm, the
/// heading deviation theta [rad] from the course there and the yaw rate
/// [rad/s] (empty where not recorded), and the events. Throws
/// std::invalid_argument naming the file where it is no zigzag.
Extracted extract(const TimeSeries& ts, double* start, double* delta0_rad, double* center_deg, double* heading0_deg,
                  std::vector<double>* t_rel, std::vector<double>* theta, std::vector<double>* rate);

}  // namespace nomoto::zigzag_detail
