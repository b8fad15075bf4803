#include "kinhaptics/mechanisms/workspace_map.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cassert>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace kinhaptics::mechanisms {
namespace {

constexpr int kMaxCellsPerSide = 4096;
// Regula falsi steps for curve points on edges that cross a reach circle (see Contour).
constexpr int kRefineSteps = 6;
// sin^2 of a leg's (or the serial elbow's) angle below which a curve point is refined.
constexpr double kKinkBand = 0.1;

// A joint limit in unit-vector form, so the map's inner loop needs no trig: with m the unit vector of the
// middle of [min, max] and hr its half range, q is within the limit iff dot(u(q), m) >= cos(hr).
struct LimitDir {
  bool enabled = false;
  double mx = 1, my = 0;
  double cos_hr = -1;
  double cos_band = -1;   // the joint-limit index is 0 where dot(u, m) >= cos(hr - margin)
  bool band_everywhere = false;
  double hr = kPi, margin = 1;
};

LimitDir MakeLimitDir(const JointLimit& l, double margin) {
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

struct JobInfo {
  CurveKind kind;
  int mode;
  int joint;
};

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
      case 1: return o.f;
      case 2: return o.g1[0];
      case 3: return o.g1[1];
      case 4: return o.g2[0];
      case 5: return o.g2[1];
      default: return Reach(o);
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
      case 0: return o.g1[0] >= 0.0 && o.g2[0] >= 0.0;
      case 1: return o.g1[1] >= 0.0 && o.g2[1] >= 0.0;
      case 2: return o.f >= 0.0 && o.g2[0] >= 0.0;
      case 3: return o.f >= 0.0 && o.g2[1] >= 0.0;
      case 4: return o.f >= 0.0 && o.g1[0] >= 0.0;
      case 5: return o.f >= 0.0 && o.g1[1] >= 0.0;
      default: return true;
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
  double ib = 0;                      // index_b
  double det[4]{};                    // sin(t4 - t3) per mode
  double g1[2]{1, 1}, g2[2]{1, 1};    // limit proxies: [0] leg sign +1, [1] leg sign -1
  double lim1[2]{}, lim2[2]{};        // joint-limit indices, same order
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

struct Segment {
  int job;
  std::int64_t edge[2];
  Eigen::Vector2d p[2];
};

// A segment end for stitching, packed so that it sorts as (key, seg_end): key = job * edges + edge in the
// high 32 bits (below 21 * 2 * 4096 * 4095 < 2^32), seg_end = segment * 2 + end in the low 32 bits.
using EndRecord = std::uint64_t;
inline EndRecord PackEnd(std::int64_t key, int seg_end) {
  return static_cast<std::uint64_t>(key) << 32 | static_cast<std::uint32_t>(seg_end);
}
inline std::int64_t EndKey(EndRecord r) { return static_cast<std::int64_t>(r >> 32); }
inline int EndSegEnd(EndRecord r) { return static_cast<int>(r & 0xffffffffu); }

// A refined curve point on an edge, cached: both squares sharing the edge refine it alike (same corners,
// same orientation), so the second one reuses the first one's result.
struct RefineEntry {
  std::int64_t key = -1;  // job * edges + edge
  std::uint32_t generation = 0;
  Eigen::Vector2d p{0, 0};
};
constexpr int kRefineCacheBits = 12;

struct Run {
  int start, end;  // columns [start, end)
  int key;
  int label;
};

void CheckGrid(const MapBox& box, int nx, int ny) {
  std::ostringstream os;
  if (nx < 2 || ny < 2 || nx > kMaxCellsPerSide || ny > kMaxCellsPerSide) {
    os << "map size must be within [2, " << kMaxCellsPerSide << "] cells per side, got " << nx << " x " << ny;
    throw std::invalid_argument(os.str());
  }
  if (!box.min_W.allFinite() || !box.max_W.allFinite() || !(box.min_W.x() < box.max_W.x()) ||
      !(box.min_W.y() < box.max_W.y())) {
    os << "map box needs finite min < max, got min (" << box.min_W.x() << ", " << box.min_W.y() << ") max ("
       << box.max_W.x() << ", " << box.max_W.y() << ")";
    throw std::invalid_argument(os.str());
  }
}

}  // namespace

struct MapBuilder::Scratch {
  std::vector<std::uint32_t> bits;               // per cell: bit job = field(job) >= 0
  std::vector<std::uint8_t> keys[4];             // per mode and cell: aspect key (0 none, 1 / 2 assembly +/-)
  std::vector<Segment> segments;
  std::vector<EndRecord> ends;
  std::vector<EndRecord> ends_tmp;               // radix sort buffer
  std::vector<RefineEntry> refine_cache;         // direct-mapped, valid when generation matches
  std::uint32_t refine_generation = 0;
  std::vector<int> partner;                      // seg_end -> seg_end, -1 open
  std::vector<std::uint8_t> visited;
  std::vector<Run> runs;
  std::vector<int> row_begin;
  std::vector<int> parent;
  std::vector<int> size;                         // cells of a root's component
  std::vector<int> label_of_root;

  template <class Model>
  void Build(const Model& model, const MapBox& box, int nx, int ny, WorkspaceMap* map);

 private:
  template <class Model>
  void Contour(const Model& model, WorkspaceMap* map);
  void Stitch(WorkspaceMap* map, JobInfo (*job_info)(int));
  void Label(WorkspaceMap* map, int mode);
};

namespace {

int FindRoot(std::vector<int>& parent, int a) {
  while (parent[a] != a) {
    parent[a] = parent[parent[a]];
    a = parent[a];
  }
  return a;
}

void Unite(std::vector<int>& parent, std::vector<int>& size, int a, int b) {
  a = FindRoot(parent, a);
  b = FindRoot(parent, b);
  if (a == b) return;
  if (b < a) std::swap(a, b);
  parent[b] = a;  // the smaller label is the root
  size[a] += size[b];
}

// Whether a corner of the 4 x 4 corners around square (i, j) (the square and its 8 neighbours) has the bit.
bool NearReach(const std::uint32_t* bit, int nx, int ny, int i, int j, std::uint32_t mask) {
  for (int jj = std::max(0, j - 1); jj <= std::min(ny - 1, j + 2); ++jj) {
    for (int ii = std::max(0, i - 1); ii <= std::min(nx - 1, i + 2); ++ii) {
      if (bit[jj * nx + ii] & mask) return true;
    }
  }
  return false;
}

// Sorts v ascending (as std::sort would: the values are distinct) by LSD radix on bytes, skipping the bytes
// all values share.
void RadixSort(std::vector<std::uint64_t>& v, std::vector<std::uint64_t>& tmp) {
  const std::size_t n = v.size();
  if (n < 2) return;
  tmp.resize(n);
  std::array<std::array<std::uint32_t, 256>, 8> count{};
  for (const std::uint64_t x : v) {
    for (int d = 0; d < 8; ++d) ++count[d][(x >> (8 * d)) & 0xffu];
  }
  std::uint64_t* src = v.data();
  std::uint64_t* dst = tmp.data();
  for (int d = 0; d < 8; ++d) {
    auto& c = count[d];
    if (c[(src[0] >> (8 * d)) & 0xffu] == n) continue;  // every value has this byte
    std::uint32_t sum = 0;
    for (auto& b : c) {
      const std::uint32_t t = b;
      b = sum;
      sum += t;
    }
    for (std::size_t r = 0; r < n; ++r) dst[c[(src[r] >> (8 * d)) & 0xffu]++] = src[r];
    std::swap(src, dst);
  }
  if (src != v.data()) std::copy(src, src + n, v.data());
}

template <class T>
void Resize(std::vector<T>& v, std::size_t n) {
  v.resize(n);
}

// Keeps room for half as much again, so that the next Recompute at the same size (a slider moved a little:
// a few more curve points, runs or aspects) does not allocate.
template <class T>
void Headroom(std::vector<T>& v) {
  if (v.capacity() < v.size() + v.size() / 2) v.reserve(2 * v.size());
}

}  // namespace

template <class Model>
void MapBuilder::Scratch::Build(const Model& model, const MapBox& box, int nx, int ny, WorkspaceMap* map) {
  const int cells = nx * ny;
  constexpr int kModes = Model::kModes;
  constexpr bool five_bar = Model::kFiveBar;
  using Sample = typename Model::Sample;
  map->mechanism = five_bar ? MapMechanism::kFiveBar : MapMechanism::kSerial;
  map->box = box;
  map->nx = nx;
  map->ny = ny;
  map->dx = (box.max_W.x() - box.min_W.x()) / nx;
  map->dy = (box.max_W.y() - box.min_W.y()) / ny;
  map->modes.resize(kModes);
  for (auto& m : map->modes) {
    Resize(m.reachable, cells);
    Resize(m.index, cells);
    Resize(m.index_a, five_bar ? cells : 0);
    Resize(m.limit_index, cells);
    Resize(m.assembly, cells);
    Resize(m.aspect, cells);
  }
  Resize(map->reachable_any, cells);
  Resize(map->index_b, five_bar ? cells : 0);
  Resize(bits, cells);
  for (int m = 0; m < kModes; ++m) Resize(keys[m], cells);

  // Raw pointers for the inner loop, in const arrays: byte stores may alias anything, and the compiler must
  // not reload the pointers (or the sample) after each of them.
  auto modes_ptr = [&](auto member) {
    std::array<decltype((map->modes[0].*member).data()), 4> out{};
    for (int m = 0; m < kModes; ++m) out[m] = (map->modes[m].*member).data();
    return out;
  };
  const auto reach = modes_ptr(&ModeFields::reachable);
  const auto index = modes_ptr(&ModeFields::index);
  const auto index_a = modes_ptr(&ModeFields::index_a);
  const auto limit = modes_ptr(&ModeFields::limit_index);
  const auto assembly = modes_ptr(&ModeFields::assembly);
  std::array<std::uint8_t*, 4> key_tmp{};
  for (int m = 0; m < kModes; ++m) key_tmp[m] = keys[m].data();
  const auto key = key_tmp;
  std::uint8_t* const any = map->reachable_any.data();
  float* const index_b = five_bar ? map->index_b.data() : nullptr;
  std::uint32_t* const bit = bits.data();
  const double x0 = box.min_W.x() + 0.5 * map->dx, y0 = box.min_W.y() + 0.5 * map->dy;
  const double dx = map->dx, dy = map->dy;

  Sample s;
  for (int j = 0; j < ny; ++j) {
    const double y = y0 + j * dy;
    for (int i = 0; i < nx; ++i) {
      const int k = j * nx + i;
      model.Eval(x0 + i * dx, y, s);
      const std::uint32_t b = Model::Bits(s);
      bool r[kModes];
      float idx[kModes], lim[kModes], ia[kModes];
      std::int8_t am[kModes];
      std::uint8_t kk[kModes];
#pragma GCC unroll 4
      for (int m = 0; m < kModes; ++m) {
        r[m] = Model::Reachable(s, m);
        if constexpr (five_bar) {
          ia[m] = static_cast<float>(std::abs(s.det[m]));
          const double prod = std::abs(s.det[m]) * s.ib;
          idx[m] = r[m] ? static_cast<float>(prod) : 0.0f;
          ia[m] = r[m] ? ia[m] : 0.0f;
          lim[m] = r[m] ? static_cast<float>(std::max(s.lim1[Model::S1(m)], s.lim2[Model::S2(m)])) : 0.0f;
          const std::int8_t a = s.det[m] >= 0.0 ? 1 : -1;
          am[m] = r[m] ? a : 0;
          kk[m] = static_cast<std::uint8_t>((r[m] && prod > 0.0) ? (a > 0 ? 1 : 2) : 0);
        } else {
          idx[m] = r[m] ? static_cast<float>(s.s) : 0.0f;
          lim[m] = r[m] ? static_cast<float>(s.lim[m]) : 0.0f;
          am[m] = r[m] ? 1 : 0;
          kk[m] = static_cast<std::uint8_t>((r[m] && s.s > 0.0) ? 1 : 0);
        }
      }
      float ib = 0.0f;
      if constexpr (five_bar) ib = static_cast<float>(s.ib);
      bool any_reach = false;
#pragma GCC unroll 4
      for (int m = 0; m < kModes; ++m) {
        any_reach |= r[m];
        index[m][k] = idx[m];
        limit[m][k] = lim[m];
        if constexpr (five_bar) index_a[m][k] = ia[m];
      }
      bit[k] = b;
#pragma GCC unroll 4
      for (int m = 0; m < kModes; ++m) {
        reach[m][k] = r[m];
        assembly[m][k] = am[m];
        key[m][k] = kk[m];
      }
      any[k] = any_reach;
      if constexpr (five_bar) index_b[k] = ib;
    }
  }

  map->aspects.clear();
  for (int m = 0; m < kModes; ++m) Label(map, m);
  Contour(model, map);
  Headroom(segments);
  Headroom(ends);
  Headroom(ends_tmp);
  Headroom(partner);
  Headroom(visited);
  Headroom(runs);
  Headroom(parent);
  Headroom(size);
  Headroom(label_of_root);
  Headroom(map->aspects);
  Headroom(map->curves);
  Headroom(map->curve_points);
}

template <class Model>
void MapBuilder::Scratch::Contour(const Model& model, WorkspaceMap* map) {
  const int nx = map->nx, ny = map->ny;
  const std::int64_t h_edges = static_cast<std::int64_t>(nx - 1) * ny;
  const std::uint32_t* bit = bits.data();
  constexpr std::uint32_t kReachBit = 1u << (Model::kJobs - 1);  // the last job is the union's reach
  std::uint32_t active = 0;
  for (int job = 0; job < Model::kJobs; ++job) {
    if (model.JobActive(job)) active |= 1u << job;
  }
  segments.clear();
  const std::int64_t all_edges = h_edges + static_cast<std::int64_t>(nx) * (ny - 1);
  refine_cache.resize(std::size_t{1} << kRefineCacheBits);
  if (++refine_generation == 0) {  // wrapped: stale entries could match again
    std::fill(refine_cache.begin(), refine_cache.end(), RefineEntry{});
    refine_generation = 1;
  }
  const std::uint32_t generation = refine_generation;
  const double x0 = map->box.min_W.x() + 0.5 * map->dx, y0 = map->box.min_W.y() + 0.5 * map->dy;
  typename Model::Sample corner[4], mid;
  for (int j = 0; j + 1 < ny; ++j) {
    for (int i = 0; i + 1 < nx; ++i) {
      const int k = j * nx + i;
      // Corners counter-clockwise: 0 (i, j), 1 (i+1, j), 2 (i+1, j+1), 3 (i, j+1).
      const std::uint32_t b0 = bit[k], b1 = bit[k + 1], b2 = bit[k + nx + 1], b3 = bit[k + nx];
      std::uint32_t diff = (b0 | b1 | b2 | b3) & ~(b0 & b1 & b2 & b3) & active;
      if (diff == 0) continue;
      if ((diff & Model::kIkJobs) != 0 && !NearReach(bit, nx, ny, i, j, kReachBit)) {
        // det A and the limit proxies extend beyond the workspace with zeros of no meaning; a square more
        // than a cell away from every reachable corner cannot hold a kept segment of theirs.
        diff &= ~Model::kIkJobs;
        if (diff == 0) continue;
      }

      const Eigen::Vector2d pc[4] = {{x0 + i * map->dx, y0 + j * map->dy},
                                     {x0 + (i + 1) * map->dx, y0 + j * map->dy},
                                     {x0 + (i + 1) * map->dx, y0 + (j + 1) * map->dy},
                                     {x0 + i * map->dx, y0 + (j + 1) * map->dy}};
      for (int c = 0; c < 4; ++c) model.template Eval<false>(pc[c].x(), pc[c].y(), corner[c]);
      const bool touches_reach = ((b0 | b1 | b2 | b3) & kReachBit) != 0;
      // Edges: 0 bottom (c0 -> c1), 1 right (c1 -> c2), 2 top (c3 -> c2), 3 left (c0 -> c3); oriented so that
      // both squares sharing an edge interpolate the same way and get the same point.
      const std::int64_t edge_id[4] = {static_cast<std::int64_t>(j) * (nx - 1) + i,
                                       h_edges + static_cast<std::int64_t>(j) * nx + i + 1,
                                       static_cast<std::int64_t>(j + 1) * (nx - 1) + i,
                                       h_edges + static_cast<std::int64_t>(j) * nx + i};
      static constexpr int kEdgeFrom[4] = {0, 1, 3, 0};
      static constexpr int kEdgeTo[4] = {1, 2, 2, 3};
      for (std::uint32_t rest = diff; rest != 0; rest &= rest - 1) {
        const int job = std::countr_zero(rest);
        const double v[4] = {Model::Field(job, corner[0]), Model::Field(job, corner[1]), Model::Field(job, corner[2]),
                             Model::Field(job, corner[3])};
        const int cs = (v[0] >= 0.0) | (v[1] >= 0.0) << 1 | (v[2] >= 0.0) << 2 | (v[3] >= 0.0) << 3;
        const bool refine = Model::Refined(job);
        auto point = [&](int e, bool refined) {
          const int ca = kEdgeFrom[e], cb = kEdgeTo[e];
          double va = v[ca], vb = v[cb];
          double t = va / (va - vb);
          if (refined && (Model::NearKink(corner[ca]) || Model::NearKink(corner[cb]))) {
            // Near a leg's reach circle the angles go like sqrt(distance) (and the extension beyond it is
            // clamped): linear interpolation is off by a good part of a cell. Illinois regula falsi instead.
            const std::int64_t cache_key = job * all_edges + edge_id[e];
            RefineEntry& entry = refine_cache[static_cast<std::size_t>(
                (static_cast<std::uint64_t>(cache_key) * 0x9E3779B97F4A7C15ull) >> (64 - kRefineCacheBits))];
            if (entry.generation == generation && entry.key == cache_key) return entry.p;
            double ta = 0.0, tb = 1.0;
            int side = 0;
            for (int it = 0; it < kRefineSteps; ++it) {
              const Eigen::Vector2d pt = pc[ca] + t * (pc[cb] - pc[ca]);
              model.template Eval<false>(pt.x(), pt.y(), mid);
              const double vt = Model::Field(job, mid);
              if (vt == 0.0) break;
              if ((vt >= 0.0) == (va >= 0.0)) {
                ta = t;
                va = vt;
                if (side == -1) vb *= 0.5;
                side = -1;
              } else {
                tb = t;
                vb = vt;
                if (side == 1) va *= 0.5;
                side = 1;
              }
              t = ta + (tb - ta) * va / (va - vb);
            }
            entry.key = cache_key;
            entry.generation = generation;
            entry.p = pc[ca] + t * (pc[cb] - pc[ca]);
            return entry.p;
          }
          return Eigen::Vector2d(pc[ca] + t * (pc[cb] - pc[ca]));
        };
        auto emit = [&](int ea, int eb) {
          Segment sg{job, {edge_id[ea], edge_id[eb]}, {point(ea, false), point(eb, false)}};
          const Eigen::Vector2d m = 0.5 * (sg.p[0] + sg.p[1]);
          model.template Eval<false>(m.x(), m.y(), mid);
          const bool keep = Model::Keep(job, mid);
          // Refining costs kRefineSteps evaluations per point: only for segments kept, or that may be kept
          // once refined (a corner of the square reaches), not for the extension's curves far outside.
          if (!keep && !(refine && touches_reach)) return;
          if (refine) {
            sg.p[0] = point(ea, true);
            sg.p[1] = point(eb, true);
            if (!keep) {
              const Eigen::Vector2d m2 = 0.5 * (sg.p[0] + sg.p[1]);
              model.template Eval<false>(m2.x(), m2.y(), mid);
              if (!Model::Keep(job, mid)) return;
            }
          }
          segments.push_back(sg);
        };
        const int pop = std::popcount(static_cast<unsigned>(cs));
        if (pop == 1 || pop == 3) {
          const int lone = pop == 1 ? cs : 15 ^ cs;
          const int c = std::countr_zero(static_cast<unsigned>(lone));
          emit((c + 3) & 3, c);
        } else if (cs == 3 || cs == 12) {
          emit(3, 1);
        } else if (cs == 6 || cs == 9) {
          emit(0, 2);
        } else {  // saddle 5 or 10: the centre's sign decides which corners connect
          const bool centre_positive = v[0] + v[1] + v[2] + v[3] >= 0.0;
          if ((cs == 5) == centre_positive) {
            emit(0, 1);
            emit(2, 3);
          } else {
            emit(3, 0);
            emit(1, 2);
          }
        }
      }
    }
  }
  Stitch(map, &Model::Job);
}

void MapBuilder::Scratch::Stitch(WorkspaceMap* map, JobInfo (*job_info)(int)) {
  const std::int64_t edges = static_cast<std::int64_t>(map->nx - 1) * map->ny +
                             static_cast<std::int64_t>(map->nx) * (map->ny - 1);
  const int n = static_cast<int>(segments.size());
  ends.clear();
  for (int s = 0; s < n; ++s) {
    for (int e = 0; e < 2; ++e) ends.push_back(PackEnd(segments[s].job * edges + segments[s].edge[e], 2 * s + e));
  }
  RadixSort(ends, ends_tmp);
  partner.assign(2 * n, -1);
  for (std::size_t r = 0; r + 1 < ends.size(); ++r) {
    if (EndKey(ends[r]) == EndKey(ends[r + 1])) {
      partner[EndSegEnd(ends[r])] = EndSegEnd(ends[r + 1]);
      partner[EndSegEnd(ends[r + 1])] = EndSegEnd(ends[r]);
      ++r;
    }
  }
  visited.assign(n, 0);
  map->curves.clear();
  map->curve_points.clear();
  // Walks from segment s entering at end e; appends the points and marks the segments.
  auto walk = [&](int s, int e, bool closed) {
    Curve c;
    const JobInfo info = job_info(segments[s].job);
    c.kind = info.kind;
    c.mode = info.mode;
    c.joint = info.joint;
    c.closed = closed;
    c.begin = static_cast<int>(map->curve_points.size());
    map->curve_points.push_back(segments[s].p[e]);
    while (s >= 0 && !visited[s]) {
      visited[s] = 1;
      map->curve_points.push_back(segments[s].p[1 - e]);
      const int next = partner[2 * s + (1 - e)];
      if (next < 0) break;
      s = next >> 1;
      e = next & 1;
    }
    if (closed) map->curve_points.pop_back();  // the loop's last point repeats the first
    c.end = static_cast<int>(map->curve_points.size());
    map->curves.push_back(c);
  };
  for (int s = 0; s < n; ++s) {
    if (visited[s]) continue;
    if (partner[2 * s] < 0) walk(s, 0, false);
    else if (partner[2 * s + 1] < 0) walk(s, 1, false);
  }
  for (int s = 0; s < n; ++s) {
    if (!visited[s]) walk(s, 0, true);
  }
}

void MapBuilder::Scratch::Label(WorkspaceMap* map, int mode) {
  const int nx = map->nx, ny = map->ny;
  const std::uint8_t* key = keys[mode].data();
  runs.clear();
  row_begin.resize(ny + 1);
  parent.clear();
  size.clear();
  // Pass 1: runs of equal nonzero key per row; a run joins the previous row's overlapping runs of the same
  // key (4-connectivity, so that regions touching only at a corner, as across a crossing of two curves, stay
  // apart).
  for (int j = 0; j < ny; ++j) {
    row_begin[j] = static_cast<int>(runs.size());
    const std::uint8_t* row = key + static_cast<std::size_t>(j) * nx;
    int i = 0;
    while (i < nx) {
      if (row[i] == 0) {
        ++i;
        continue;
      }
      const int start = i;
      const std::uint8_t kk = row[i];
      while (i < nx && row[i] == kk) ++i;
      const int label = static_cast<int>(parent.size());
      parent.push_back(label);
      size.push_back(i - start);
      runs.push_back({start, i, kk, label});
    }
    if (j > 0) {
      int a = row_begin[j - 1];
      const int a_end = row_begin[j];
      for (int b = row_begin[j]; b < static_cast<int>(runs.size()); ++b) {
        while (a < a_end && runs[a].end <= runs[b].start) ++a;
        for (int c = a; c < a_end && runs[c].start < runs[b].end; ++c) {
          if (runs[c].key == runs[b].key) Unite(parent, size, runs[c].label, runs[b].label);
        }
      }
    }
  }
  row_begin[ny] = static_cast<int>(runs.size());
  // Pass 2: roots to aspect ids in scan order; cells between runs, and components of less than
  // kMinAspectArea (the pieces a thin wedge or sliver falls into near its tip, below the map's resolution),
  // get -1. The threshold is an area, not a cell count, so that it means the same region at every grid size.
  const double min_cells = kMinAspectArea / (map->dx * map->dy);
  label_of_root.assign(parent.size(), -1);
  std::int32_t* aspect = map->modes[mode].aspect.data();
  const double cell_area = map->dx * map->dy;
  for (int j = 0; j < ny; ++j) {
    std::int32_t* row = aspect + static_cast<std::size_t>(j) * nx;
    int filled = 0;
    for (int r = row_begin[j]; r < row_begin[j + 1]; ++r) {
      const Run& run = runs[r];
      const int root = FindRoot(parent, run.label);
      if (size[root] < min_cells) continue;  // below kMinAspectArea: in no aspect
      if (label_of_root[root] < 0) {
        label_of_root[root] = static_cast<int>(map->aspects.size());
        Aspect a;
        a.mode = mode;
        a.assembly_mode = run.key == 2 ? -1 : 1;
        a.seed_cell = j * nx + run.start;
        map->aspects.push_back(a);
      }
      const int id = label_of_root[root];
      Aspect& a = map->aspects[id];
      a.cells += run.end - run.start;
      a.area = a.cells * cell_area;
      std::fill(row + filled, row + run.start, -1);
      std::fill(row + run.start, row + run.end, id);
      filled = run.end;
    }
    std::fill(row + filled, row + nx, -1);
  }
  Headroom(runs);
  Headroom(parent);
  Headroom(size);
  Headroom(label_of_root);
}

const char* ToString(CurveKind kind) {
  switch (kind) {
    case CurveKind::kSerialSingularity: return "serial_singularity";
    case CurveKind::kParallelSingularity: return "parallel_singularity";
    case CurveKind::kJointLimit: return "joint_limit";
    case CurveKind::kReachBoundary: return "reach_boundary";
  }
  return "serial_singularity";
}

MapBox DefaultBox(const SerialArm& arm) {
  const double r = 1.05 * (arm.l1 + arm.l2);
  return MapBox{{-r, -r}, {r, r}};
}

MapBox DefaultBox(const FiveBar& fb) {
  const double r1 = fb.l1 + fb.l3, r2 = fb.l2 + fb.l4;
  const double xmin = std::max(-r1, fb.l0 - r2), xmax = std::min(r1, fb.l0 + r2);
  const double ymax = std::min(r1, r2);
  const double cx = 0.5 * (xmin + xmax);
  const double half = 1.05 * std::max(0.5 * (xmax - xmin), ymax);
  return MapBox{{cx - half, -half}, {cx + half, half}};
}

int WorkspaceMap::CellOf(const Eigen::Vector2d& p_W) const {
  if (nx <= 0 || ny <= 0 || !p_W.allFinite()) return -1;
  const double fx = (p_W.x() - box.min_W.x()) / dx, fy = (p_W.y() - box.min_W.y()) / dy;
  if (!(fx >= 0.0 && fy >= 0.0 && fx < nx && fy < ny)) return -1;
  return static_cast<int>(fy) * nx + static_cast<int>(fx);
}

int WorkspaceMap::AspectCount(int mode) const {
  return static_cast<int>(std::count_if(aspects.begin(), aspects.end(), [mode](const Aspect& a) {
    return a.mode == mode;
  }));
}

MapBuilder::MapBuilder() : scratch_(std::make_unique<Scratch>()) {}
MapBuilder::~MapBuilder() = default;
MapBuilder::MapBuilder(MapBuilder&&) noexcept = default;
MapBuilder& MapBuilder::operator=(MapBuilder&&) noexcept = default;

void MapBuilder::Recompute(const SerialArm& arm, const MapBox& box, int nx, int ny, WorkspaceMap* map) {
  assert(map != nullptr);
  ValidateOrThrow(arm);  // allocates only when invalid
  CheckGrid(box, nx, ny);
  if (arm.limits[0].enabled || arm.limits[1].enabled) {
    scratch_->Build(SerialModel<true>(arm), box, nx, ny, map);
  } else {
    scratch_->Build(SerialModel<false>(arm), box, nx, ny, map);
  }
}

void MapBuilder::Recompute(const FiveBar& fb, const MapBox& box, int nx, int ny, WorkspaceMap* map) {
  assert(map != nullptr);
  ValidateOrThrow(fb);  // allocates only when invalid
  CheckGrid(box, nx, ny);
  if (fb.limits[0].enabled || fb.limits[1].enabled) {
    scratch_->Build(FiveBarModel<true>(fb), box, nx, ny, map);
  } else {
    scratch_->Build(FiveBarModel<false>(fb), box, nx, ny, map);
  }
}

WorkspaceMap ComputeMap(const SerialArm& arm, const MapBox& box, int nx, int ny) {
  WorkspaceMap map;
  MapBuilder().Recompute(arm, box, nx, ny, &map);
  return map;
}

WorkspaceMap ComputeMap(const FiveBar& fb, const MapBox& box, int nx, int ny) {
  WorkspaceMap map;
  MapBuilder().Recompute(fb, box, nx, ny, &map);
  return map;
}

}  // namespace kinhaptics::mechanisms
