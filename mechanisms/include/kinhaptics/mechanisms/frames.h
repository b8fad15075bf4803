#pragma once
/// Frames and points of kinhaptics, in Drake's monogram notation (p_WE: position of E in W).
///
///   W   base frame; the plane of motion is z = 0, z up (out of the screen). Units: m, rad, N, s.
///   E   end-effector point (P in the paper and CONVENTIONS.md).
///   A1  five-bar base joint 1, at the origin of W.     A2  five-bar base joint 2, at (L0, 0).
///   B1  five-bar elbow of leg 1 (end of L1).            B2  five-bar elbow of leg 2 (end of L2).
///   S   the serial arm's elbow (end of link 1); the serial base joint is at the origin of W.
///
/// Angles: serial theta1 absolute, theta2 relative to link 1; five-bar theta1..theta4 all absolute.
/// Angles reported to users are wrapped to (-pi, pi].

#include <cmath>
#include <numbers>

namespace kinhaptics::mechanisms {

inline constexpr double kPi = std::numbers::pi;
/// Degrees per radian (for what users read and type; everything inside is in radians).
inline constexpr double kDegPerRad = 180.0 / kPi;

/// Wraps an angle [rad] to (-pi, pi].
inline double WrapAngle(double a) {
  double w = std::remainder(a, 2.0 * kPi);  // in [-pi, pi]
  if (w <= -kPi) w += 2.0 * kPi;
  return w;
}

/// +1 for x >= 0, -1 otherwise: the sign used for modes (a singular configuration counts as +1).
inline int ModeSign(double x) { return x >= 0.0 ? 1 : -1; }

/// Two kinematic solutions closer than this in every angle [rad] are one double root: a singular point.
inline constexpr double kDoubleRootTol = 1e-6;

}  // namespace kinhaptics::mechanisms
