// Tests mechanisms/fast_atan2.h against std::atan2 (glibc's, correctly rounded in practice): ulps over every
// octant and a wide range of magnitudes, and the exact special values.
#include "kinhaptics/mechanisms/fast_atan2.h"

#include <gtest/gtest.h>

#include "kinhaptics/mechanisms/frames.h"

#include <bit>
#include <cstdint>
#include <limits>
#include <random>

namespace kinhaptics::mechanisms {
namespace {

// Distance in units in the last place between two finite doubles of the same sign (or both zero).
std::int64_t UlpDistance(double a, double b) {
  const auto ia = std::bit_cast<std::int64_t>(a), ib = std::bit_cast<std::int64_t>(b);
  if ((ia < 0) != (ib < 0)) return (a == b) ? 0 : std::numeric_limits<std::int64_t>::max();
  return ia > ib ? ia - ib : ib - ia;
}

TEST(FastAtan2Test, WithinTwoUlpOfStdAtan2InEveryOctant) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::int64_t worst = 0;
  for (int n = 0; n < 2'000'000; ++n) {
    const double y = unit(rng), x = unit(rng);
    const std::int64_t d = UlpDistance(Atan2(y, x), std::atan2(y, x));
    ASSERT_LE(d, 2) << "y = " << y << ", x = " << x;
    worst = std::max(worst, d);
  }
  EXPECT_GE(worst, 1);  // the comparison is live: not bit-identical everywhere
}

TEST(FastAtan2Test, WithinTwoUlpAcrossMagnitudes) {
  std::mt19937_64 rng(8);
  std::uniform_real_distribution<double> expo(-1074.0, 1023.0), sign(-1.0, 1.0);  // subnormals included
  for (int n = 0; n < 1'000'000; ++n) {
    const double y = std::copysign(std::exp2(expo(rng)), sign(rng));
    const double x = std::copysign(std::exp2(expo(rng)), sign(rng));
    ASSERT_LE(UlpDistance(Atan2(y, x), std::atan2(y, x)), 2) << "y = " << y << ", x = " << x;
  }
}

TEST(FastAtan2Test, WithinTwoUlpOnASubnormalGrid) {
  // Both arguments among the smallest subnormals: k * 2^-1074 for k = 1..64, in every octant.
  for (int ky = 0; ky <= 64; ++ky) {
    for (int kx = 0; kx <= 64; ++kx) {
      for (const double sx : {1.0, -1.0}) {
        for (const double sy : {1.0, -1.0}) {
          const double y = sy * ky * 0x1p-1074, x = sx * kx * 0x1p-1074;
          ASSERT_LE(UlpDistance(Atan2(y, x), std::atan2(y, x)), 2) << "y = " << y << ", x = " << x;
        }
      }
    }
  }
}

TEST(FastAtan2Test, NearTheReductionBreakpoints) {
  // t = tan(pi/8) switches the reduction; t = 1 swaps the roles of x and y.
  const double t8 = std::tan(kPi / 8);
  for (const double t : {t8, 1.0}) {
    double y = t;
    for (int k = 0; k < 200; ++k) y = std::nextafter(y, 0.0);
    for (int k = 0; k < 400; ++k, y = std::nextafter(y, 2.0)) {
      for (const double sx : {1.0, -1.0})
        for (const double sy : {1.0, -1.0}) {
          ASSERT_LE(UlpDistance(Atan2(sy * y, sx), std::atan2(sy * y, sx)), 2) << y;
          ASSERT_LE(UlpDistance(Atan2(sx, sy * y), std::atan2(sx, sy * y)), 2) << y;
        }
    }
  }
}

TEST(FastAtan2Test, SpecialValuesAsStdAtan2) {
  const double inf = std::numeric_limits<double>::infinity();
  const double big = std::numeric_limits<double>::max(), tiny = std::numeric_limits<double>::denorm_min();
  const double cases[][2] = {{0.0, 0.0},   {-0.0, 0.0},  {0.0, -0.0}, {-0.0, -0.0}, {0.0, 1.0},    {-0.0, 1.0},
                             {0.0, -1.0},  {-0.0, -1.0}, {1.0, 0.0},  {-1.0, 0.0},  {1.0, -0.0},   {1.0, 1.0},
                             {-1.0, -1.0}, {1.0, inf},   {1.0, -inf}, {inf, 1.0},   {-inf, -1.0},  {big, big},
                             {-big, big},  {big, -tiny}, {tiny, big}, {tiny, tiny}, {tiny, -tiny}, {big, 1.0}};
  for (const auto& c : cases) {
    const double got = Atan2(c[0], c[1]), want = std::atan2(c[0], c[1]);
    EXPECT_EQ(std::signbit(got), std::signbit(want)) << c[0] << ", " << c[1];
    EXPECT_LE(UlpDistance(got, want), 1) << "y = " << c[0] << ", x = " << c[1] << ": " << got << " vs " << want;
  }
  EXPECT_EQ(Atan2(0.0, -1.0), kPi);
  EXPECT_EQ(Atan2(-0.0, -1.0), -kPi);
}

TEST(FastAtan2Test, NaNInGivesNaNOut) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(std::isnan(Atan2(nan, 1.0)));
  EXPECT_TRUE(std::isnan(Atan2(1.0, nan)));
  EXPECT_TRUE(std::isnan(Atan2(nan, nan)));
  EXPECT_TRUE(std::isnan(Atan2(0.0, nan)));
  EXPECT_TRUE(std::isnan(Atan2(nan, 0.0)));
}

}  // namespace
}  // namespace kinhaptics::mechanisms
