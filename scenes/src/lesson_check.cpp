// The lesson checker: each study case's claim against the aspect queries and the obstacles.
#include "kinhaptics/scenes/lesson_check.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <thread>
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

// The widest-path (bottleneck) answers of one map, one mode and one set of obstacles, for every pair of cells
// at once: a Kruskal reconstruction tree. Cells are switched on from the highest definer down, each joined
// to its switched-on 4-neighbours of the same aspect; the node made when two groups first join holds that
// cell's definer. The widest path's lowest definer between cells a and b is then the value at their lowest
// common ancestor (the largest d such that the cells of definer >= d join a and b), and its cell is where
// the best path is lowest. Built once per (mechanism, mode, obstacles) of a scene, queried in O(log cells):
// `check` is linear in the cases.
class BottleneckTree {
 public:
  // value[k]: cell k's definer, < 0 when it is not passable; aspect[k]: its aspect (-1 none).
  BottleneckTree(const std::vector<double>& value, const std::vector<int>& aspect, int nx, int ny) : nx_(nx) {
    const int n = nx * ny;
    std::vector<int> order;
    for (int k = 0; k < n; ++k) {
      if (value[static_cast<std::size_t>(k)] >= 0.0 && aspect[static_cast<std::size_t>(k)] >= 0) order.push_back(k);
    }
    std::sort(order.begin(), order.end(),
              [&](int x, int y) { return value[static_cast<std::size_t>(x)] > value[static_cast<std::size_t>(y)]; });
    // Nodes: the cells 0..n-1 (leaves), then one per join.
    parent_.assign(static_cast<std::size_t>(n), -1);
    node_value_.assign(static_cast<std::size_t>(n), 0.0);
    node_cell_.resize(static_cast<std::size_t>(n));
    for (int k = 0; k < n; ++k) {
      node_value_[static_cast<std::size_t>(k)] = value[static_cast<std::size_t>(k)];
      node_cell_[static_cast<std::size_t>(k)] = k;
    }
    std::vector<int> group(static_cast<std::size_t>(n), -1);  // union-find over cells; -1: off
    std::vector<int> top(static_cast<std::size_t>(n), -1);    // a group's root node in the tree
    const auto find = [&](int x) {
      while (group[static_cast<std::size_t>(x)] != x) {
        group[static_cast<std::size_t>(x)] = group[static_cast<std::size_t>(group[static_cast<std::size_t>(x)])];
        x = group[static_cast<std::size_t>(x)];
      }
      return x;
    };
    for (const int k : order) {
      group[static_cast<std::size_t>(k)] = k;
      top[static_cast<std::size_t>(k)] = k;
      const int i = k % nx, j = k / nx;
      const int di[4] = {1, -1, 0, 0}, dj[4] = {0, 0, 1, -1};
      for (int e = 0; e < 4; ++e) {
        const int ii = i + di[e], jj = j + dj[e];
        if (ii < 0 || jj < 0 || ii >= nx || jj >= ny) continue;
        const int kk = jj * nx + ii;
        if (group[static_cast<std::size_t>(kk)] < 0 ||
            aspect[static_cast<std::size_t>(kk)] != aspect[static_cast<std::size_t>(k)]) {
          continue;
        }
        const int ra = find(k), rb = find(kk);
        if (ra == rb) continue;
        const int node = static_cast<int>(parent_.size());
        parent_.push_back(-1);
        node_value_.push_back(value[static_cast<std::size_t>(k)]);
        node_cell_.push_back(k);
        parent_[static_cast<std::size_t>(top[static_cast<std::size_t>(ra)])] = node;
        parent_[static_cast<std::size_t>(top[static_cast<std::size_t>(rb)])] = node;
        group[static_cast<std::size_t>(rb)] = ra;
        top[static_cast<std::size_t>(ra)] = node;
      }
    }
    // Depths and binary lifting for the lowest common ancestor.
    const std::size_t m = parent_.size();
    depth_.assign(m, -1);
    for (std::size_t v = m; v-- > 0;) {  // a parent is made after its children: its index is larger
      depth_[v] = parent_[v] < 0 ? 0 : depth_[static_cast<std::size_t>(parent_[v])] + 1;
    }
    up_.push_back(parent_);
    for (int level = 1; (std::size_t{1} << level) < m; ++level) {
      const std::vector<int>& prev = up_.back();
      std::vector<int> next(m, -1);
      bool any = false;
      for (std::size_t v = 0; v < m; ++v) {
        const int p = prev[v];
        next[v] = p < 0 ? -1 : prev[static_cast<std::size_t>(p)];
        any = any || next[v] >= 0;
      }
      up_.push_back(std::move(next));
      if (!any) break;
    }
  }

  struct Answer {
    double definer = -1;  // -1: no path
    int cell = -1;        // where the best path is lowest
  };
  Answer Widest(int a, int b) const {
    if (a < 0 || b < 0 || node_value_[static_cast<std::size_t>(a)] < 0.0 ||
        node_value_[static_cast<std::size_t>(b)] < 0.0) {
      return {};
    }
    int x = a, y = b;
    if (depth_[static_cast<std::size_t>(x)] < depth_[static_cast<std::size_t>(y)]) std::swap(x, y);
    for (int level = static_cast<int>(up_.size()) - 1; level >= 0; --level) {
      const int p = up_[static_cast<std::size_t>(level)][static_cast<std::size_t>(x)];
      if (p >= 0 && depth_[static_cast<std::size_t>(p)] >= depth_[static_cast<std::size_t>(y)]) x = p;
    }
    if (x != y) {
      for (int level = static_cast<int>(up_.size()) - 1; level >= 0; --level) {
        const int px = up_[static_cast<std::size_t>(level)][static_cast<std::size_t>(x)];
        const int py = up_[static_cast<std::size_t>(level)][static_cast<std::size_t>(y)];
        if (px != py) {
          x = px;
          y = py;
        }
      }
      x = parent_[static_cast<std::size_t>(x)];
      if (x < 0 || x != parent_[static_cast<std::size_t>(y)]) return {};  // different trees: no path
    }
    return {node_value_[static_cast<std::size_t>(x)], node_cell_[static_cast<std::size_t>(x)]};
  }
  int nx() const { return nx_; }

 private:
  int nx_;
  std::vector<int> parent_, depth_, node_cell_;
  std::vector<double> node_value_;
  std::vector<std::vector<int>> up_;
};

// What one scene's checks share: per mechanism its map, per mode its cells' definers, per mode and set of
// obstacles its bottleneck tree.
class CheckCache {
 public:
  explicit CheckCache(const Scene& scene) : scene_(scene) {}

  const mech::WorkspaceMap& Map(MechanismKind k) {
    auto& slot = maps_[mech::Index(k)];
    if (!slot) {
      const auto& p = scene_.Setup(k).params;
      slot = std::make_unique<mech::WorkspaceMap>(
          mech::ComputeMap(p.linkage, mech::DefaultBox(p.linkage), kCheckGrid, kCheckGrid));
    }
    return *slot;
  }

  // The active definer at p in mode m (analytic), nullopt when unreachable there within the stops.
  std::optional<double> Definer(MechanismKind k, const Eigen::Vector2d& p, const engine::Mode& m) const {
    const auto& sp = scene_.Setup(k).params;
    const auto q = mech::SolveInMode(sp.linkage, p, m);
    if (!q) return std::nullopt;
    return mech::ComputeDefiners(sp.linkage, *q).Get(sp.rendering);
  }

  // The same-aspect query: SameAspect's status and aspects, from the components of the free cells of the
  // mode and obstacles (mech::AspectComponents, built once per mode and set of obstacles of a scene).
  mech::AspectPath Query(MechanismKind k, const Eigen::Vector2d& a, const Eigen::Vector2d& b, const engine::Mode& m,
                         const std::vector<mech::CircleObstacle>& obstacles) {
    return Components(k, m, obstacles)->Query(scene_.Setup(k).params.linkage, a, b);
  }

  std::shared_ptr<const mech::AspectComponents> Components(MechanismKind k, const engine::Mode& m,
                                                           const std::vector<mech::CircleObstacle>& obstacles) {
    const std::string key = Key(k, m, obstacles);
    const std::lock_guard<std::mutex> lock(components_mutex_);
    if (auto it = components_.find(key); it != components_.end()) return it->second;
    if (components_.size() >= kMaxTrees) components_.clear();  // bounded memory, as the trees
    auto c = std::make_shared<const mech::AspectComponents>(Map(k), m, obstacles);
    return components_.emplace(key, std::move(c)).first->second;
  }

  // The answer of a path check by its key (Checker::PathProblem), computed by `sample` the first time.
  template <class Sample>
  std::string PathAnswer(const std::string& key, const Sample& sample) {
    {
      const std::lock_guard<std::mutex> lock(paths_mutex_);
      if (auto it = paths_.find(key); it != paths_.end()) return it->second;
    }
    std::string answer = sample();
    const std::lock_guard<std::mutex> lock(paths_mutex_);
    if (paths_.size() >= kMaxPaths) paths_.clear();  // bounded memory
    paths_.emplace(key, answer);
    return answer;
  }

  // Builds what the cases' checks read (maps, definers, trees), so that the checks can then run on several
  // threads: true when every tree the cases need is held at once (at most kMaxTrees of them).
  bool Prepare(const std::vector<const StudyCase*>& cases) {
    std::set<std::string> keys;
    for (const StudyCase* c : cases) {
      Map(c->mechanism);
      if (c->claim != 1 && c->claim != 2) continue;
      std::vector<mech::CircleObstacle> obstacles;
      for (const auto& o : c->obstacles) obstacles.push_back({o.p_WC, o.radius});
      keys.insert(Key(c->mechanism, c->start_mode, obstacles));
      if (keys.size() > kMaxTrees) return false;
      Tree(c->mechanism, c->start_mode, obstacles);
    }
    return true;
  }

  const BottleneckTree& Tree(MechanismKind k, const engine::Mode& m,
                             const std::vector<mech::CircleObstacle>& obstacles) {
    const int mi = mech::ModeIndex(k, m);
    const std::string key = Key(k, m, obstacles);
    auto it = trees_.find(key);
    if (it != trees_.end()) return *it->second;
    if (trees_.size() >= kMaxTrees) trees_.clear();  // bounded memory: a scene of many obstacle sets rebuilds
    const mech::WorkspaceMap& map = Map(k);
    const std::vector<double>& base = BaseDefiners(k, m);
    std::vector<double> value = base;
    const double half_diag = 0.5 * std::hypot(map.dx, map.dy);
    if (!obstacles.empty()) {
      for (int c = 0; c < map.Cells(); ++c) {
        const Eigen::Vector2d p = map.CellCenter(c % map.nx, c / map.nx);
        for (const auto& o : obstacles) {
          if ((p - o.center_W).norm() + half_diag <= o.radius) value[static_cast<std::size_t>(c)] = -1.0;
        }
      }
    }
    auto tree = std::make_unique<BottleneckTree>(value, map.modes[static_cast<std::size_t>(mi)].aspect, map.nx, map.ny);
    return *trees_.emplace(key, std::move(tree)).first->second;
  }

 private:
  static constexpr std::size_t kMaxTrees = 16;
  static constexpr std::size_t kMaxPaths = 1 << 14;

  // Mechanism, mode and obstacles, exactly (hex floats).
  static std::string Key(MechanismKind k, const engine::Mode& m, const std::vector<mech::CircleObstacle>& obstacles) {
    std::string key =
        std::to_string(mech::Index(k)) + ":" + std::to_string(mech::ModeIndex(k, m)) + ":" + std::to_string(m.assembly);
    for (const auto& o : obstacles) {
      char buf[96];
      std::snprintf(buf, sizeof(buf), ";%a,%a,%a", o.center_W.x(), o.center_W.y(), o.radius);
      key += buf;
    }
    return key;
  }

  // Every cell's definer in mode m (-1 where unreachable), computed once per mode and assembly mode.
  const std::vector<double>& BaseDefiners(MechanismKind k, const engine::Mode& m) {
    const int slot = mech::Index(k) * 8 + mech::ModeIndex(k, m) * 2 + (m.assembly > 0 ? 1 : 0);
    std::vector<double>& v = base_[static_cast<std::size_t>(slot)];
    if (v.empty()) {
      const mech::WorkspaceMap& map = Map(k);
      v.assign(static_cast<std::size_t>(map.Cells()), -1.0);
      const auto& aspect = map.modes[static_cast<std::size_t>(mech::ModeIndex(k, m))].aspect;
      for (int c = 0; c < map.Cells(); ++c) {
        if (aspect[static_cast<std::size_t>(c)] < 0) continue;
        if (const auto d = Definer(k, map.CellCenter(c % map.nx, c / map.nx), m)) v[static_cast<std::size_t>(c)] = *d;
      }
    }
    return v;
  }

  const Scene& scene_;
  std::array<std::unique_ptr<mech::WorkspaceMap>, 2> maps_;
  std::array<std::vector<double>, 16> base_;
  std::map<std::string, std::unique_ptr<BottleneckTree>> trees_;
  std::mutex paths_mutex_;
  std::map<std::string, std::string> paths_;
  std::mutex components_mutex_;
  std::map<std::string, std::shared_ptr<const mech::AspectComponents>> components_;
};

// Samples per metre along a scripted path when the claims are checked point by point (as the tests do).
constexpr double kSamplesPerMetre = 4000;
// "close": no chain of cells whose definer stays above f1 - kDefinerMargin joins origin and target (the
// margin errs toward a path, so that a wall the check finds is not an artefact of the grid).
constexpr double kDefinerMargin = 0.05;

class Checker {
 public:
  Checker(CheckCache& cache, const MechanismSetup& setup, const StudyCase& c)
      : cache_(cache), setup_(setup), case_(c), kind_(c.mechanism), map_(cache.Map(c.mechanism)) {
    for (const auto& o : c.obstacles) obstacles_.push_back({o.p_WC, o.radius});
  }

  // The same-aspect query in mode m, the five-bar's aspect held to m's assembly mode.
  mech::AspectPath Query(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const engine::Mode& m) const {
    return cache_.Query(kind_, a, b, m, obstacles_);
  }

  std::optional<double> Definer(const Eigen::Vector2d& p, const engine::Mode& m) const {
    return cache_.Definer(kind_, p, m);
  }

  // The widest path from a to b over the 4-connected cells of one aspect in mode m that are not wholly inside
  // an obstacle: its lowest definer (-1: no path) and where it is lowest.
  struct Widest {
    double definer = -1;
    Eigen::Vector2d p_W = Eigen::Vector2d::Zero();
  };
  Widest WidestPath(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const engine::Mode& m) const {
    const BottleneckTree::Answer w = cache_.Tree(kind_, m, obstacles_).Widest(map_.CellOf(a), map_.CellOf(b));
    Widest out;
    out.definer = w.definer;
    if (w.cell >= 0) out.p_W = map_.CellCenter(w.cell % map_.nx, w.cell / map_.nx);
    return out;
  }

  // The scripted path (origin, waypoints, target) sampled every 1/kSamplesPerMetre: the first sample that
  // leaves the workspace, enters an obstacle, leaves `aspect` (>= 0) or, with f1 > 0, has a definer at or
  // below f1; empty when there is none.
  std::string PathProblem(const engine::Mode& m, int aspect, double f1) const {
    // Cases that repeat a path (a lesson's copies of one case) ask once: the answer depends only on the key.
    std::string key = std::to_string(mech::Index(kind_)) + ":" + std::to_string(mech::ModeIndex(kind_, m)) + ":" +
                      std::to_string(m.assembly) + ":" + std::to_string(aspect);
    char buf[96];
    std::snprintf(buf, sizeof(buf), ":%a", f1);
    key += buf;
    const auto add = [&](const Eigen::Vector2d& p) {
      std::snprintf(buf, sizeof(buf), ";%a,%a", p.x(), p.y());
      key += buf;
    };
    add(case_.p_WOrigin);
    for (const auto& w : case_.waypoints) add(w);
    add(case_.p_WTarget);
    key += "|";
    for (const auto& o : case_.obstacles) {
      add(o.p_WC);
      std::snprintf(buf, sizeof(buf), ",%a", o.radius);
      key += buf;
    }
    return cache_.PathAnswer(key, [&] { return SamplePath(m, aspect, f1); });
  }

  // PathProblem's samples, taken once per key.
  std::string SamplePath(const engine::Mode& m, int aspect, double f1) const {
    std::vector<Eigen::Vector2d> pts{case_.p_WOrigin};
    pts.insert(pts.end(), case_.waypoints.begin(), case_.waypoints.end());
    pts.push_back(case_.p_WTarget);
    const int mi = mech::ModeIndex(kind_, m);
    for (std::size_t k = 0; k + 1 < pts.size(); ++k) {
      const int n = std::max(2, static_cast<int>(std::min(1e7, (pts[k + 1] - pts[k]).norm() * kSamplesPerMetre)));
      for (int i = 0; i <= n; ++i) {
        const Eigen::Vector2d p = pts[k] + (pts[k + 1] - pts[k]) * (static_cast<double>(i) / n);
        const auto d = Definer(p, m);
        if (!d) return "the scripted path leaves the workspace at " + Point(p);
        for (const auto& o : case_.obstacles) {
          if ((p - o.p_WC).norm() <= o.radius) return "the scripted path enters an obstacle at " + Point(p);
        }
        if (f1 > 0 && !(*d > f1)) {
          return "the scripted path meets friction: its definer is " + Fmt("%.3f", *d) + " <= f1 = " + Fmt("%.3g", f1) +
                 " at " + Point(p);
        }
        const int cell = map_.CellOf(p);
        const int a = cell >= 0 ? map_.modes[static_cast<std::size_t>(mi)].aspect[static_cast<std::size_t>(cell)] : -1;
        if (aspect >= 0 && a >= 0 && a != aspect)
          return "the scripted path leaves aspect " + std::to_string(aspect) + " at " + Point(p);
      }
    }
    return {};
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
        // As the tests prove it: the scripted path itself stays in the aspect with the definer above f1.
        if (auto why = PathProblem(start, p.origin_aspect, f1); !why.empty()) return Fail(r, why);
        const Widest w = WidestPath(case_.p_WOrigin, case_.p_WTarget, start);
        // Never both smooth and close: a path the map cannot follow above f1 - margin is not smooth either.
        if (!(w.definer > f1 - kDefinerMargin)) {
          return Fail(r, "no chain of map cells stays above f1 - " + Fmt("%.2g", kDefinerMargin) + " = " +
                             Fmt("%.3g", f1 - kDefinerMargin) + ": the best is lowest at " + Fmt("%.3f", w.definer) +
                             " near " + Point(w.p_W));
        }
        r.evidence = "origin and target in aspect " + std::to_string(p.origin_aspect) + " of " +
                     mech::ModeText(kind_, start) +
                     "; the scripted path keeps the definer above f1 = " + Fmt("%.3g", f1) +
                     " (the best path's lowest definer " + Fmt("%.3f", w.definer) + ")";
        return r;
      }
      case 2: {
        r.claim = "close";
        const auto p = Query(case_.p_WOrigin, case_.p_WTarget, start);
        if (p.status != mech::PathStatus::kFound) return Fail(r, NoPath(p, start));
        for (const auto& [what, at] : {std::pair<const char*, Eigen::Vector2d>{"origin", case_.p_WOrigin},
                                       std::pair<const char*, Eigen::Vector2d>{"target", case_.p_WTarget}}) {
          const auto d = Definer(at, start);
          if (!d || !(*d > f1)) {
            return Fail(r, std::string("the ") + what + " " + Point(at) + " is in the friction zone (definer " +
                               (d ? Fmt("%.3f", *d) : std::string("none")) + " <= f1 = " + Fmt("%.3g", f1) + ")");
          }
        }
        if (auto why = PathProblem(start, -1, 0.0); !why.empty()) return Fail(r, why);
        const Widest w = WidestPath(case_.p_WOrigin, case_.p_WTarget, start);
        if (!(w.definer > 0.0))
          return Fail(r, "no chain of map cells joins origin and target (" + mech::ModeText(kind_, start) + ")");
        if (w.definer > f1 - kDefinerMargin) {
          return Fail(r, "a path avoids the friction zone: its lowest definer " + Fmt("%.3f", w.definer) +
                             " is above f1 - " + Fmt("%.2g", kDefinerMargin) + " = " +
                             Fmt("%.3g", f1 - kDefinerMargin) + " (" + mech::ModeText(kind_, start) + ")");
        }
        r.evidence = "origin and target in aspect " + std::to_string(p.origin_aspect) + " of " +
                     mech::ModeText(kind_, start) + "; every path's lowest definer is at most " +
                     Fmt("%.3f", w.definer) + " <= f1 - " + Fmt("%.2g", kDefinerMargin) + " = " +
                     Fmt("%.3g", f1 - kDefinerMargin) + " (the best path is lowest near " + Point(w.p_W) + ")";
        return r;
      }
      case 3: {
        r.claim = "mode_change";
        if (!case_.mode_change) return Fail(r, "the case names no mode_change");
        const auto before = Query(case_.p_WOrigin, case_.p_WTarget, start);
        if (before.status == mech::PathStatus::kFound) {
          return Fail(r, "a path joins origin and target in the start mode " + mech::ModeText(kind_, start) +
                             " (aspect " + std::to_string(before.origin_aspect) + "): no change is needed");
        }
        const int k = case_.mode_change->after_waypoint;
        const Eigen::Vector2d at = k == 0 ? case_.p_WOrigin : case_.waypoints[static_cast<std::size_t>(k - 1)];
        if (k > 0) {
          const auto to_change = Query(case_.p_WOrigin, at, start);
          if (to_change.status != mech::PathStatus::kFound) {
            return Fail(r, "the change point " + Point(at) +
                               " cannot be reached in the start mode: " + NoPath(to_change, start));
          }
        }
        const engine::Mode& next = case_.mode_change->mode;
        const auto after = Query(at, case_.p_WTarget, next);
        if (after.status != mech::PathStatus::kFound)
          return Fail(r, "after the change at " + Point(at) + ": " + NoPath(after, next));
        r.evidence = std::string("no path in ") + mech::ModeText(kind_, start) + " (" + mech::ToString(before.status) +
                     "); after the change at " + Point(at) + " to " + mech::ModeText(kind_, next) +
                     ", a path in aspect " + std::to_string(after.origin_aspect);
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
      case mech::PathStatus::kUnreachableOrigin:
        return "the origin is not in an aspect of " + mech::ModeText(kind_, m);
      case mech::PathStatus::kUnreachableTarget:
        return "the target " + Point(case_.p_WTarget) + " is not in an aspect of " + mech::ModeText(kind_, m);
      case mech::PathStatus::kDifferentAspect:
        return "origin and target lie in different aspects of " + mech::ModeText(kind_, m) + " (aspects " +
               std::to_string(p.origin_aspect) + " and " + std::to_string(p.target_aspect) + ")";
      case mech::PathStatus::kBlockedByObstacle:
        return "the obstacles cut every path in " + mech::ModeText(kind_, m);
      case mech::PathStatus::kFound:
        break;
    }
    return "a path exists";
  }

  CheckCache& cache_;
  const MechanismSetup& setup_;
  const StudyCase& case_;
  MechanismKind kind_;
  const mech::WorkspaceMap& map_;
  std::vector<mech::CircleObstacle> obstacles_;
};

}  // namespace

struct LessonChecker::Impl {
  explicit Impl(const Scene& s) : scene(s), cache(s) {}
  const Scene& scene;
  CheckCache cache;
};

LessonChecker::LessonChecker(const Scene& scene) : impl_(std::make_unique<Impl>(scene)) {}
LessonChecker::~LessonChecker() = default;

CaseCheck LessonChecker::Check(const StudyCase& c) {
  return Checker(impl_->cache, impl_->scene.Setup(c.mechanism), c).Run();
}

CaseCheck CheckCase(const Scene& scene, const StudyCase& c) {
  CheckCache cache(scene);
  return Checker(cache, scene.Setup(c.mechanism), c).Run();
}

std::vector<CaseCheck> CheckCases(const Scene& scene, const std::vector<const StudyCase*>& cases) {
  CheckCache cache(scene);
  std::vector<CaseCheck> out(cases.size());
  const auto check = [&](std::size_t from, std::size_t to) {
    for (std::size_t i = from; i < to; ++i) out[i] = Checker(cache, scene.Setup(cases[i]->mechanism), *cases[i]).Run();
  };
  // Many cases: the shared parts built first, then the cases on two threads (the cases' own searches are
  // independent; only the cache of aspect components is shared, under its lock).
  if (cases.size() >= 64 && cache.Prepare(cases)) {
    const std::size_t half = cases.size() / 2;
    std::thread other(check, half, cases.size());
    check(0, half);
    other.join();
  } else {
    check(0, cases.size());
  }
  return out;
}

std::vector<CaseCheck> CheckScene(const Scene& scene) {
  std::vector<const StudyCase*> cases;
  for (const StudyCase& c : scene.cases) cases.push_back(&c);
  return CheckCases(scene, cases);
}

std::string ToString(const CaseCheck& c) {
  return c.mechanism + "/" + c.name + ": " + c.claim + (c.holds ? " holds: " : " FAILS: ") + c.evidence;
}

}  // namespace kinhaptics::scenes
