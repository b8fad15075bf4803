#include "kinematic_clamp.h"

#include <algorithm>
#include <array>
#include <cmath>

#include "kinhaptics/mechanisms/frames.h"
#include "obstacles.h"

namespace kinhaptics::engine::internal {
namespace {

using mechanisms::WrapAngle;

// Bisection along a segment: until the bracket is shorter than kBisectionTol [m], at most kBisections steps.
constexpr int kBisections = 40;
constexpr double kBisectionTol = 1e-10;
// Rounding allowance of the feasibility tests: a point projected onto a stop or a reach circle must pass.
constexpr double kLimitTol = 1e-12;  // [rad]
constexpr double kReachTol = 1e-12;  // relative
// Slides along the boundary per step (each one a bisection); enough for the curvature of these boundaries.
constexpr int kSlides = 4;
// Step of the numerical gradient of a constraint's margin [m].
constexpr double kGradientStep = 1e-7;
// Newton steps onto the parallel-singularity wall (quadratic convergence from a target within a few mm).
constexpr int kWallNewtonSteps = 5;
// E held on an obstacle sits this far outside the rim, relative to the radius, so that rounding never puts
// it inside; a link may touch a disc to within this relative distance (E on the rim ends the distal link).
constexpr double kRimTol = 1e-12;

constexpr double kLinkObstacleTol = 1e-9;
// With collide_links: whether the links cross a disc at q or on the way there from q_ref, sampled along the
// joint-space segment finely enough that no link point moves more than a quarter of the smallest radius per
// sample (a link may not jump over a disc between two steps).
constexpr int kMaxSweepSamples = 64;
bool LinksSweepThrough(const SimulationParams& p, const Eigen::Vector4d& q_ref, const Eigen::Vector4d& q) {
  const ObstacleSet& o = p.obstacles;
  if (!o.collide_links || o.count == 0) return false;
  if (LinksCross(p, q, kLinkObstacleTol)) return true;
  double r_min = o.discs[0].radius;
  for (int i = 1; i < o.count; ++i) r_min = std::min(r_min, o.discs[i].radius);
  const double reach = mechanisms::Reach(p.linkage);
  const double travel = (q - q_ref).cwiseAbs().maxCoeff() * reach;
  const int n = std::min(kMaxSweepSamples, static_cast<int>(std::ceil(travel / (0.25 * r_min))));
  for (int k = 1; k < n; ++k) {
    if (LinksCross(p, q_ref + (static_cast<double>(k) / n) * (q - q_ref), kLinkObstacleTol)) return true;
  }
  return false;
}

// Which constraint rejected a point.
enum class Fail { kNone, kReachOuter, kReachInner, kLimitMin, kLimitMax, kAssembly, kJump, kLinkObstacle };
struct Verdict {
  Fail fail = Fail::kNone;
  int index = 0;  // the leg or the joint
};

const std::array<mechanisms::JointLimit, 2>& Limits(const SimulationParams& p) { return mechanisms::Limits(p.linkage); }

double Near(double a, double ref) { return ref + WrapAngle(a - ref); }

// The legs as annuli: centre, outer and inner radius (mechanisms::LegAnnulus).
struct Leg {
  Eigen::Vector2d c;
  double outer, inner;
};
int NumLegs(const SimulationParams& p) { return mechanisms::LegCount(p.linkage); }
Leg GetLeg(const SimulationParams& p, int i) {
  const mechanisms::LegReach r = mechanisms::LegAnnulus(p.linkage, i);
  return {r.base, r.outer, r.inner};
}

// Inverse kinematics in the mode, unwrapped near q_ref, without the feasibility checks.
std::optional<Eigen::Vector4d> RawInverse(const SimulationParams& p, const Mode& mode, const Eigen::Vector2d& p_WE,
                                          const Eigen::Vector4d& q_ref) {
  const auto c = mechanisms::SolveInverse(p.linkage, p_WE, mode);
  if (!c) return std::nullopt;
  // The serial arm's (0, 0) stays (0, 0): q_ref has them 0 too.
  return Eigen::Vector4d(Near((*c)[0], q_ref[0]), Near((*c)[1], q_ref[1]), Near((*c)[2], q_ref[2]),
                         Near((*c)[3], q_ref[3]));
}

Verdict Check(const SimulationParams& p, const Mode& mode, const Eigen::Vector2d& p_WE, const Eigen::Vector4d& q_ref,
              Eigen::Vector4d* q_out) {
  for (int i = 0; i < NumLegs(p); ++i) {
    const Leg leg = GetLeg(p, i);
    const double r = (p_WE - leg.c).norm();
    if (r > leg.outer * (1.0 + kReachTol)) return {Fail::kReachOuter, i};
    if (r < leg.inner * (1.0 - kReachTol)) return {Fail::kReachInner, i};
  }
  const auto q = RawInverse(p, mode, p_WE, q_ref);
  if (!q) {
    // On a boundary circle within rounding: call it the nearer one of leg 0.
    const Leg leg = GetLeg(p, 0);
    const double r = (p_WE - leg.c).norm();
    return {r > 0.5 * (leg.outer + leg.inner) ? Fail::kReachOuter : Fail::kReachInner, 0};
  }
  const auto& limits = Limits(p);
  for (int i = 0; i < 2; ++i) {
    if (!limits[i].enabled) continue;
    if ((*q)[i] < limits[i].min - kLimitTol) return {Fail::kLimitMin, i};
    if ((*q)[i] > limits[i].max + kLimitTol) return {Fail::kLimitMax, i};
  }
  if (!mechanisms::InAssembly(p.linkage, *q, mode.assembly, kAssemblyMargin)) {
    return {Fail::kAssembly, 0};
  }
  if ((*q - q_ref).cwiseAbs().maxCoeff() > kMaxJointJump) return {Fail::kJump, 0};
  if (LinksSweepThrough(p, q_ref, *q)) return {Fail::kLinkObstacle, 0};
  if (q_out) *q_out = *q;
  return {};
}

// Margin (>= 0 feasible) of one IK-based constraint at p_WE; nullopt when the IK fails there.
std::optional<double> Margin(const SimulationParams& p, const Mode& mode, const Verdict& v, const Eigen::Vector2d& p_WE,
                             const Eigen::Vector4d& q_ref) {
  const auto q = RawInverse(p, mode, p_WE, q_ref);
  if (!q) return std::nullopt;
  const auto& limits = Limits(p);
  switch (v.fail) {
    case Fail::kLimitMin:
      return (*q)[v.index] - limits[v.index].min;
    case Fail::kLimitMax:
      return limits[v.index].max - (*q)[v.index];
    case Fail::kAssembly:
      return mode.assembly * std::sin((*q)[3] - (*q)[2]);
    default:
      return std::nullopt;
  }
}

// Gradient [1/m] of one IK-based constraint's margin at x by central differences (one-sided at an edge of
// the IK's domain); nullopt when the IK fails on both sides or the gradient vanishes.
std::optional<Eigen::Vector2d> MarginGradient(const SimulationParams& p, const Mode& mode, const Verdict& v,
                                              const Eigen::Vector2d& x, const Eigen::Vector4d& q_ref) {
  const auto g0 = Margin(p, mode, v, x, q_ref);
  if (!g0) return std::nullopt;
  Eigen::Vector2d grad;
  for (int k = 0; k < 2; ++k) {
    Eigen::Vector2d h = Eigen::Vector2d::Zero();
    h[k] = kGradientStep;
    const auto gp = Margin(p, mode, v, x + h, q_ref);
    const auto gm = Margin(p, mode, v, x - h, q_ref);
    if (gp && gm) {
      grad[k] = (*gp - *gm) / (2.0 * kGradientStep);
    } else if (gp) {
      grad[k] = (*gp - *g0) / kGradientStep;
    } else if (gm) {
      grad[k] = (*g0 - *gm) / kGradientStep;
    } else {
      return std::nullopt;
    }
  }
  const double n = grad.norm();
  if (!(n > 0.0) || !std::isfinite(n)) return std::nullopt;
  return grad;
}

// Outward unit normal of the violated constraint's boundary near p_b; nullopt when it has none.
std::optional<Eigen::Vector2d> OutwardNormal(const SimulationParams& p, const Mode& mode, const Verdict& v,
                                             const Eigen::Vector2d& p_b, const Eigen::Vector4d& q_ref) {
  if (v.fail == Fail::kReachOuter || v.fail == Fail::kReachInner) {
    const Eigen::Vector2d d = p_b - GetLeg(p, v.index).c;
    const double n = d.norm();
    if (!(n > 0.0)) return std::nullopt;
    return Eigen::Vector2d((v.fail == Fail::kReachOuter ? 1.0 : -1.0) * d / n);
  }
  if (v.fail == Fail::kJump || v.fail == Fail::kNone || v.fail == Fail::kLinkObstacle) return std::nullopt;
  const auto grad = MarginGradient(p, mode, v, p_b, q_ref);
  if (!grad) return std::nullopt;
  return Eigen::Vector2d(-grad->normalized());
}

// The five-bar's parallel-singularity wall, sin(t4 - t3) = kAssemblyMargin in the mode's sign, is no circle:
// Newton steps along the margin's gradient take the target onto it (the gradient from E, refreshed once).
std::optional<Eigen::Vector2d> ProjectOnAssemblyWall(const SimulationParams& p, const Mode& mode,
                                                     const Eigen::Vector2d& p_now, const Eigen::Vector2d& target,
                                                     const Eigen::Vector4d& q_ref) {
  const Verdict v{Fail::kAssembly, 0};
  // Aim a hair inside, so that the rounded result passes the feasibility test.
  const double aim = kAssemblyMargin * (1.0 + 1e-6);
  auto grad = MarginGradient(p, mode, v, p_now, q_ref);
  if (!grad) return std::nullopt;
  Eigen::Vector2d x = target;
  for (int k = 0; k < kWallNewtonSteps; ++k) {
    const auto g = Margin(p, mode, v, x, q_ref);
    if (!g) return std::nullopt;
    x -= ((*g - aim) / grad->squaredNorm()) * *grad;
    if (k == 1) {
      grad = MarginGradient(p, mode, v, x, q_ref);
      if (!grad) return std::nullopt;
    }
  }
  return x;
}

// The boundary curve of a stop or a reach constraint: a circle in E-space in every case.
//   reach of leg i: the annulus' outer or inner circle;
//   serial stop on theta1 = b: the circle about S(b) of radius l2;
//   serial stop on theta2 = b: the circle about the base of radius |l1 + l2 e^(i b)|;
//   five-bar stop on theta1 = b (theta2 = b): the circle about B1(b) (B2(b)) of radius l3 (l4).
struct Circle {
  Eigen::Vector2d c;
  double r;
};
std::optional<Circle> BoundaryCircle(const SimulationParams& p, const Verdict& v) {
  if (v.fail == Fail::kReachOuter || v.fail == Fail::kReachInner) {
    const Leg leg = GetLeg(p, v.index);
    return Circle{leg.c, v.fail == Fail::kReachOuter ? leg.outer : leg.inner};
  }
  if (v.fail != Fail::kLimitMin && v.fail != Fail::kLimitMax) return std::nullopt;
  const auto& lim = Limits(p)[v.index];
  const double b = v.fail == Fail::kLimitMin ? lim.min : lim.max;
  if (const mechanisms::SerialArm* arm = mechanisms::AsSerial(p.linkage)) {
    if (v.index == 0) return Circle{mechanisms::ElbowPosition(*arm, {b, 0.0}), arm->l2};
    return Circle{{0, 0}, std::hypot(arm->l1 + arm->l2 * std::cos(b), arm->l2 * std::sin(b))};
  }
  // Five-bar: leg v.index's distal link about its elbow at the stop.
  const Eigen::Vector2d elbow =
      mechanisms::JointPoints(p.linkage, {b, b, 0, 0}).elbow[static_cast<std::size_t>(v.index)];
  return Circle{elbow, mechanisms::LinkLengths(p.linkage)[static_cast<std::size_t>(v.index + 2)]};
}

std::optional<Eigen::Vector2d> Project(const Circle& k, const Eigen::Vector2d& target) {
  const Eigen::Vector2d d = target - k.c;
  const double n = d.norm();
  if (!(n > 0.0)) return std::nullopt;
  return Eigen::Vector2d(k.c + k.r * d / n);
}

// The intersections of two circles, the one nearer to target first; nullopt when they do not meet.
std::optional<std::array<Eigen::Vector2d, 2>> Intersect(const Circle& a, const Circle& b,
                                                        const Eigen::Vector2d& target) {
  const Eigen::Vector2d d = b.c - a.c;
  const double dist = d.norm();
  if (!(dist > 0.0)) return std::nullopt;
  const double x = (a.r * a.r - b.r * b.r + dist * dist) / (2.0 * dist);
  const double h2 = a.r * a.r - x * x;
  if (h2 < 0.0) return std::nullopt;
  const double h = std::sqrt(h2);
  const Eigen::Vector2d u = d / dist, n(-u.y(), u.x());
  std::array<Eigen::Vector2d, 2> pts{Eigen::Vector2d(a.c + x * u + h * n), Eigen::Vector2d(a.c + x * u - h * n)};
  if ((pts[1] - target).squaredNorm() < (pts[0] - target).squaredNorm()) std::swap(pts[0], pts[1]);
  return pts;
}

}  // namespace

Eigen::Vector2d EndEffector(const SimulationParams& p, const Eigen::Vector4d& q) {
  return mechanisms::EndEffectorPosition(p.linkage, q);
}

std::optional<Eigen::Vector4d> SolveFeasible(const SimulationParams& p, const Mode& mode, const Eigen::Vector2d& p_WE,
                                             const Eigen::Vector4d& q_ref) {
  Eigen::Vector4d q;
  if (!p_WE.allFinite() || Check(p, mode, p_WE, q_ref, &q).fail != Fail::kNone) return std::nullopt;
  if (Penetration(p.obstacles, p_WE) > 0.0) return std::nullopt;
  return q;
}

namespace {

// ClampToward without E's obstacles (the links' obstacles are part of the feasibility test).
ClampResult ClampFree(const SimulationParams& p, const Mode& mode, const Eigen::Vector4d& q_now,
                      const Eigen::Vector2d& p_now, const Eigen::Vector2d& p_target) {
  ClampResult r{q_now, p_now, false};
  Eigen::Vector2d target = p_target;
  Eigen::Vector4d q;
  for (int slide = 0; slide <= kSlides; ++slide) {
    const Verdict first = Check(p, mode, target, r.q, &q);
    if (first.fail == Fail::kNone) {
      r.q = q;
      r.p_WE = target;
      return r;
    }
    r.clamped = true;
    // A stop or a reach circle: the closest point of its boundary circle, when feasible, is the answer; when
    // that point breaks a second stop or reach, the nearest feasible corner of the two circles is.
    if (slide == 0) {
      if (const auto k1 = BoundaryCircle(p, first)) {
        if (const auto proj = Project(*k1, target)) {
          const Verdict second = Check(p, mode, *proj, r.q, &q);
          if (second.fail == Fail::kNone) {
            r.q = q;
            r.p_WE = *proj;
            return r;
          }
          const auto k2 = BoundaryCircle(p, second);
          if (k2 && !(second.fail == first.fail && second.index == first.index)) {
            if (const auto corners = Intersect(*k1, *k2, target)) {
              for (const Eigen::Vector2d& x : *corners) {
                if (Check(p, mode, x, r.q, &q).fail == Fail::kNone) {
                  r.q = q;
                  r.p_WE = x;
                  return r;
                }
              }
            }
          }
        }
      }
    }
    // The parallel-singularity wall: Newton onto it, accepted when feasible there.
    if (slide == 0 && first.fail == Fail::kAssembly) {
      if (const auto wall = ProjectOnAssemblyWall(p, mode, r.p_WE, target, r.q)) {
        if (Check(p, mode, *wall, r.q, &q).fail == Fail::kNone) {
          r.q = q;
          r.p_WE = *wall;
          return r;
        }
      }
    }
    // Otherwise bisection on the segment from the feasible point to the target: lo feasible, hi not.
    const Eigen::Vector2d from = r.p_WE;
    const double length = (target - from).norm();
    double lo = 0.0, hi = 1.0;
    Verdict v = first;
    for (int k = 0; k < kBisections && (hi - lo) * length > kBisectionTol; ++k) {
      const double mid = 0.5 * (lo + hi);
      const Verdict vm = Check(p, mode, from + mid * (target - from), r.q, &q);
      if (vm.fail == Fail::kNone) {
        lo = mid;
        r.q = q;
      } else {
        hi = mid;
        v = vm;
      }
    }
    if (lo > 0.0) r.p_WE = from + lo * (target - from);
    if (slide == kSlides) break;
    // Slide: what is left of the move, less its part along the violated boundary's outward normal.
    const auto n = OutwardNormal(p, mode, v, r.p_WE, r.q);
    if (!n) break;
    const Eigen::Vector2d rest = p_target - r.p_WE;
    const Eigen::Vector2d tangential = rest - std::max(0.0, rest.dot(*n)) * *n;
    if (tangential.norm() < kBisectionTol) break;
    target = r.p_WE + tangential;
  }
  return r;
}

}  // namespace

// E's obstacles: E moves as without them up to the rim of the first disc its motion enters, then slides
// along that rim (a god-object): by the part of the remaining move tangent to the rim, as an arc, never past
// the rim point nearest to the target. A push straight at the centre holds E where it touched.
namespace {
ClampResult ClampWithObstacles(const SimulationParams& p, const Mode& mode, const Eigen::Vector4d& q_now,
                               const Eigen::Vector2d& p_now, const Eigen::Vector2d& p_target) {
  ClampResult r = ClampFree(p, mode, q_now, p_now, p_target);
  const ObstacleSet& obs = p.obstacles;
  int i = -1;
  double t = 0;
  if (obs.count == 0 || !FirstEntry(obs, p_now, r.p_WE, &i, &t)) return r;
  const Disc& k = obs.discs[i];
  const Eigen::Vector2d entry = p_now + t * (r.p_WE - p_now) - k.p_WC;
  const double entry_norm = entry.norm();
  const Eigen::Vector2d n = entry_norm > 0.0 ? Eigen::Vector2d(entry / entry_norm) : Eigen::Vector2d(1.0, 0.0);
  const double rim = k.radius * (1.0 + kRimTol);
  const Eigen::Vector2d hit = k.p_WC + rim * n;
  // The move up to the rim (a free chord: nothing blocks it before the entry point).
  ClampResult at_hit = ClampFree(p, mode, q_now, p_now, hit);
  at_hit.clamped = true;
  if ((at_hit.p_WE - hit).norm() > kBisectionTol) return at_hit;
  // The arc: the tangential part of what is left, limited to the angle from n to the target's direction.
  const Eigen::Vector2d tangent(-n.y(), n.x());
  const Eigen::Vector2d to_target = p_target - k.p_WC;
  const double phi_target = std::atan2(n.x() * to_target.y() - n.y() * to_target.x(), n.dot(to_target));
  double angle = (p_target - hit).dot(tangent) / k.radius;
  if (angle * phi_target <= 0.0) return at_hit;
  angle = std::copysign(std::min(std::abs(angle), std::abs(phi_target)), phi_target);
  const double c = std::cos(angle), s = std::sin(angle);
  const Eigen::Vector2d slid = k.p_WC + rim * Eigen::Vector2d(c * n.x() - s * n.y(), s * n.x() + c * n.y());
  ClampResult along = ClampFree(p, mode, at_hit.q, hit, slid);
  if (Penetration(obs, along.p_WE) > 0.0) return at_hit;
  along.clamped = true;
  return along;
}
}  // namespace

ClampResult ClampToward(const SimulationParams& p, const Mode& mode, const Eigen::Vector4d& q_now,
                        const Eigen::Vector2d& p_now, const Eigen::Vector2d& p_target) {
  const ClampResult r = ClampWithObstacles(p, mode, q_now, p_now, p_target);
  // A slide along another boundary (ClampFree's) can end inside a disc the straight move did not enter:
  // then E stays where it was this step (outside every disc), held.
  if (p.obstacles.count > 0 && Penetration(p.obstacles, r.p_WE) > 0.0 && !(Penetration(p.obstacles, p_now) > 0.0)) {
    return ClampResult{q_now, p_now, true};
  }
  return r;
}

Eigen::Vector2i OnStop(const SimulationParams& p, const Eigen::Vector4d& q, double tol) {
  const auto& limits = Limits(p);
  Eigen::Vector2i on = Eigen::Vector2i::Zero();
  for (int i = 0; i < 2; ++i) {
    if (!limits[i].enabled) continue;
    if (q[i] >= limits[i].max - tol) {
      on[i] = 1;
    } else if (q[i] <= limits[i].min + tol) {
      on[i] = -1;
    }
  }
  return on;
}

}  // namespace kinhaptics::engine::internal
