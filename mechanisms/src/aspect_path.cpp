#include "kinhaptics/mechanisms/aspect_path.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <queue>

namespace kinhaptics::mechanisms {
namespace {

// A* step cost multiplier for cells next to the aspect's border: the raw path keeps a cell away from the
// singular curves where it can, so that straight segments between cell centres stay inside the aspect.
constexpr double kBorderCost = 4.0;

using IndexFn = std::function<PointIndex(const Eigen::Vector2d&)>;

double SegmentPointDistance(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
  const Eigen::Vector2d ab = b - a;
  const double l2 = ab.squaredNorm();
  const double t = l2 > 0.0 ? std::clamp((c - a).dot(ab) / l2, 0.0, 1.0) : 0.0;
  return (a + t * ab - c).norm();
}

bool InsideObstacle(const Eigen::Vector2d& p, std::span<const CircleObstacle> obstacles, double inflate) {
  for (const auto& o : obstacles) {
    if ((p - o.center_W).norm() <= o.radius + inflate) return true;
  }
  return false;
}

// The labelled cell a point starts from: its own cell, or the nearest labelled 8-neighbour of the same
// assembly mode when the point is valid but its cell centre is not (the map's resolution). -1: unreachable.
int StartCell(const WorkspaceMap& map, int mode, const PointIndex& pi, const Eigen::Vector2d& p, int* aspect) {
  const std::vector<int>& label = map.modes[mode].aspect;
  const int c = map.CellOf(p);
  if (c < 0 || !(pi.index > 0.0)) return -1;
  if (label[c] >= 0 && map.aspects[label[c]].assembly_mode == pi.assembly_mode) {
    *aspect = label[c];
    return c;
  }
  const int ci = c % map.nx, cj = c / map.nx;
  int best = -1;
  double best_d = std::numeric_limits<double>::infinity();
  for (int dj = -1; dj <= 1; ++dj) {
    for (int di = -1; di <= 1; ++di) {
      const int i = ci + di, j = cj + dj;
      if (i < 0 || j < 0 || i >= map.nx || j >= map.ny) continue;
      const int n = j * map.nx + i;
      if (label[n] < 0 || map.aspects[label[n]].assembly_mode != pi.assembly_mode) continue;
      const double d = (map.CellCenter(i, j) - p).norm();
      if (d < best_d) {
        best_d = d;
        best = n;
      }
    }
  }
  if (best >= 0) *aspect = label[best];
  return best;
}

class PathSearch {
 public:
  PathSearch(const WorkspaceMap& map, int mode, std::span<const CircleObstacle> obstacles, IndexFn index_at)
      : map_(map), mode_(mode), obstacles_(obstacles), index_at_(std::move(index_at)) {
    h_ = std::min(map.dx, map.dy);
    inflate_ = 0.5 * std::hypot(map.dx, map.dy);
  }

  AspectPath Run(const Eigen::Vector2d& origin, const Eigen::Vector2d& target) {
    AspectPath out;
    const int c0 = StartCell(origin, &out.origin_aspect);
    if (c0 < 0) {
      out.status = PathStatus::kUnreachableOrigin;
      return out;
    }
    const int c1 = StartCell(target, &out.target_aspect);
    if (c1 < 0) {
      out.status = PathStatus::kUnreachableTarget;
      return out;
    }
    if (out.origin_aspect != out.target_aspect) {
      out.status = PathStatus::kDifferentAspect;
      return out;
    }
    aspect_ = out.origin_aspect;
    assembly_ = map_.aspects[aspect_].assembly_mode;
    if (InsideObstacle(origin, obstacles_, 0.0) || InsideObstacle(target, obstacles_, 0.0)) {
      out.status = PathStatus::kBlockedByObstacle;
      return out;
    }
    std::vector<int> cells;
    if (!AStar(c0, c1, &cells)) {
      out.status = PathStatus::kBlockedByObstacle;
      return out;
    }
    std::vector<Eigen::Vector2d> raw;
    raw.push_back(origin);
    for (int c : cells) raw.push_back(Center(c));
    raw.push_back(target);
    out.points_W = Shortcut(raw);
    out.status = PathStatus::kFound;
    out.min_index = std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k + 1 < out.points_W.size(); ++k) {
      out.length += (out.points_W[k + 1] - out.points_W[k]).norm();
      out.min_index = std::min(out.min_index, SegmentMinIndex(out.points_W[k], out.points_W[k + 1]));
    }
    if (out.points_W.size() == 1) out.min_index = index_at_(origin).index;
    return out;
  }

 private:
  Eigen::Vector2d Center(int c) const { return map_.CellCenter(c % map_.nx, c / map_.nx); }
  int Label(int c) const { return map_.modes[mode_].aspect[c]; }

  int StartCell(const Eigen::Vector2d& p, int* aspect) const {
    return mechanisms::StartCell(map_, mode_, index_at_(p), p, aspect);
  }

  bool Free(int c) const { return Label(c) == aspect_ && !InsideObstacle(Center(c), obstacles_, inflate_); }

  bool Border(int c) const {
    const int ci = c % map_.nx, cj = c / map_.nx;
    for (int dj = -1; dj <= 1; ++dj) {
      for (int di = -1; di <= 1; ++di) {
        const int i = ci + di, j = cj + dj;
        if (i < 0 || j < 0 || i >= map_.nx || j >= map_.ny) return true;
        if (Label(j * map_.nx + i) != aspect_) return true;
      }
    }
    return false;
  }

  // 8-connected A* over free cells; a diagonal step needs both orthogonal neighbours free (no corner cutting).
  bool AStar(int start, int goal, std::vector<int>* cells) const {
    const int n = map_.Cells();
    std::vector<double> g(n, std::numeric_limits<double>::infinity());
    std::vector<int> from(n, -1);
    std::vector<std::uint8_t> state(n, 0);  // 0 unknown, 1 free, 2 blocked (lazy)
    auto free = [&](int c) {
      if (state[c] == 0) state[c] = Free(c) ? 1 : 2;
      return state[c] == 1;
    };
    // The start and goal cells belong to the query even when their centre is near an obstacle's inflation.
    state[start] = Label(start) == aspect_ ? 1 : 2;
    state[goal] = Label(goal) == aspect_ ? 1 : 2;
    const Eigen::Vector2d pg = Center(goal);
    using Item = std::pair<double, int>;
    std::priority_queue<Item, std::vector<Item>, std::greater<>> open;
    g[start] = 0;
    open.push({(Center(start) - pg).norm(), start});
    while (!open.empty()) {
      const auto [f, c] = open.top();
      open.pop();
      if (c == goal) break;
      const double gc = g[c];
      if (f - (Center(c) - pg).norm() > gc + 1e-15) continue;  // stale entry
      const int ci = c % map_.nx, cj = c / map_.nx;
      for (int dj = -1; dj <= 1; ++dj) {
        for (int di = -1; di <= 1; ++di) {
          if (di == 0 && dj == 0) continue;
          const int i = ci + di, j = cj + dj;
          if (i < 0 || j < 0 || i >= map_.nx || j >= map_.ny) continue;
          const int nb = j * map_.nx + i;
          if (!free(nb)) continue;
          if (di != 0 && dj != 0 && !(free(cj * map_.nx + i) && free(j * map_.nx + ci))) continue;
          const double step = std::hypot(di * map_.dx, dj * map_.dy) * (Border(nb) ? kBorderCost : 1.0);
          if (gc + step < g[nb]) {
            g[nb] = gc + step;
            from[nb] = c;
            open.push({g[nb] + (Center(nb) - pg).norm(), nb});
          }
        }
      }
    }
    if (!std::isfinite(g[goal])) return false;
    cells->clear();
    for (int c = goal; c >= 0; c = from[c]) cells->push_back(c);
    std::reverse(cells->begin(), cells->end());
    return true;
  }

  bool PointOk(const Eigen::Vector2d& p) const {
    const PointIndex pi = index_at_(p);
    return pi.index > 0.0 && pi.assembly_mode == assembly_;
  }

  // Cheap grid test of a candidate shortcut: its samples lie in free cells (the endpoints' own cells excepted).
  bool GridOk(const Eigen::Vector2d& a, const Eigen::Vector2d& b) const {
    const int ca = map_.CellOf(a), cb = map_.CellOf(b);
    const int steps = static_cast<int>(std::ceil((b - a).norm() / (kPathSampleFraction * h_))) + 1;
    for (int s = 1; s < steps; ++s) {
      const Eigen::Vector2d p = a + (b - a) * (static_cast<double>(s) / steps);
      const int c = map_.CellOf(p);
      if (c == ca || c == cb) continue;
      if (c < 0 || Label(c) != aspect_) return false;
    }
    return true;
  }

  // Analytic test: the samples keep index > 0 and the aspect's modes, and the segment misses every obstacle.
  bool SegmentOk(const Eigen::Vector2d& a, const Eigen::Vector2d& b) const {
    for (const auto& o : obstacles_) {
      if (SegmentPointDistance(a, b, o.center_W) <= o.radius) return false;
    }
    return SegmentMinIndex(a, b) > 0.0;
  }

  double SegmentMinIndex(const Eigen::Vector2d& a, const Eigen::Vector2d& b) const {
    const int steps = static_cast<int>(std::ceil((b - a).norm() / (kPathSampleFraction * h_))) + 1;
    double m = std::numeric_limits<double>::infinity();
    for (int s = 0; s <= steps; ++s) {
      const Eigen::Vector2d p = a + (b - a) * (static_cast<double>(s) / steps);
      const PointIndex pi = index_at_(p);
      m = std::min(m, pi.assembly_mode == assembly_ ? pi.index : 0.0);
    }
    return m;
  }

  // Greedy shortcutting: from vertex i, extend to the farthest j whose segment passes the grid test, then
  // back off until it passes the analytic test (a raw step between neighbours is kept as it is).
  std::vector<Eigen::Vector2d> Shortcut(const std::vector<Eigen::Vector2d>& v) const {
    std::vector<Eigen::Vector2d> out{v.front()};
    const int n = static_cast<int>(v.size()) - 1;
    int i = 0;
    while (i < n) {
      int j = i + 1;
      while (j + 1 <= n && GridOk(v[i], v[j + 1])) ++j;
      while (j > i + 1 && !SegmentOk(v[i], v[j])) --j;
      out.push_back(v[j]);
      i = j;
    }
    return out;
  }

  const WorkspaceMap& map_;
  int mode_;
  std::span<const CircleObstacle> obstacles_;
  IndexFn index_at_;
  double h_ = 0, inflate_ = 0;
  int aspect_ = -1, assembly_ = 1;
};

}  // namespace

AspectComponents::AspectComponents(const WorkspaceMap& map, int mode, std::span<const CircleObstacle> obstacles)
    : map_(map), mode_(mode), obstacles_(obstacles.begin(), obstacles.end()) {
  const std::vector<int>& label = map.modes[mode].aspect;
  const int n = map.Cells();
  const double inflate = 0.5 * std::hypot(map.dx, map.dy);
  std::vector<std::uint8_t> free(static_cast<std::size_t>(n), 0);
  for (int c = 0; c < n; ++c) {
    free[c] = label[c] >= 0 && !InsideObstacle(map.CellCenter(c % map.nx, c / map.nx), obstacles_, inflate) ? 1 : 0;
  }
  // Flood fill: a move of SameAspect's A* joins two free cells of one aspect (a diagonal one only when both
  // orthogonal neighbours are free too; they then are of the same aspect).
  component_.assign(static_cast<std::size_t>(n), -1);
  std::vector<int> stack;
  int next = 0;
  for (int c0 = 0; c0 < n; ++c0) {
    if (!free[c0] || component_[c0] >= 0) continue;
    component_[c0] = next;
    stack.push_back(c0);
    while (!stack.empty()) {
      const int c = stack.back();
      stack.pop_back();
      const int ci = c % map.nx, cj = c / map.nx;
      for (int dj = -1; dj <= 1; ++dj) {
        for (int di = -1; di <= 1; ++di) {
          if (di == 0 && dj == 0) continue;
          const int i = ci + di, j = cj + dj;
          if (i < 0 || j < 0 || i >= map.nx || j >= map.ny) continue;
          const int nb = j * map.nx + i;
          if (!free[nb] || label[nb] != label[c] || component_[nb] >= 0) continue;
          if (di != 0 && dj != 0) {
            const int o1 = cj * map.nx + i, o2 = j * map.nx + ci;
            if (!free[o1] || label[o1] != label[c] || !free[o2] || label[o2] != label[c]) continue;
          }
          component_[nb] = next;
          stack.push_back(nb);
        }
      }
    }
    ++next;
  }
}

// In the query's graph: a free cell of the aspect, or the start or goal cell (the A* takes them as free).
bool AspectComponents::InV(int c, int s, int t) const {
  return c == s || c == t || (component_[c] >= 0 && map_.modes[mode_].aspect[c] == map_.modes[mode_].aspect[s]);
}

// A* may step from `from` to its 8-neighbour `to` (both in the graph; a diagonal needs both orthogonals in it).
bool AspectComponents::Step(int from, int to, int s, int t) const {
  if (!InV(to, s, t)) return false;
  const int fi = from % map_.nx, fj = from / map_.nx, ti = to % map_.nx, tj = to / map_.nx;
  if (fi != ti && fj != tj) return InV(fj * map_.nx + ti, s, t) && InV(tj * map_.nx + fi, s, t);
  return true;
}

template <class IndexAt>
AspectPath AspectComponents::Run(const IndexAt& index_at, const Eigen::Vector2d& origin,
                                 const Eigen::Vector2d& target) const {
  // SameAspect's order of answers (PathSearch::Run).
  AspectPath out;
  const int s = StartCell(map_, mode_, index_at(origin), origin, &out.origin_aspect);
  if (s < 0) {
    out.status = PathStatus::kUnreachableOrigin;
    return out;
  }
  const int t = StartCell(map_, mode_, index_at(target), target, &out.target_aspect);
  if (t < 0) {
    out.status = PathStatus::kUnreachableTarget;
    return out;
  }
  if (out.origin_aspect != out.target_aspect) {
    out.status = PathStatus::kDifferentAspect;
    return out;
  }
  if (InsideObstacle(origin, obstacles_, 0.0) || InsideObstacle(target, obstacles_, 0.0)) {
    out.status = PathStatus::kBlockedByObstacle;
    return out;
  }
  // The graph of the A*: the free cells of the aspect (their components; all of them are of this aspect
  // next to s and t, which are) plus s and t. A move supported by s or t (a diagonal beside them) joins two
  // cells that each join s or t directly, so s and t connect exactly when they are one cell, or neighbours,
  // or each reaches a common component in one move.
  out.status = PathStatus::kBlockedByObstacle;
  if (s == t) {
    out.status = PathStatus::kFound;
    return out;
  }
  const std::vector<int>& label = map_.modes[mode_].aspect;
  const auto reached = [&](int c, int* comps, int* count) {  // the components c reaches in one move
    *count = 0;
    const int ci = c % map_.nx, cj = c / map_.nx;
    for (int dj = -1; dj <= 1; ++dj) {
      for (int di = -1; di <= 1; ++di) {
        const int i = ci + di, j = cj + dj;
        if ((di == 0 && dj == 0) || i < 0 || j < 0 || i >= map_.nx || j >= map_.ny) continue;
        const int nb = j * map_.nx + i;
        if (component_[nb] < 0 || label[nb] != out.origin_aspect || !Step(c, nb, s, t)) continue;
        comps[(*count)++] = component_[nb];
      }
    }
    if (component_[c] >= 0) comps[(*count)++] = component_[c];
  };
  const int si = s % map_.nx, sj = s / map_.nx, ti = t % map_.nx, tj = t / map_.nx;
  if (std::abs(si - ti) <= 1 && std::abs(sj - tj) <= 1 && Step(s, t, s, t)) {
    out.status = PathStatus::kFound;
    return out;
  }
  int from_s[9], from_t[9], ns = 0, nt = 0;
  reached(s, from_s, &ns);
  reached(t, from_t, &nt);
  for (int a = 0; a < ns; ++a) {
    for (int b = 0; b < nt; ++b) {
      if (from_s[a] == from_t[b]) {
        out.status = PathStatus::kFound;
        return out;
      }
    }
  }
  return out;
}

AspectPath AspectComponents::Query(const SerialArm& arm, const Eigen::Vector2d& origin_W,
                                   const Eigen::Vector2d& target_W) const {
  assert(map_.mechanism == MechanismKind::kSerial);
  return Run([&](const Eigen::Vector2d& p) { return AnalyticIndex(arm, p, mode_); }, origin_W, target_W);
}

AspectPath AspectComponents::Query(const FiveBar& fb, const Eigen::Vector2d& origin_W,
                                   const Eigen::Vector2d& target_W) const {
  assert(map_.mechanism == MechanismKind::kFiveBar);
  return Run([&](const Eigen::Vector2d& p) { return AnalyticIndex(fb, p, mode_); }, origin_W, target_W);
}

const char* ToString(PathStatus status) {
  switch (status) {
    case PathStatus::kFound:
      return "found";
    case PathStatus::kUnreachableOrigin:
      return "unreachable_origin";
    case PathStatus::kUnreachableTarget:
      return "unreachable_target";
    case PathStatus::kDifferentAspect:
      return "different_aspect";
    case PathStatus::kBlockedByObstacle:
      return "blocked_by_obstacle";
  }
  return "found";
}

PointIndex AnalyticIndex(const SerialArm& arm, const Eigen::Vector2d& p_W, int mode) {
  const auto q = SolveInverse(arm, p_W, mode == 0 ? 1 : -1);
  if (!q || !WithinLimits(arm, *q)) return {};
  return {SingularityIndex(*q), 1};
}

PointIndex AnalyticIndex(const FiveBar& fb, const Eigen::Vector2d& p_W, int mode) {
  const WorkingMode wm = kWorkingModes[mode];
  const auto c = SolveInverse(fb, p_W, wm);
  if (!c || !WithinLimits(fb, *c) || !(GetWorkingMode(*c) == wm)) return {};
  return {IndexA(*c) * IndexB(*c), AssemblyMode(*c)};
}

AspectPath SameAspect(const SerialArm& arm, const WorkspaceMap& map, const Eigen::Vector2d& origin_W,
                      const Eigen::Vector2d& target_W, int mode, std::span<const CircleObstacle> obstacles) {
  assert(map.mechanism == MechanismKind::kSerial && mode >= 0 && mode < 2);
  PathSearch search(map, mode, obstacles,
                    [&arm, mode](const Eigen::Vector2d& p) { return AnalyticIndex(arm, p, mode); });
  return search.Run(origin_W, target_W);
}

AspectPath SameAspect(const FiveBar& fb, const WorkspaceMap& map, const Eigen::Vector2d& origin_W,
                      const Eigen::Vector2d& target_W, int mode, std::span<const CircleObstacle> obstacles) {
  assert(map.mechanism == MechanismKind::kFiveBar && mode >= 0 && mode < 4);
  PathSearch search(map, mode, obstacles, [&fb, mode](const Eigen::Vector2d& p) { return AnalyticIndex(fb, p, mode); });
  return search.Run(origin_W, target_W);
}

namespace {

// A found path whose aspect has another assembly mode than `assembly` (five-bar; 0: any) is in another aspect.
AspectPath WithAssembly(AspectPath path, const WorkspaceMap& map, int assembly) {
  if (path.status == PathStatus::kFound && assembly != 0 && map.mechanism == MechanismKind::kFiveBar &&
      map.aspects[static_cast<std::size_t>(path.origin_aspect)].assembly_mode != assembly) {
    path.status = PathStatus::kDifferentAspect;
  }
  return path;
}

}  // namespace

AspectPath SameAspect(const Linkage& l, const WorkspaceMap& map, const Eigen::Vector2d& origin_W,
                      const Eigen::Vector2d& target_W, const Mode& mode, std::span<const CircleObstacle> obstacles) {
  const int index = ModeIndex(Kind(l), mode);
  return WithAssembly(
      std::visit([&](const auto& m) { return SameAspect(m, map, origin_W, target_W, index, obstacles); }, l), map,
      mode.assembly);
}

AspectComponents::AspectComponents(const WorkspaceMap& map, const Mode& mode, std::span<const CircleObstacle> obstacles)
    : AspectComponents(map, ModeIndex(map.mechanism, mode), obstacles) {
  assembly_ = mode.assembly;
}

AspectPath AspectComponents::Query(const Linkage& l, const Eigen::Vector2d& origin_W,
                                   const Eigen::Vector2d& target_W) const {
  return WithAssembly(std::visit([&](const auto& m) { return Query(m, origin_W, target_W); }, l), map_, assembly_);
}

}  // namespace kinhaptics::mechanisms
