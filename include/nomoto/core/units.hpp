#pragma once
// Degrees and radians: the one definition every part uses.

namespace nomoto {

inline constexpr double kPi = 3.14159265358979323846;
/// One degree in radians (x_rad = x_deg * kRad).
inline constexpr double kRad = kPi / 180.0;
/// One radian in degrees (x_deg = x_rad * kDeg).
inline constexpr double kDeg = 180.0 / kPi;

}  // namespace nomoto
