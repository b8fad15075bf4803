#pragma once
/// Atan2: std::atan2 within 2 ulp for finite arguments, inline, several times faster than glibc's
/// (BENCHMARKS.md). The all-modes kinematics of fast_kinematics.h need six angles per call and spend
/// most of their time in atan2, which is why this exists; everything else uses std::atan2.
///
/// Method: fold (y, x) into the first octant (0 <= m <= M with m = min(|x|, |y|), M = max), reduce the ratio
/// t = m / M to |u| <= tan(pi/8) (u = t, or u = (t - 1) / (t + 1) and add pi/4), evaluate
/// atan(u) = u + u^3 P(u^2) with an 11-term polynomial P (a Chebyshev fit of our own,
/// tools/fit_atan_polynomial.cpp; 0.68 ulp on the reduced range), then unfold. Signed zeros and the axes are
/// exact as for std::atan2 (atan2(+-0, -0) = +-pi, atan2(+-0, +0) = +-0); a NaN argument gives NaN. The one
/// case that differs: both arguments infinite (std::atan2 gives an odd multiple of pi/4; this gives NaN).

#include <cmath>

namespace kinhaptics::mechanisms {

inline double Atan2(double y, double x) {
  constexpr double kPiOver4 = 0.78539816339744830962;
  constexpr double kPiOver2 = 1.57079632679489661923;
  constexpr double kPiD = 3.14159265358979323846;
  constexpr double kTanPiOver8 = 0.41421356237309504880;
  // P(z), z = u^2, lowest order first; see tools/fit_atan_polynomial.cpp.
  constexpr double c0 = -0.33333333333333326, c1 = 0.19999999999994789, c2 = -0.14285714284592496,
                   c3 = 0.1111111101162805, c4 = -0.090909044770004402, c5 = 0.076921814551836554,
                   c6 = -0.066644924349264875, c7 = 0.058580155630682917, c8 = -0.050848699936083631,
                   c9 = 0.03921742820220106, c10 = -0.019161811626475653;

  const double ax = std::abs(x), ay = std::abs(y);
  const bool swap = ay > ax;
  double m = swap ? ax : ay, big = swap ? ay : ax;  // 0 <= m <= big
  // Scale by a power of two (exact): huge arguments down, so that m + big below cannot overflow; tiny ones
  // up, so that kTanPiOver8 * big below is not rounded in the subnormal range.
  const double scale = big > 0x1p1000 ? 0x1p-8 : (big < 0x1p-900 ? 0x1p200 : 1.0);
  m *= scale;
  big *= scale;
  const bool upper = m > kTanPiOver8 * big;  // t > tan(pi/8): use atan(t) = pi/4 + atan((t - 1) / (t + 1))
  const double num = upper ? m - big : m;
  const double den = upper ? m + big : big;
  const double u = den == 0.0 ? num : num / den;  // den == 0: num is +0 for (0, 0), or NaN
  const double z = u * u;
  // Estrin's scheme: the same polynomial as Horner's, with a dependency chain of 5 multiplies instead of 10.
  const double z2 = z * z, z4 = z2 * z2, z8 = z4 * z4;
  const double p01 = c0 + c1 * z, p23 = c2 + c3 * z, p45 = c4 + c5 * z, p67 = c6 + c7 * z, p89 = c8 + c9 * z;
  const double p0_3 = p01 + p23 * z2, p4_7 = p45 + p67 * z2, p8_10 = p89 + c10 * z2;
  const double p = (p0_3 + p4_7 * z4) + p8_10 * z8;
  double r = u + u * z * p;
  if (upper) r += kPiOver4;
  if (swap) r = kPiOver2 - r;
  if (std::signbit(x)) r = kPiD - r;
  return std::copysign(r, y);
}

}  // namespace kinhaptics::mechanisms
