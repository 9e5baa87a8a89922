#pragma once

// Degrees and radians: configs and reports speak degrees (people write them), everything
// inside evalrun computes in radians. One pair of constants, so every conversion rounds alike.

#include <cmath>

namespace evalrun {

inline constexpr double kRadPerDeg = M_PI / 180.0;
inline constexpr double kDegPerRad = 180.0 / M_PI;

constexpr double DegToRad(double degrees) { return degrees * kRadPerDeg; }
constexpr double RadToDeg(double radians) { return radians * kDegPerRad; }

}  // namespace evalrun
