#pragma once
// Private to mechanisms/: the index field models of the workspace map, one per linkage. A model evaluates
// every field of one point (Eval), says which of them are contoured ("jobs") and what each job's curve is.
// Header-only, so that MapBuilder::Scratch::Build (map_fields.cpp) and Contour (map_contours.cpp) inline
// Eval into their loops.
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>

#include "kinhaptics/mechanisms/workspace_map.h"
#include "workspace_map_scratch.h"

namespace kinhaptics::mechanisms::internal {

// sin^2 of a leg's (or the serial elbow's) angle below which a curve point is refined.
constexpr double kKinkBand = 0.1;

// A joint limit in unit-vector form, so the map's inner loop needs no trig: with m the unit vector of the
// middle of [min, max] and hr its half range, q is within the limit iff dot(u(q), m) >= cos(hr).
struct LimitDir {
  bool enabled = false;
  double mx = 1, my = 0;
  double cos_hr = -1;
  double cos_band = -1;  // the joint-limit index is 0 where dot(u, m) >= cos(hr - margin)
  bool band_everywhere = false;
  double hr = kPi, margin = 1;
};

inline LimitDir MakeLimitDir(const JointLimit& l, double margin) {
  LimitDir d;
  if (!l.enabled) return d;
  d.enabled = true;
  const double mid = 0.5 * (l.min + l.max);
  d.mx = std::cos(mid);
  d.my = std::sin(mid);
  d.hr = 0.5 * (l.max - l.min);
  d.cos_hr = std::cos(d.hr);
  d.margin = margin;
  d.band_everywhere = d.hr - margin <= 0.0;
  d.cos_band = std::cos(std::max(0.0, d.hr - margin));
  return d;
}

// Proxy field dot(u, m) - cos(hr): >= 0 within the limit, 0 on a stop; 1 when the limit is disabled.
inline double LimitProxy(const LimitDir& l, double ux, double uy) {
  return l.enabled ? ux * l.mx + uy * l.my - l.cos_hr : 1.0;
}

// JointLimitIndex of joint_limits.h from the joint's unit vector; atan2 only inside the margin band.
[[gnu::always_inline]] inline double LimitIndexDir(const LimitDir& l, double ux, double uy) {
  if (!l.enabled) return 0.0;
  const double dot = ux * l.mx + uy * l.my;
  if (!l.band_everywhere && dot >= l.cos_band) return 0.0;
  if (dot < l.cos_hr) return 1.0;  // beyond a stop
  const double delta = std::abs(std::atan2(l.mx * uy - l.my * ux, dot));
  const double dist = l.hr - delta;
  if (dist <= 0.0) return 1.0;
  return std::clamp(1.0 - dist / l.margin, 0.0, 1.0);
}

#define KH_INLINE [[gnu::always_inline]] inline

// ---------------------------------------------------------------------------------------------------------
// Serial arm. With c2 = (r^2 - l1^2 - l2^2) / (2 l1 l2) unclamped, f = 1 - c2^2 equals sin^2 theta2 inside
// the annulus and is negative outside: a smooth field whose zero set is det J = 0. Link 1's unit vector is
// u1 = ((l1 + l2 c2) p + sigma l2 s (y, -x)) / r^2 with s = |sin theta2| and sigma the posture.
// kLimits: whether any joint limit is enabled (without limits the limit fields are constant and skipped).
struct SerialSample {
  double f = 0;
  double s = 0;  // index_j
  double g1[2]{1, 1}, g2[2]{1, 1};
  double lim[2]{};
};

template <bool kLimits>
class SerialModel {
 public:
  using Sample = SerialSample;
  static constexpr int kModes = 2;
  // Contoured fields ("jobs"), one sign bit each: 0, 1 det J per posture; 2, 3 joint-1 limit per posture;
  // 4, 5 joint-2 limit per posture; 6 the union's reach.
  static constexpr int kJobs = 7;
  static constexpr bool kFiveBar = false;
  // Close to det J = 0 (sin^2 t2 < kKinkBand, or beyond), where the joint angles are not smooth in p.
  static bool NearKink(const SerialSample& o) { return o.f < kKinkBand; }
  // Jobs whose field is not a polynomial in p (the limit proxies), refined on such edges.
  static bool Refined(int job) { return job >= 2 && job <= 5; }
  static constexpr std::uint32_t kIkJobs = 0x3cu;  // the limit proxies: meaningful only where f >= 0

  explicit SerialModel(const SerialArm& arm) : l1_(arm.l1), l2_(arm.l2) {
    lim1_ = MakeLimitDir(arm.limits[0], arm.limit_margin);
    lim2_ = MakeLimitDir(arm.limits[1], arm.limit_margin);
    inv_2l1l2_ = 1.0 / (2.0 * l1_ * l2_);
    l1l1_l2l2_ = l1_ * l1_ + l2_ * l2_;
  }

  static JobInfo Job(int job) {
    if (job < 2) return {CurveKind::kSerialSingularity, job, -1};
    if (job < 4) return {CurveKind::kJointLimit, job - 2, 0};
    if (job < 6) return {CurveKind::kJointLimit, job - 4, 1};
    return {CurveKind::kReachBoundary, -1, -1};
  }
  bool JobActive(int job) const {
    if (job == 2 || job == 3) return lim1_.enabled;
    if (job == 4 || job == 5) return lim2_.enabled;
    return true;
  }

  // kIndices: whether to fill the joint-limit indices (the map's cells need them; contouring does not).
  template <bool kIndices = true>
  KH_INLINE void Eval(double x, double y, SerialSample& o) const {
    const double r2 = x * x + y * y;
    const double c2 = (r2 - l1l1_l2l2_) * inv_2l1l2_;
    o.f = 1.0 - c2 * c2;
    o.s = std::sqrt(std::max(o.f, 0.0));
    if constexpr (kLimits) {
      const double cc = std::clamp(c2, -1.0, 1.0);
      const double inv_r2 = r2 > 0.0 ? 1.0 / r2 : 0.0;
      const double k = l1_ + l2_ * cc, m = l2_ * o.s;
#pragma GCC unroll 2
      for (int p = 0; p < 2; ++p) {
        const double sigma = p == 0 ? 1.0 : -1.0;
        const double u1x = (k * x + sigma * m * y) * inv_r2, u1y = (k * y - sigma * m * x) * inv_r2;
        const double u2x = cc, u2y = sigma * o.s;
        o.g1[p] = LimitProxy(lim1_, u1x, u1y);
        o.g2[p] = LimitProxy(lim2_, u2x, u2y);
        if constexpr (kIndices) {
          o.lim[p] = std::max(LimitIndexDir(lim1_, u1x, u1y), LimitIndexDir(lim2_, u2x, u2y));
        }
      }
    }
  }

  static double Reach(const SerialSample& o) {
    if constexpr (!kLimits) return o.f;
    return std::max(std::min(o.f, std::min(o.g1[0], o.g2[0])), std::min(o.f, std::min(o.g1[1], o.g2[1])));
  }
  static double Field(int job, const SerialSample& o) {
    switch (job) {
      case 0:
      case 1:
        return o.f;
      case 2:
        return o.g1[0];
      case 3:
        return o.g1[1];
      case 4:
        return o.g2[0];
      case 5:
        return o.g2[1];
      default:
        return Reach(o);
    }
  }
  KH_INLINE static std::uint32_t Bits(const SerialSample& o) {
    const std::uint32_t f = o.f >= 0.0;
    std::uint32_t b = f | f << 1;
    if constexpr (kLimits) {
      b |= std::uint32_t{o.g1[0] >= 0.0} << 2 | std::uint32_t{o.g1[1] >= 0.0} << 3 |
           std::uint32_t{o.g2[0] >= 0.0} << 4 | std::uint32_t{o.g2[1] >= 0.0} << 5;
      b |= std::uint32_t{Reach(o) >= 0.0} << 6;
    } else {
      b |= 0x3cu | f << 6;
    }
    return b;
  }

  KH_INLINE static bool Reachable(const SerialSample& o, int p) {
    if constexpr (!kLimits) return o.f >= 0.0;
    return o.f >= 0.0 && o.g1[p] >= 0.0 && o.g2[p] >= 0.0;
  }

  // Whether a curve segment whose midpoint gave o belongs to the map's curve of that job.
  static bool Keep(int job, const SerialSample& o) {
    switch (job) {
      case 0:
        return o.g1[0] >= 0.0 && o.g2[0] >= 0.0;
      case 1:
        return o.g1[1] >= 0.0 && o.g2[1] >= 0.0;
      case 2:
        return o.f >= 0.0 && o.g2[0] >= 0.0;
      case 3:
        return o.f >= 0.0 && o.g2[1] >= 0.0;
      case 4:
        return o.f >= 0.0 && o.g1[0] >= 0.0;
      case 5:
        return o.f >= 0.0 && o.g1[1] >= 0.0;
      default:
        return true;
    }
  }

 private:
  double l1_, l2_, inv_2l1l2_, l1l1_l2l2_;
  LimitDir lim1_, lim2_;
};

// ---------------------------------------------------------------------------------------------------------
// Five-bar. Leg 1 (base A1, v = p - A1, d^2 = |v|^2, k = l1^2 - l3^2 + d^2): disc = 4 d^2 l1^2 - k^2 and
// f1 = disc / (4 l1^2 l3^2) = sin^2(t3 - t1) where the leg reaches, negative where it does not. With
// a/d = k / (2 d^2), h/d = sqrt(disc) / (2 d^2): B1 = (a/d) v - s1 (h/d) perp(v), P - B1 = alpha v + s1 beta perp(v)
// (alpha = 1 - a/d, beta = h/d), s1 = sign sin(t3 - t1). Leg 2 likewise. Then
// sin(t4 - t3) = cross(P - B1, P - B2) / (l3 l4) = [C (a1 a2 + s1 s2 b1 b2) + D (s2 a1 b2 - s1 b1 a2)] / (l3 l4),
// C = cross(v1, v2), D = dot(v1, v2). Outside the reach, sqrt(disc) is clamped to 0: a continuous extension.
struct FiveBarSample {
  double f1 = 0, f2 = 0;
  double ib = 0;                    // index_b
  double det[4]{};                  // sin(t4 - t3) per mode
  double g1[2]{1, 1}, g2[2]{1, 1};  // limit proxies: [0] leg sign +1, [1] leg sign -1
  double lim1[2]{}, lim2[2]{};      // joint-limit indices, same order
};

template <bool kLimits>
class FiveBarModel {
 public:
  using Sample = FiveBarSample;
  static constexpr int kModes = 4;
  // Jobs: 0-3 leg 1 stretched / folded (f1) per mode, 4-7 leg 2 (f2) per mode, 8-11 det A per mode,
  // 12-15 joint-1 limit per mode, 16-19 joint-2 limit per mode, 20 the union's reach.
  static constexpr int kJobs = 21;
  static constexpr bool kFiveBar = true;
  static bool NearKink(const FiveBarSample& o) { return std::min(o.f1, o.f2) < kKinkBand; }
  // det A and the limit proxies use sqrt(disc), clamped beyond the reach: refined on edges crossing it.
  static bool Refined(int job) { return job >= 8 && job < 20; }
  static constexpr std::uint32_t kIkJobs = 0xfff00u;  // det A and the limit proxies

  explicit FiveBarModel(const FiveBar& fb) : fb_(fb) {
    lim1_ = MakeLimitDir(fb.limits[0], fb.limit_margin);
    lim2_ = MakeLimitDir(fb.limits[1], fb.limit_margin);
    inv_f1_ = 1.0 / (4.0 * fb.l1 * fb.l1 * fb.l3 * fb.l3);
    inv_f2_ = 1.0 / (4.0 * fb.l2 * fb.l2 * fb.l4 * fb.l4);
    inv_ib_ = std::sqrt(inv_f1_ * inv_f2_);
    inv_l3l4_ = 1.0 / (fb.l3 * fb.l4);
    inv_l1_ = 1.0 / fb.l1;
    inv_l2_ = 1.0 / fb.l2;
    c1_ = fb.l1 * fb.l1 - fb.l3 * fb.l3;
    c2_ = fb.l2 * fb.l2 - fb.l4 * fb.l4;
    q1_ = 4.0 * fb.l1 * fb.l1;
    q2_ = 4.0 * fb.l2 * fb.l2;
  }

  // Leg sign slot of mode m: 0 for +1, 1 for -1.
  static int S1(int m) { return m >> 1; }
  static int S2(int m) { return m & 1; }

  static JobInfo Job(int job) {
    if (job < 4) return {CurveKind::kSerialSingularity, job, 0};
    if (job < 8) return {CurveKind::kSerialSingularity, job - 4, 1};
    if (job < 12) return {CurveKind::kParallelSingularity, job - 8, -1};
    if (job < 16) return {CurveKind::kJointLimit, job - 12, 0};
    if (job < 20) return {CurveKind::kJointLimit, job - 16, 1};
    return {CurveKind::kReachBoundary, -1, -1};
  }
  bool JobActive(int job) const {
    if (job >= 12 && job < 16) return lim1_.enabled;
    if (job >= 16 && job < 20) return lim2_.enabled;
    return true;
  }

  // kIndices: whether to fill the joint-limit indices (the map's cells need them; contouring does not).
  template <bool kIndices = true>
  KH_INLINE void Eval(double x, double y, FiveBarSample& o) const {
    const double v1x = x, v1y = y, v2x = x - fb_.l0, v2y = y;
    const double d1 = v1x * v1x + v1y * v1y, d2 = v2x * v2x + v2y * v2y;
    const double k1 = c1_ + d1, k2 = c2_ + d2;
    const double disc1 = q1_ * d1 - k1 * k1, disc2 = q2_ * d2 - k2 * k2;
    o.f1 = disc1 * inv_f1_;
    o.f2 = disc2 * inv_f2_;
    const double sq1 = std::sqrt(std::max(disc1, 0.0)), sq2 = std::sqrt(std::max(disc2, 0.0));
    o.ib = sq1 * sq2 * inv_ib_;
    const double h1 = d1 > 0.0 ? 0.5 / d1 : 0.0, h2 = d2 > 0.0 ? 0.5 / d2 : 0.0;
    const double ad1 = k1 * h1, bd1 = sq1 * h1, ad2 = k2 * h2, bd2 = sq2 * h2;
    const double a1 = 1.0 - ad1, a2 = 1.0 - ad2;
    const double c = (v1x * v2y - v1y * v2x) * inv_l3l4_, d = (v1x * v2x + v1y * v2y) * inv_l3l4_;
    const double caa = c * a1 * a2, cbb = c * bd1 * bd2, dab = d * a1 * bd2, dba = d * bd1 * a2;
    o.det[0] = caa + cbb + dab - dba;  // (+,+)
    o.det[1] = caa - cbb - dab - dba;  // (+,-)
    o.det[2] = caa - cbb + dab + dba;  // (-,+)
    o.det[3] = caa + cbb - dab + dba;  // (-,-)
    if constexpr (kLimits) {
      // The indices count only in the modes reachable here (Build); elsewhere they are left 0, saving atan2.
      const bool legs_reach = o.f1 >= 0.0 && o.f2 >= 0.0;
#pragma GCC unroll 2
      for (int s = 0; s < 2; ++s) {
        const double sg = s == 0 ? 1.0 : -1.0;
        // u1 = B1 / l1, u2 = (B2 - A2) / l2.
        const double u1x = (ad1 * v1x + sg * bd1 * v1y) * inv_l1_, u1y = (ad1 * v1y - sg * bd1 * v1x) * inv_l1_;
        const double u2x = (ad2 * v2x + sg * bd2 * v2y) * inv_l2_, u2y = (ad2 * v2y - sg * bd2 * v2x) * inv_l2_;
        o.g1[s] = LimitProxy(lim1_, u1x, u1y);
        o.g2[s] = LimitProxy(lim2_, u2x, u2y);
        if constexpr (kIndices) {
          o.lim1[s] = legs_reach && o.g1[s] >= 0.0 ? LimitIndexDir(lim1_, u1x, u1y) : 0.0;
          o.lim2[s] = legs_reach && o.g2[s] >= 0.0 ? LimitIndexDir(lim2_, u2x, u2y) : 0.0;
        }
      }
    }
  }

  static double ModeReach(const FiveBarSample& o, int m) {
    return std::min(std::min(o.f1, o.f2), std::min(o.g1[S1(m)], o.g2[S2(m)]));
  }
  static double Reach(const FiveBarSample& o) {
    if constexpr (!kLimits) return std::min(o.f1, o.f2);
    return std::max(std::max(ModeReach(o, 0), ModeReach(o, 1)), std::max(ModeReach(o, 2), ModeReach(o, 3)));
  }
  static double Field(int job, const FiveBarSample& o) {
    if (job < 4) return o.f1;
    if (job < 8) return o.f2;
    if (job < 12) return o.det[job - 8];
    if (job < 16) return o.g1[S1(job - 12)];
    if (job < 20) return o.g2[S2(job - 16)];
    return Reach(o);
  }
  KH_INLINE static std::uint32_t Bits(const FiveBarSample& o) {
    const std::uint32_t f1 = o.f1 >= 0.0, f2 = o.f2 >= 0.0;
    std::uint32_t b = f1 * 0xfu | (f2 * 0xfu) << 4;
    b |= std::uint32_t{o.det[0] >= 0.0} << 8 | std::uint32_t{o.det[1] >= 0.0} << 9 |
         std::uint32_t{o.det[2] >= 0.0} << 10 | std::uint32_t{o.det[3] >= 0.0} << 11;
    if constexpr (kLimits) {
#pragma GCC unroll 4
      for (int m = 0; m < 4; ++m) {
        b |= std::uint32_t{o.g1[S1(m)] >= 0.0} << (12 + m) | std::uint32_t{o.g2[S2(m)] >= 0.0} << (16 + m);
      }
      b |= std::uint32_t{Reach(o) >= 0.0} << 20;
    } else {
      b |= 0xff000u | (f1 & f2) << 20;
    }
    return b;
  }

  KH_INLINE static bool Reachable(const FiveBarSample& o, int m) {
    if constexpr (!kLimits) return o.f1 >= 0.0 && o.f2 >= 0.0;
    return o.f1 >= 0.0 && o.f2 >= 0.0 && o.g1[S1(m)] >= 0.0 && o.g2[S2(m)] >= 0.0;
  }
  static bool LimitsOk(const FiveBarSample& o, int m) { return o.g1[S1(m)] >= 0.0 && o.g2[S2(m)] >= 0.0; }

  static bool Keep(int job, const FiveBarSample& o) {
    if (job < 4) return o.f2 >= 0.0 && LimitsOk(o, job);
    if (job < 8) return o.f1 >= 0.0 && LimitsOk(o, job - 4);
    if (job < 12) return Reachable(o, job - 8);
    if (job < 16) return o.f1 >= 0.0 && o.f2 >= 0.0 && o.g2[S2(job - 12)] >= 0.0;
    if (job < 20) return o.f1 >= 0.0 && o.f2 >= 0.0 && o.g1[S1(job - 16)] >= 0.0;
    return true;
  }

 private:
  FiveBar fb_;
  LimitDir lim1_, lim2_;
  double inv_f1_, inv_f2_, inv_ib_, inv_l3l4_, inv_l1_, inv_l2_, c1_, c2_, q1_, q2_;
};

#undef KH_INLINE

}  // namespace kinhaptics::mechanisms::internal
