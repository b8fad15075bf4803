#include "obstacles.h"

#include <algorithm>
#include <cmath>

#include "kinhaptics/mechanisms/five_bar.h"
#include "kinhaptics/mechanisms/serial_arm.h"

namespace kinhaptics::engine::internal {

double SegmentDistance(const Segment& s, const Eigen::Vector2d& x) {
  const Eigen::Vector2d d = s.b - s.a;
  const double len2 = d.squaredNorm();
  const double t = len2 > 0.0 ? std::clamp((x - s.a).dot(d) / len2, 0.0, 1.0) : 0.0;
  return (s.a + t * d - x).norm();
}

double Penetration(const ObstacleSet& o, const Eigen::Vector2d& x) {
  double depth = 0.0;
  for (int i = 0; i < o.count; ++i) depth = std::max(depth, o.discs[i].radius - (x - o.discs[i].p_WC).norm());
  return depth;
}

bool FirstEntry(const ObstacleSet& o, const Eigen::Vector2d& from, const Eigen::Vector2d& to, int* disc, double* t) {
  const Eigen::Vector2d d = to - from;
  const double a = d.squaredNorm();
  bool hit = false;
  double best = 2.0;
  for (int i = 0; i < o.count; ++i) {
    const Disc& k = o.discs[i];
    const Eigen::Vector2d f = from - k.p_WC;
    // |f + t d|^2 = r^2: a t^2 + 2 b t + c = 0, entering at the smaller root.
    const double b = f.dot(d), c = f.squaredNorm() - k.radius * k.radius;
    if (c <= 0.0) {
      // Starting on (or, by rounding, just inside) the rim: an entry only when moving inward.
      if (b < 0.0 && 0.0 < best) {
        best = 0.0;
        *disc = i;
        hit = true;
      }
      continue;
    }
    if (!(a > 0.0) || b >= 0.0) continue;
    const double disc_b = b * b - a * c;
    if (disc_b <= 0.0) continue;  // misses, or grazes the rim
    const double t0 = (-b - std::sqrt(disc_b)) / a;
    if (t0 >= 0.0 && t0 <= 1.0 && t0 < best) {
      best = t0;
      *disc = i;
      hit = true;
    }
  }
  if (hit) *t = best;
  return hit;
}

bool LinksCross(const SimulationParams& p, const Eigen::Vector4d& q, double rel_tol) {
  const ObstacleSet& o = p.obstacles;
  if (!o.collide_links || o.count == 0) return false;
  const LinkSegments l = Links(p, q);
  for (int i = 0; i < o.count; ++i) {
    for (int k = 0; k < l.count; ++k) {
      if (SegmentDistance(l.s[k], o.discs[i].p_WC) < o.discs[i].radius * (1.0 - rel_tol)) return true;
    }
  }
  return false;
}

int ContactDisc(const SimulationParams& p, const Eigen::Vector4d& q, const Eigen::Vector2d& p_WE) {
  const ObstacleSet& o = p.obstacles;
  for (int i = 0; i < o.count; ++i) {
    if ((p_WE - o.discs[i].p_WC).norm() <= o.discs[i].radius + kObstacleContactTol) return i;
  }
  if (!o.collide_links) return -1;
  const LinkSegments l = Links(p, q);
  for (int i = 0; i < o.count; ++i) {
    for (int k = 0; k < l.count; ++k) {
      if (SegmentDistance(l.s[k], o.discs[i].p_WC) <= o.discs[i].radius + kObstacleContactTol) return i;
    }
  }
  return -1;
}

}  // namespace kinhaptics::engine::internal
