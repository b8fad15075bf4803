// Tests the aspect queries of mechanisms/aspect_path.h: singularity-free paths inside an aspect, and the
// reasons a query is refused (different aspect, unreachable point, blocked by an obstacle).
#include "kinhaptics/mechanisms/aspect_path.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

namespace kinhaptics::mechanisms {
namespace {

constexpr int kGrid = 256;
// Segment samples of the check, finer than the query's own (kPathSampleFraction of a cell).
constexpr int kCheckSamplesPerCell = 8;

// Every vertex and every sample of every segment has index > 0 in the mode and the aspect's assembly mode.
template <class Mechanism>
void ExpectSingularityFree(const Mechanism& mech, const WorkspaceMap& map, const AspectPath& path, int mode) {
  ASSERT_EQ(path.status, PathStatus::kFound);
  ASSERT_GE(path.points_W.size(), 2u);
  const int assembly = map.aspects[path.origin_aspect].assembly_mode;
  for (const auto& p : path.points_W) {
    const PointIndex pi = AnalyticIndex(mech, p, mode);
    EXPECT_GT(pi.index, 0.0) << p.transpose();
    EXPECT_EQ(pi.assembly_mode, assembly) << p.transpose();
  }
  for (std::size_t k = 0; k + 1 < path.points_W.size(); ++k) {
    const Eigen::Vector2d a = path.points_W[k], b = path.points_W[k + 1];
    const int n = static_cast<int>(std::ceil((b - a).norm() / map.dx * kCheckSamplesPerCell)) + 1;
    for (int s = 0; s <= n; ++s) {
      const Eigen::Vector2d p = a + (b - a) * (static_cast<double>(s) / n);
      const PointIndex pi = AnalyticIndex(mech, p, mode);
      ASSERT_GT(pi.index, 0.0) << "segment " << k << " at " << p.transpose();
      ASSERT_EQ(pi.assembly_mode, assembly) << "segment " << k << " at " << p.transpose();
    }
  }
  EXPECT_GT(path.min_index, 0.0);
}

TEST(AspectPathTest, SerialPathAroundTheInnerHoleStaysSingularityFree) {
  const SerialArm arm;
  const WorkspaceMap map = ComputeMap(arm, DefaultBox(arm), kGrid, kGrid);
  // The straight line passes 5 mm from the origin, inside the hole |p| < l1 - l2 = 0.05 m.
  const Eigen::Vector2d a(0.2, 0.0), b(-0.2, 0.01);
  for (int mode : {0, 1}) {
    const AspectPath path = SameAspect(arm, map, a, b, mode);
    ExpectSingularityFree(arm, map, path, mode);
    EXPECT_EQ(path.points_W.front(), a);
    EXPECT_EQ(path.points_W.back(), b);
    EXPECT_GT(path.length, (b - a).norm());
    // Shortcutting leaves a few vertices, not one per cell.
    EXPECT_LT(path.points_W.size(), 40u);
  }
}

TEST(AspectPathTest, FiveBarPathsBetweenRandomPointsOfAnAspectStaySingularityFree) {
  const FiveBar fb;
  const WorkspaceMap map = ComputeMap(fb, DefaultBox(fb), kGrid, kGrid);
  std::mt19937 rng(42);
  int checked = 0;
  for (int mode = 0; mode < 4; ++mode) {
    // The largest aspect of the mode.
    int best = -1;
    for (int a = 0; a < static_cast<int>(map.aspects.size()); ++a) {
      if (map.aspects[a].mode == mode && (best < 0 || map.aspects[a].cells > map.aspects[best].cells)) best = a;
    }
    ASSERT_GE(best, 0);
    std::vector<int> cells;
    for (int k = 0; k < map.Cells(); ++k) {
      if (map.modes[mode].aspect[k] == best && map.modes[mode].index[k] > 0.05f) cells.push_back(k);
    }
    ASSERT_GT(cells.size(), 100u);
    std::uniform_int_distribution<std::size_t> pick(0, cells.size() - 1);
    for (int n = 0; n < 3; ++n) {
      const int ka = cells[pick(rng)], kb = cells[pick(rng)];
      const Eigen::Vector2d a = map.CellCenter(ka % map.nx, ka / map.nx), b = map.CellCenter(kb % map.nx, kb / map.nx);
      const AspectPath path = SameAspect(fb, map, a, b, mode);
      ExpectSingularityFree(fb, map, path, mode);
      ++checked;
    }
  }
  EXPECT_EQ(checked, 12);
}

TEST(AspectPathTest, DifferentAspectsAreRefused) {
  // Serial posture +1 with the joint-2 gap: an inner and an outer annulus (see workspace_map_test.cpp).
  SerialArm arm;
  arm.limits[1] = {true, kPi / 2 + 0.4, kPi / 2 - 0.4 + 2.0 * kPi};
  const WorkspaceMap map = ComputeMap(arm, DefaultBox(arm), kGrid, kGrid);
  const AspectPath path = SameAspect(arm, map, {0.12, 0.0}, {0.0, 0.32}, 0);
  EXPECT_EQ(path.status, PathStatus::kDifferentAspect);
  EXPECT_NE(path.origin_aspect, path.target_aspect);
  EXPECT_TRUE(path.points_W.empty());
  // The same points in posture -1 share its single aspect.
  EXPECT_EQ(SameAspect(arm, map, {0.12, 0.0}, {0.0, 0.32}, 1).status, PathStatus::kFound);
}

TEST(AspectPathTest, FiveBarPointsAcrossTheParallelSingularityAreRefused) {
  const FiveBar fb;
  const WorkspaceMap map = ComputeMap(fb, DefaultBox(fb), kGrid, kGrid);
  // Mode (+,+) has one aspect per assembly mode; take a point of each.
  int pos = -1, neg = -1;
  for (int k = 0; k < map.Cells(); ++k) {
    const int a = map.modes[0].aspect[k];
    if (a < 0 || map.modes[0].index[k] < 0.05f) continue;
    if (map.aspects[a].assembly_mode > 0 && pos < 0) pos = k;
    if (map.aspects[a].assembly_mode < 0 && neg < 0) neg = k;
  }
  ASSERT_GE(pos, 0);
  ASSERT_GE(neg, 0);
  const AspectPath path =
      SameAspect(fb, map, map.CellCenter(pos % map.nx, pos / map.nx), map.CellCenter(neg % map.nx, neg / map.nx), 0);
  EXPECT_EQ(path.status, PathStatus::kDifferentAspect);
}

TEST(AspectPathTest, ObstaclesThatCutTheAnnulusBlockThePath) {
  const SerialArm arm;
  const WorkspaceMap map = ComputeMap(arm, DefaultBox(arm), kGrid, kGrid);
  // Two disks on the x axis covering radii 0.04 .. 0.36 m cut the annulus into an upper and a lower half.
  const std::vector<CircleObstacle> both{{{0.2, 0.0}, 0.16}, {{-0.2, 0.0}, 0.16}};
  const Eigen::Vector2d a(0.0, 0.2), b(0.0, -0.2);
  EXPECT_EQ(SameAspect(arm, map, a, b, 0, both).status, PathStatus::kBlockedByObstacle);
  // One disk leaves the way round the other side; the path misses the disk.
  const std::vector<CircleObstacle> one{both[0]};
  const AspectPath path = SameAspect(arm, map, a, b, 0, one);
  ExpectSingularityFree(arm, map, path, 0);
  for (std::size_t k = 0; k + 1 < path.points_W.size(); ++k) {
    const Eigen::Vector2d p = path.points_W[k], q = path.points_W[k + 1];
    for (int s = 0; s <= 100; ++s) {
      EXPECT_GT((p + (q - p) * (s / 100.0) - one[0].center_W).norm(), one[0].radius);
    }
  }
  // An endpoint inside an obstacle is blocked too.
  EXPECT_EQ(SameAspect(arm, map, {0.2, 0.0}, b, 0, one).status, PathStatus::kBlockedByObstacle);
}

TEST(AspectPathTest, UnreachablePointsAreNamed) {
  SerialArm arm;
  arm.limits[0] = {true, -kPi / 2, kPi / 2};
  const WorkspaceMap map = ComputeMap(arm, DefaultBox(arm), kGrid, kGrid);
  const Eigen::Vector2d inside(0.25, 0.05);
  EXPECT_EQ(SameAspect(arm, map, {0.5, 0.0}, inside, 0).status, PathStatus::kUnreachableOrigin);   // outside
  EXPECT_EQ(SameAspect(arm, map, inside, {0.01, 0.0}, 0).status, PathStatus::kUnreachableTarget);  // the hole
  EXPECT_EQ(SameAspect(arm, map, inside, {9.0, 9.0}, 0).status, PathStatus::kUnreachableTarget);   // off the box
  // theta1 in [-pi/2, pi/2]: (-0.3, 0) needs theta1 near pi.
  EXPECT_EQ(SameAspect(arm, map, {-0.3, 0.0}, inside, 0).status, PathStatus::kUnreachableOrigin);
}

TEST(AspectPathTest, StatusNamesAreDistinct) {
  EXPECT_STREQ(ToString(PathStatus::kFound), "found");
  EXPECT_STREQ(ToString(PathStatus::kDifferentAspect), "different_aspect");
  EXPECT_STREQ(ToString(PathStatus::kBlockedByObstacle), "blocked_by_obstacle");
  EXPECT_STREQ(ToString(PathStatus::kUnreachableOrigin), "unreachable_origin");
  EXPECT_STREQ(ToString(PathStatus::kUnreachableTarget), "unreachable_target");
}

// AspectComponents answers what SameAspect answers (status and aspects) for random origins, targets and
// obstacles, in every mode of both mechanisms; every kind of answer comes up, so the comparison covers each.
template <class Mechanism>
void ExpectComponentsAgreeWithSameAspect(const Mechanism& mech, int modes, unsigned seed, bool one_aspect_per_mode) {
  const WorkspaceMap map = ComputeMap(mech, DefaultBox(mech), 120, 120);
  std::mt19937 rng(seed);
  const MapBox box = DefaultBox(mech);
  std::uniform_real_distribution<double> ux(box.min_W.x(), box.max_W.x()), uy(box.min_W.y(), box.max_W.y());
  std::uniform_real_distribution<double> ur(0.01, 0.12);
  int seen[5] = {0, 0, 0, 0, 0};
  for (int round = 0; round < 60; ++round) {
    std::vector<CircleObstacle> obstacles;
    for (int k = 0; k < round % 3; ++k) obstacles.push_back({{ux(rng), uy(rng)}, ur(rng)});
    for (int mode = 0; mode < modes; ++mode) {
      const AspectComponents components(map, mode, obstacles);
      for (int q = 0; q < 4; ++q) {
        const Eigen::Vector2d a(ux(rng), uy(rng));
        // Half the targets near the origin (same aspect, near the obstacles' rims), half anywhere.
        const Eigen::Vector2d b = q % 2 == 0 ? Eigen::Vector2d(ux(rng), uy(rng))
                                             : Eigen::Vector2d(a + 0.05 * Eigen::Vector2d(ux(rng), uy(rng)));
        const AspectPath want = SameAspect(mech, map, a, b, mode, obstacles);
        const AspectPath got = components.Query(mech, a, b);
        ASSERT_EQ(got.status, want.status) << "mode " << mode << " " << a.transpose() << " -> " << b.transpose();
        EXPECT_EQ(got.origin_aspect, want.origin_aspect);
        EXPECT_EQ(got.target_aspect, want.target_aspect);
        ++seen[static_cast<int>(want.status)];
      }
    }
  }
  for (int k = 0; k < 5; ++k) {
    if (one_aspect_per_mode && static_cast<PathStatus>(k) == PathStatus::kDifferentAspect) continue;
    EXPECT_GT(seen[k], 0) << ToString(static_cast<PathStatus>(k));
  }
}

// The serial arm without stops has one aspect per posture (the annulus): no answer "different aspect".
TEST(AspectPathTest, ComponentsAnswerAsTheSerialArmsSearch) {
  ExpectComponentsAgreeWithSameAspect(SerialArm{}, 2, 7, true);
}
TEST(AspectPathTest, ComponentsAnswerAsTheFiveBarsSearch) {
  ExpectComponentsAgreeWithSameAspect(FiveBar{}, 4, 11, false);
}

// Built from a Mode, the components answer for a linkage what SameAspect(Linkage) answers: for the five-bar
// an origin in an aspect of the other assembly mode is "different aspect", for either assembly mode asked.
TEST(AspectPathTest, ComponentsOfAModeAnswerAsTheLinkagesSearch) {
  for (const Linkage& l : {Linkage{SerialArm{}}, Linkage{FiveBar{}}}) {
    const WorkspaceMap map = ComputeMap(l, DefaultBox(l), 120, 120);
    const MapBox box = DefaultBox(l);
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> ux(box.min_W.x(), box.max_W.x()), uy(box.min_W.y(), box.max_W.y());
    int found = 0, other_assembly = 0;
    for (int mi = 0; mi < ModeCount(l); ++mi) {
      for (const int assembly : {1, -1}) {
        Mode mode;
        mode.posture = mi == 0 ? 1 : -1;
        mode.working = kWorkingModes[static_cast<std::size_t>(mi)];
        mode.assembly = assembly;
        const std::vector<CircleObstacle> obstacles{{{ux(rng), uy(rng)}, 0.03}};
        const AspectComponents components(map, mode, obstacles);
        for (int q = 0; q < 60; ++q) {
          const Eigen::Vector2d a(ux(rng), uy(rng)), b(ux(rng), uy(rng));
          const AspectPath want = SameAspect(l, map, a, b, mode, obstacles);
          const AspectPath got = components.Query(l, a, b);
          ASSERT_EQ(got.status, want.status)
              << ModeText(Kind(l), mode) << " " << a.transpose() << " -> " << b.transpose();
          EXPECT_EQ(got.origin_aspect, want.origin_aspect);
          EXPECT_EQ(got.target_aspect, want.target_aspect);
          found += want.status == PathStatus::kFound;
          // The five-bar's plain query (any assembly mode) finds what the mode's query calls another aspect.
          other_assembly += !IsSerial(l) && want.status == PathStatus::kDifferentAspect &&
                            components.Query(std::get<FiveBar>(l), a, b).status == PathStatus::kFound;
        }
        if (IsSerial(l)) break;
      }
    }
    EXPECT_GT(found, 0) << DisplayName(Kind(l));
    if (!IsSerial(l)) {
      EXPECT_GT(other_assembly, 0);
    }
  }
}

}  // namespace
}  // namespace kinhaptics::mechanisms
