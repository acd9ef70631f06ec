// Shared numerical constants of the code base: pi, the degree/radian conversion (angles are
// radians in code, degrees only in scenario files, with `_deg`) and NaN.
//   DegToRad(a) = a * kDegToRad,  kDegToRad = pi / 180
//   RadToDeg(a) = a * kRadToDeg,  kRadToDeg = 180 / pi
// Code that must stay bit-identical to an older form (`a * pi / 180` rounds differently
// from `a * (pi / 180)`) spells that form with kPi instead of calling DegToRad.
#pragma once

#include <limits>
#include <numbers>

namespace roughscan::core {

inline constexpr double kPi = std::numbers::pi;
inline constexpr double kDegToRad = kPi / 180.0;
inline constexpr double kRadToDeg = 180.0 / kPi;
// "No value" (a row without a stripe, a scale without a window): one definition for every
// source, so that unity builds (cmake/BuildSpeed.cmake) see no duplicates.
inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

constexpr double DegToRad(double deg) { return deg * kDegToRad; }
constexpr double RadToDeg(double rad) { return rad * kRadToDeg; }

}  // namespace roughscan::core
