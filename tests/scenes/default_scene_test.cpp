// Tests scenes/default.toml (compiled in by default_scene.cpp.in) and the lesson files in scenes/: they load,
// and each study case has the property it claims (paper 4.3), proved with the mechanisms/ aspect queries.
#include <gtest/gtest.h>

#include <queue>

#include "kinhaptics/mechanisms/aspect_path.h"
#include "kinhaptics/mechanisms/friction.h"
#include "kinhaptics/mechanisms/workspace_map.h"
#include "kinhaptics/scenes/scene.h"
#include "test_util.h"

namespace kinhaptics::scenes {
namespace {

namespace mech = kinhaptics::mechanisms;
using engine::MechanismKind;

// Grid of the workspace maps [cells per side]: about 2 mm cells for the default geometries.
constexpr int kGrid = 360;
// The "close" proof treats a cell as passable when its definer is above f1 - kDefinerMargin and blocked by
// an obstacle only when its whole cell lies inside: both err toward passable, so a wall the proof finds is
// not an artefact of the grid.
constexpr double kDefinerMargin = 0.05;
// Samples per metre along a scripted path when checking it point by point.
constexpr double kSamplesPerMetre = 4000;

Scene LoadOrFail(const std::string& path) {
  SceneResult r = LoadScene(path);
  if (auto* e = std::get_if<ParseError>(&r)) {
    ADD_FAILURE() << e->ToString();
    return {};
  }
  return std::get<Scene>(std::move(r));
}

std::vector<mech::CircleObstacle> Obstacles(const StudyCase& c) {
  std::vector<mech::CircleObstacle> out;
  for (const auto& o : c.obstacles) out.push_back({o.p_WC, o.radius});
  return out;
}

struct CaseMaps {
  mech::WorkspaceMap map;
  const MechanismSetup* setup = nullptr;
  MechanismKind kind = MechanismKind::kSerial;

  mech::AspectPath Query(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const engine::Mode& m,
                         const std::vector<mech::CircleObstacle>& obs) const {
    const int mode = ModeIndex(kind, m);
    mech::AspectPath p =
        kind == MechanismKind::kSerial
            ? mech::SameAspect(std::get<kinhaptics::mechanisms::SerialArm>(setup->params.linkage), map, a, b, mode, obs)
            : mech::SameAspect(std::get<kinhaptics::mechanisms::FiveBar>(setup->params.linkage), map, a, b, mode, obs);
    // A five-bar aspect belongs to one assembly mode: it must be the mode's.
    if (p.status == mech::PathStatus::kFound && kind == MechanismKind::kFiveBar &&
        map.aspects[p.origin_aspect].assembly_mode != m.assembly) {
      p.status = mech::PathStatus::kDifferentAspect;
    }
    return p;
  }
  // The active definer at p in mode m (analytic), or nullopt when unreachable there within the limits.
  std::optional<double> Definer(const Eigen::Vector2d& p, const engine::Mode& m) const {
    const auto& sp = setup->params;
    if (kind == MechanismKind::kSerial) {
      auto q = mech::SolveInverse(std::get<kinhaptics::mechanisms::SerialArm>(sp.linkage), p, m.posture);
      if (!q || !mech::WithinLimits(std::get<kinhaptics::mechanisms::SerialArm>(sp.linkage), *q)) return std::nullopt;
      return mech::ComputeDefiners(std::get<kinhaptics::mechanisms::SerialArm>(sp.linkage), *q).Get(sp.rendering);
    }
    auto c = mech::SolveInverse(std::get<kinhaptics::mechanisms::FiveBar>(sp.linkage), p, m.working);
    if (!c || !mech::WithinLimits(std::get<kinhaptics::mechanisms::FiveBar>(sp.linkage), *c) ||
        mech::AssemblyMode(*c) != m.assembly)
      return std::nullopt;
    return mech::ComputeDefiners(std::get<kinhaptics::mechanisms::FiveBar>(sp.linkage), *c).Get(sp.rendering);
  }
};

CaseMaps MapsFor(const Scene& s, MechanismKind k) {
  CaseMaps m;
  m.kind = k;
  m.setup = &s.Setup(k);
  if (k == MechanismKind::kSerial) {
    const auto& arm = std::get<kinhaptics::mechanisms::SerialArm>(m.setup->params.linkage);
    m.map = mech::ComputeMap(arm, mech::DefaultBox(arm), kGrid, kGrid);
  } else {
    const auto& fb = std::get<kinhaptics::mechanisms::FiveBar>(m.setup->params.linkage);
    m.map = mech::ComputeMap(fb, mech::DefaultBox(fb), kGrid, kGrid);
  }
  return m;
}

// Cells of the aspect `aspect` of mode whose definer is above threshold and that are not wholly inside an
// obstacle: is there a 4-connected chain of them from a to b?
bool ConnectedAboveThreshold(const CaseMaps& m, const StudyCase& c, const engine::Mode& mode, int aspect,
                             double threshold) {
  const mech::WorkspaceMap& map = m.map;
  const int mi = ModeIndex(m.kind, mode);
  const double half_diag = 0.5 * std::hypot(map.dx, map.dy);
  auto passable = [&](int i, int j) {
    const int k = j * map.nx + i;
    if (map.modes[mi].aspect[k] != aspect) return false;
    const Eigen::Vector2d p = map.CellCenter(i, j);
    for (const auto& o : c.obstacles) {
      if ((p - o.p_WC).norm() + half_diag <= o.radius) return false;
    }
    const auto d = m.Definer(p, mode);
    return d.has_value() && *d > threshold;
  };
  const int a = map.CellOf(c.p_WOrigin), b = map.CellOf(c.p_WTarget);
  std::vector<char> seen(map.Cells(), 0);
  std::queue<int> todo;
  todo.push(a);
  seen[a] = 1;
  while (!todo.empty()) {
    const int k = todo.front();
    todo.pop();
    if (k == b) return true;
    const int i = k % map.nx, j = k / map.nx;
    const int di[4] = {1, -1, 0, 0}, dj[4] = {0, 0, 1, -1};
    for (int n = 0; n < 4; ++n) {
      const int ii = i + di[n], jj = j + dj[n];
      if (ii < 0 || jj < 0 || ii >= map.nx || jj >= map.ny) continue;
      const int kk = jj * map.nx + ii;
      if (seen[kk]) continue;
      seen[kk] = 1;
      if (passable(ii, jj)) todo.push(kk);
    }
  }
  return false;
}

// The scripted path of a case (origin, waypoints, target), sampled; mode switched where the case says.
struct PathSample {
  Eigen::Vector2d p;
  engine::Mode mode;
};
std::vector<PathSample> SamplePath(const StudyCase& c, bool with_mode_change) {
  std::vector<Eigen::Vector2d> pts{c.p_WOrigin};
  pts.insert(pts.end(), c.waypoints.begin(), c.waypoints.end());
  pts.push_back(c.p_WTarget);
  std::vector<PathSample> out;
  engine::Mode mode = c.start_mode;
  for (std::size_t k = 0; k + 1 < pts.size(); ++k) {
    if (with_mode_change && c.mode_change && c.mode_change->after_waypoint == static_cast<int>(k)) {
      mode = c.mode_change->mode;
    }
    const int n = std::max(2, static_cast<int>((pts[k + 1] - pts[k]).norm() * kSamplesPerMetre));
    for (int i = 0; i <= n; ++i) out.push_back({pts[k] + (pts[k + 1] - pts[k]) * (static_cast<double>(i) / n), mode});
  }
  return out;
}

TEST(DefaultSceneTest, EveryShippedSceneLoadsAndValidates) {
  const auto files = test::ShippedScenes();
  ASSERT_GE(files.size(), 2u) << "scenes/ should hold default.toml and at least one lesson";
  for (const auto& f : files) {
    SCOPED_TRACE(f);
    const Scene s = LoadOrFail(f);
    EXPECT_FALSE(s.cases.empty()) << f << " has no study case";
    EXPECT_FALSE(s.title.empty()) << f << " has no [scene] title";
  }
}

TEST(DefaultSceneTest, CompiledInTextIsTheFileOnDisk) {
  EXPECT_EQ(DefaultSceneText(), test::ReadFile(std::string(KINHAPTICS_SCENES_SOURCE_DIR) + "/default.toml"));
  EXPECT_EQ(DefaultScene().cases.size(),
            LoadOrFail(std::string(KINHAPTICS_SCENES_SOURCE_DIR) + "/default.toml").cases.size());
}

TEST(DefaultSceneTest, HasTheThreePaperCasesPerMechanism) {
  const Scene s = DefaultScene();
  for (MechanismKind k : {MechanismKind::kSerial, MechanismKind::kFiveBar}) {
    std::vector<int> claims;
    for (const auto& c : s.cases) {
      if (c.mechanism == k) claims.push_back(c.claim);
    }
    EXPECT_EQ(claims, (std::vector<int>{1, 2, 3}));
  }
}

// (1) smooth: origin and target in one aspect, and the scripted path stays in it with the definer above f1
//     (no friction anywhere along it).
void CheckSmooth(const CaseMaps& m, const StudyCase& c) {
  const auto obs = Obstacles(c);
  const mech::AspectPath p = m.Query(c.p_WOrigin, c.p_WTarget, c.start_mode, obs);
  EXPECT_EQ(p.status, mech::PathStatus::kFound) << mech::ToString(p.status);
  const double f1 = m.setup->params.friction.f1;
  for (const auto& s : SamplePath(c, false)) {
    const auto d = m.Definer(s.p, s.mode);
    ASSERT_TRUE(d.has_value()) << "the path leaves the workspace at " << s.p.transpose();
    ASSERT_GT(*d, f1) << "friction at " << s.p.transpose();
    const int k = m.map.CellOf(s.p);
    ASSERT_GE(k, 0);
    const int a = m.map.modes[ModeIndex(m.kind, s.mode)].aspect[k];
    if (a >= 0) {
      EXPECT_EQ(a, p.origin_aspect) << "the path leaves the aspect at " << s.p.transpose();
    }
  }
}

// (2) close: origin and target in one aspect (with the obstacles), both outside the friction zone, yet no
//     path joins them through cells whose definer stays above f1: every way passes close to a singularity
//     or a stop. The scripted path itself is feasible.
void CheckClose(const CaseMaps& m, const StudyCase& c) {
  const auto obs = Obstacles(c);
  const mech::AspectPath p = m.Query(c.p_WOrigin, c.p_WTarget, c.start_mode, obs);
  ASSERT_EQ(p.status, mech::PathStatus::kFound) << mech::ToString(p.status);
  const double f1 = m.setup->params.friction.f1;
  EXPECT_GT(*m.Definer(c.p_WOrigin, c.start_mode), f1);
  EXPECT_GT(*m.Definer(c.p_WTarget, c.start_mode), f1);
  EXPECT_TRUE(ConnectedAboveThreshold(m, c, c.start_mode, p.origin_aspect, 0.0))
      << "the flood fill should join origin and target without a threshold";
  EXPECT_FALSE(ConnectedAboveThreshold(m, c, c.start_mode, p.origin_aspect, f1 - kDefinerMargin))
      << "a path avoids the friction zone";
  for (const auto& s : SamplePath(c, false)) {
    ASSERT_TRUE(m.Definer(s.p, s.mode).has_value()) << "the path leaves the workspace at " << s.p.transpose();
    for (const auto& o : c.obstacles) ASSERT_GT((s.p - o.p_WC).norm(), o.radius) << "the path hits an obstacle";
  }
}

// (3) mode change: in the start mode the target is unreachable or in another aspect; after the change the
//     change point and the target share an aspect of the new mode.
void CheckModeChange(const CaseMaps& m, const StudyCase& c) {
  ASSERT_TRUE(c.mode_change.has_value());
  const auto obs = Obstacles(c);
  const mech::AspectPath before = m.Query(c.p_WOrigin, c.p_WTarget, c.start_mode, obs);
  EXPECT_NE(before.status, mech::PathStatus::kFound);
  EXPECT_TRUE(before.status == mech::PathStatus::kUnreachableTarget ||
              before.status == mech::PathStatus::kDifferentAspect)
      << mech::ToString(before.status);
  const int k = c.mode_change->after_waypoint;
  const Eigen::Vector2d at = k == 0 ? c.p_WOrigin : c.waypoints[k - 1];
  if (k > 0) {
    EXPECT_EQ(m.Query(c.p_WOrigin, at, c.start_mode, obs).status, mech::PathStatus::kFound);
  }
  const mech::AspectPath after = m.Query(at, c.p_WTarget, c.mode_change->mode, obs);
  EXPECT_EQ(after.status, mech::PathStatus::kFound) << mech::ToString(after.status);
  for (const auto& s : SamplePath(c, true)) {
    ASSERT_TRUE(m.Definer(s.p, s.mode).has_value()) << "the scripted path leaves the workspace at " << s.p.transpose();
  }
}

TEST(DefaultSceneTest, EveryCaseHasThePropertyItClaims) {
  for (const auto& f : test::ShippedScenes()) {
    const Scene s = LoadOrFail(f);
    const CaseMaps maps[2] = {MapsFor(s, MechanismKind::kSerial), MapsFor(s, MechanismKind::kFiveBar)};
    for (const auto& c : s.cases) {
      SCOPED_TRACE(f + ": " + (c.mechanism == MechanismKind::kSerial ? "serial/" : "fivebar/") + c.name);
      const CaseMaps& m = maps[c.mechanism == MechanismKind::kSerial ? 0 : 1];
      if (c.claim == 1) CheckSmooth(m, c);
      if (c.claim == 2) CheckClose(m, c);
      if (c.claim == 3) CheckModeChange(m, c);
    }
  }
}

}  // namespace
}  // namespace kinhaptics::scenes
