// vedem mathematical constants, one definition each. Angles: code works in radians; degrees appear
// only in files and reports, converted with the two factors below (deg = rad * kDegPerRad).
#pragma once

namespace vedem {

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kDegPerRad = 180.0 / kPi;  // degrees in one radian
inline constexpr double kRadPerDeg = kPi / 180.0;  // radians in one degree

}  // namespace vedem
