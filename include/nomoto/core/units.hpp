#pragma once
// Degrees and radians: the one definition every part uses.

namespace nomoto {

inline constexpr double kPi = 3.14159265358979323846;
/// One degree in radians (x_rad = x_deg * kRad).
inline constexpr double kRad = kPi / 180.0;
/// One radian in degrees (x_deg = x_rad * kDeg).
inline constexpr double kDeg = 180.0 / kPi;

/// deg * pi / 180 in that order: the bits the gear, the effects and the
/// stability analysis always computed (x * kRad rounds pi/180 first and can
/// differ in the last bit, which a fit's path amplifies to its tolerance).
inline constexpr double deg_to_rad(double deg) { return deg * kPi / 180.0; }
/// rad * 180 / pi in that order (as deg_to_rad).
inline constexpr double rad_to_deg(double rad) { return rad * 180.0 / kPi; }

}  // namespace nomoto
