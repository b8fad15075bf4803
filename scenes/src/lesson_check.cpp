// The lesson checker: each study case's claim against the aspect queries and the obstacles.
#include "kinhaptics/scenes/lesson_check.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>
#include <queue>
#include <utility>
#include <variant>

#include "kinhaptics/mechanisms/aspect_path.h"
#include "kinhaptics/mechanisms/friction.h"
#include "kinhaptics/mechanisms/workspace_map.h"

namespace kinhaptics::scenes {
namespace {

namespace mech = kinhaptics::mechanisms;
using engine::MechanismKind;

std::string Fmt(const char* f, double a) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), f, a);
  return buf;
}
// One snprintf, no operator+ chain: GCC 12 at -O3 warns falsely (-Wrestrict) on the temporaries.
std::string Point(const Eigen::Vector2d& p) {
  char buf[80];
  std::snprintf(buf, sizeof(buf), "(%.4g, %.4g)", p.x(), p.y());
  return buf;
}

std::string ModeName(MechanismKind k, const engine::Mode& m) {
  auto sign = [](int s) { return s > 0 ? "+" : "-"; };
  if (k == MechanismKind::kSerial) return std::string("posture ") + (m.posture > 0 ? "+1" : "-1");
  return std::string("working mode (") + sign(m.working.s1) + "," + sign(m.working.s2) + ") assembly " +
         (m.assembly > 0 ? "+1" : "-1");
}

// A cell definer not computed yet (definers lie in [0, 1]).
constexpr double kNotYet = -3.0;

// Every sign of a mode (posture, working mode, assembly mode) as one index.
int ModeKey(const engine::Mode& m) {
  return (m.posture > 0 ? 1 : 0) | (m.working.s1 > 0 ? 2 : 0) | (m.working.s2 > 0 ? 4 : 0) | (m.assembly > 0 ? 8 : 0);
}

class Checker {
 public:
  // definers: the cells' active definers per mode (ModeKey), kNotYet until computed; shared by the checks
  // of one lesson (they depend on the mechanism's setup, the mode and the cell only).
  Checker(const MechanismSetup& setup, const StudyCase& c, const mech::WorkspaceMap& map,
          std::array<std::vector<double>, kModeKeys>& definers)
      : setup_(setup), case_(c), kind_(c.mechanism), map_(map), definers_(definers) {
    for (const auto& o : c.obstacles) obstacles_.push_back({o.p_WC, o.radius});
  }

  // The same-aspect query in mode m, the five-bar's aspect held to m's assembly mode.
  mech::AspectPath Query(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const engine::Mode& m) const {
    const int mode = mech::ModeIndex(kind_, m);
    const auto& p = setup_.params;
    mech::AspectPath path = std::visit([&](const auto& l) { return mech::SameAspect(l, map_, a, b, mode, obstacles_); },
                                       p.linkage);
    if (path.status == mech::PathStatus::kFound && kind_ == MechanismKind::kFiveBar &&
        map_.aspects[static_cast<std::size_t>(path.origin_aspect)].assembly_mode != m.assembly) {
      path.status = mech::PathStatus::kDifferentAspect;
    }
    return path;
  }

  // The active definer at p in mode m (analytic), nullopt when unreachable there within the stops.
  std::optional<double> Definer(const Eigen::Vector2d& p, const engine::Mode& m) const {
    const auto& sp = setup_.params;
    const auto q = mech::SolveInMode(sp.linkage, p, m);
    if (!q) return std::nullopt;
    return mech::ComputeDefiners(sp.linkage, *q).Get(sp.rendering);
  }

  // The widest path from a to b over the 4-connected cells of `aspect` in mode m that are not wholly inside
  // an obstacle: the largest value d such that a path keeps every cell's definer >= d (a cell wholly inside
  // an obstacle is blocked, one the rim crosses is passable, so the value errs toward a better path: a
  // "close" verdict it gives is not an artefact of the grid). The cell where the best path is lowest too.
  struct Widest {
    double definer = -1;  // -1: no path
    Eigen::Vector2d p_W = Eigen::Vector2d::Zero();
  };
  Widest WidestPath(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const engine::Mode& m, int aspect) const {
    const int mi = mech::ModeIndex(kind_, m);
    const int ka = map_.CellOf(a), kb = map_.CellOf(b);
    Widest w;
    if (ka < 0 || kb < 0) return w;
    const double half_diag = 0.5 * std::hypot(map_.dx, map_.dy);
    std::vector<double> value(static_cast<std::size_t>(map_.Cells()), -2.0);  // -2: not yet evaluated
    auto cell_value = [&](int k) {
      double& v = value[static_cast<std::size_t>(k)];
      if (v > -2.0) return v;
      v = -1.0;
      if (map_.modes[static_cast<std::size_t>(mi)].aspect[static_cast<std::size_t>(k)] != aspect) return v;
      const Eigen::Vector2d p = map_.CellCenter(k % map_.nx, k / map_.nx);
      for (const auto& o : obstacles_) {
        if ((p - o.center_W).norm() + half_diag <= o.radius) return v;
      }
      std::vector<double>& memo = definers_[static_cast<std::size_t>(ModeKey(m))];
      if (memo.empty()) memo.assign(static_cast<std::size_t>(map_.Cells()), kNotYet);
      double& d = memo[static_cast<std::size_t>(k)];
      if (d == kNotYet) d = Definer(p, m).value_or(-1.0);  // -1: unreachable in m
      v = d;
      return v;
    };
    // Dijkstra on the bottleneck: the cell with the largest path minimum first.
    std::vector<double> best(static_cast<std::size_t>(map_.Cells()), -1.0);
    std::vector<int> from(static_cast<std::size_t>(map_.Cells()), -1);
    std::priority_queue<std::pair<double, int>> todo;
    const double va = std::max(cell_value(ka), 0.0);
    best[static_cast<std::size_t>(ka)] = va;
    todo.push({va, ka});
    while (!todo.empty()) {
      const auto [v, k] = todo.top();
      todo.pop();
      if (v < best[static_cast<std::size_t>(k)]) continue;
      if (k == kb) break;
      const int i = k % map_.nx, j = k / map_.nx;
      const int di[4] = {1, -1, 0, 0}, dj[4] = {0, 0, 1, -1};
      for (int n = 0; n < 4; ++n) {
        const int ii = i + di[n], jj = j + dj[n];
        if (ii < 0 || jj < 0 || ii >= map_.nx || jj >= map_.ny) continue;
        const int kk = jj * map_.nx + ii;
        const double c = kk == kb ? std::max(cell_value(kk), 0.0) : cell_value(kk);
        if (c < 0.0) continue;
        const double nv = std::min(v, c);
        if (nv > best[static_cast<std::size_t>(kk)]) {
          best[static_cast<std::size_t>(kk)] = nv;
          from[static_cast<std::size_t>(kk)] = k;
          todo.push({nv, kk});
        }
      }
    }
    if (best[static_cast<std::size_t>(kb)] < 0.0) return w;
    w.definer = best[static_cast<std::size_t>(kb)];
    // The lowest cell of the best path (the origin's and the target's own cells aside).
    double low = 2.0;
    for (int k = from[static_cast<std::size_t>(kb)]; k >= 0 && k != ka; k = from[static_cast<std::size_t>(k)]) {
      if (value[static_cast<std::size_t>(k)] < low) {
        low = value[static_cast<std::size_t>(k)];
        w.p_W = map_.CellCenter(k % map_.nx, k / map_.nx);
      }
    }
    return w;
  }

  CaseCheck Run() const {
    CaseCheck r;
    r.mechanism = std::string(engine::ToString(kind_));
    r.name = case_.name;
    const double f1 = setup_.params.friction.f1;
    const engine::Mode& start = case_.start_mode;
    switch (case_.claim) {
      case 1: {
        r.claim = "smooth";
        const auto p = Query(case_.p_WOrigin, case_.p_WTarget, start);
        if (p.status != mech::PathStatus::kFound) return Fail(r, NoPath(p, start));
        const Widest w = WidestPath(case_.p_WOrigin, case_.p_WTarget, start, p.origin_aspect);
        r.evidence = "origin and target in aspect " + std::to_string(p.origin_aspect) + " of " + ModeName(kind_, start) +
                     ", a path of lowest definer " + Fmt("%.3f", w.definer) + " (f1 = " + Fmt("%.3g", f1) + ")";
        return r;
      }
      case 2: {
        r.claim = "close";
        const auto p = Query(case_.p_WOrigin, case_.p_WTarget, start);
        if (p.status != mech::PathStatus::kFound) return Fail(r, NoPath(p, start));
        const Widest w = WidestPath(case_.p_WOrigin, case_.p_WTarget, start, p.origin_aspect);
        if (!(w.definer < f1)) {
          return Fail(r, "a path avoids the friction zone: its lowest definer " + Fmt("%.3f", w.definer) +
                             " is not below f1 = " + Fmt("%.3g", f1) + " (" + ModeName(kind_, start) + ")");
        }
        r.evidence = "origin and target in aspect " + std::to_string(p.origin_aspect) + " of " + ModeName(kind_, start) +
                     "; every path's lowest definer is at most " + Fmt("%.3f", w.definer) + " < f1 = " +
                     Fmt("%.3g", f1) + " (the best path is lowest near " + Point(w.p_W) + ")";
        return r;
      }
      case 3: {
        r.claim = "mode_change";
        if (!case_.mode_change) return Fail(r, "the case names no mode_change");
        const auto before = Query(case_.p_WOrigin, case_.p_WTarget, start);
        if (before.status == mech::PathStatus::kFound) {
          return Fail(r, "a path joins origin and target in the start mode " + ModeName(kind_, start) +
                             " (aspect " + std::to_string(before.origin_aspect) + "): no change is needed");
        }
        const int k = case_.mode_change->after_waypoint;
        const Eigen::Vector2d at = k == 0 ? case_.p_WOrigin : case_.waypoints[static_cast<std::size_t>(k - 1)];
        if (k > 0) {
          const auto to_change = Query(case_.p_WOrigin, at, start);
          if (to_change.status != mech::PathStatus::kFound) {
            return Fail(r, "the change point " + Point(at) + " cannot be reached in the start mode: " +
                               NoPath(to_change, start));
          }
        }
        const engine::Mode& next = case_.mode_change->mode;
        const auto after = Query(at, case_.p_WTarget, next);
        if (after.status != mech::PathStatus::kFound) return Fail(r, "after the change at " + Point(at) + ": " + NoPath(after, next));
        r.evidence = std::string("no path in ") + ModeName(kind_, start) + " (" + mech::ToString(before.status) +
                     "); after the change at " + Point(at) + " to " + ModeName(kind_, next) + ", a path in aspect " +
                     std::to_string(after.origin_aspect);
        return r;
      }
      default:
        r.claim = "none";
        r.evidence = "no claim to check";
        return r;
    }
  }

 private:
  static CaseCheck Fail(CaseCheck r, const std::string& why) {
    r.holds = false;
    r.evidence = why;
    return r;
  }
  std::string NoPath(const mech::AspectPath& p, const engine::Mode& m) const {
    switch (p.status) {
      case mech::PathStatus::kUnreachableOrigin: return "the origin is not in an aspect of " + ModeName(kind_, m);
      case mech::PathStatus::kUnreachableTarget:
        return "the target " + Point(case_.p_WTarget) + " is not in an aspect of " + ModeName(kind_, m);
      case mech::PathStatus::kDifferentAspect:
        return "origin and target lie in different aspects of " + ModeName(kind_, m) + " (aspects " +
               std::to_string(p.origin_aspect) + " and " + std::to_string(p.target_aspect) + ")";
      case mech::PathStatus::kBlockedByObstacle:
        return "the obstacles cut every path in " + ModeName(kind_, m);
      case mech::PathStatus::kFound: break;
    }
    return "a path exists";
  }

  const MechanismSetup& setup_;
  const StudyCase& case_;
  MechanismKind kind_;
  std::vector<mech::CircleObstacle> obstacles_;
  const mech::WorkspaceMap& map_;
  std::array<std::vector<double>, kModeKeys>& definers_;
};

}  // namespace

LessonChecker::LessonChecker(const Scene& scene) : scene_(scene) {}
LessonChecker::~LessonChecker() = default;

CaseCheck LessonChecker::Check(const StudyCase& c) {
  const MechanismSetup& setup = scene_.Setup(c.mechanism);
  auto& map = maps_[c.mechanism == MechanismKind::kSerial ? 0 : 1];
  if (!map) {
    const auto& l = setup.params.linkage;
    map = std::make_unique<mech::WorkspaceMap>(mech::ComputeMap(l, mech::DefaultBox(l), kCheckGrid, kCheckGrid));
  }
  return Checker(setup, c, *map, definers_[c.mechanism == MechanismKind::kSerial ? 0 : 1]).Run();
}

CaseCheck CheckCase(const Scene& scene, const StudyCase& c) { return LessonChecker(scene).Check(c); }

std::vector<CaseCheck> CheckScene(const Scene& scene) {
  LessonChecker checker(scene);
  std::vector<CaseCheck> out;
  for (const StudyCase& c : scene.cases) out.push_back(checker.Check(c));
  return out;
}

std::string ToString(const CaseCheck& c) {
  return c.mechanism + "/" + c.name + ": " + c.claim + (c.holds ? " holds: " : " FAILS: ") + c.evidence;
}

}  // namespace kinhaptics::scenes
