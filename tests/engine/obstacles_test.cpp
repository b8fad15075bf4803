// Tests engine/obstacles and the obstacles of the coupled step: E is held outside every disc (on the rim in
// the kinematic behaviour, by Bullet contacts in the dynamic one), slides around a disc it is pulled past, and
// with collide_links the links are stopped by a disc they would sweep through.
#include "obstacles.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>

#include "drag.h"
#include "kinhaptics/engine/simulation.h"
#include "multibody_model.h"

namespace kinhaptics::engine {
namespace {

using test::Drag;

// The dynamic contact settles E within this depth of the rim (the runner's tolerance, runner.h) [m].
constexpr double kDynamicDepth = 1e-3;

const Behaviour kBehaviours[] = {Behaviour::kKinematic, Behaviour::kDynamic};

SimulationParams SerialWithDisc(Behaviour b, const Disc& d) {
  SimulationParams p;
  p.linkage = kinhaptics::mechanisms::DefaultLinkage(MechanismKind::kSerial);
  p.behaviour = b;
  p.obstacles.count = 1;
  p.obstacles.discs[0] = d;
  return p;
}

// A straight pull from a to b in `time` [s], then a hold at b for `hold` [s].
std::function<Eigen::Vector2d(double)> Line(const Eigen::Vector2d& a, const Eigen::Vector2d& b, double time) {
  return [=](double t) { return Eigen::Vector2d(a + std::clamp(t / time, 0.0, 1.0) * (b - a)); };
}

TEST(ObstaclesTest, FirstEntryFindsTheNearerCrossingOfTheNearestDisc) {
  ObstacleSet o;
  o.count = 2;
  o.discs[0] = {{0.5, 0.0}, 0.1};
  o.discs[1] = {{0.2, 0.0}, 0.05};
  int disc = -1;
  double t = -1;
  ASSERT_TRUE(internal::FirstEntry(o, {0, 0}, {1, 0}, &disc, &t));
  EXPECT_EQ(disc, 1);
  EXPECT_NEAR(t, 0.15, 1e-12);
  EXPECT_FALSE(internal::FirstEntry(o, {0, 0.2}, {1, 0.2}, &disc, &t));  // passes above both
  EXPECT_FALSE(internal::FirstEntry(o, {0.6, 0.0}, {1, 0}, &disc, &t));  // leaving disc 0 from its rim
}

TEST(ObstaclesTest, ValidateNamesABadObstacle) {
  SimulationParams p = SerialWithDisc(Behaviour::kKinematic, {{0.2, 0.0}, -0.01});
  auto e = Validate(p);
  ASSERT_TRUE(e);
  EXPECT_EQ(e->id, mechanisms::ParamId::kObstacle);
  EXPECT_EQ(e->index, 0);
  EXPECT_EQ(e->what.rfind("radius ", 0), 0u) << e->what;
  EXPECT_NE(e->what.find("-0.01"), std::string::npos) << e->what;
  p.obstacles.discs[0] = {{NAN, 0.0}, 0.01};
  e = Validate(p);
  ASSERT_TRUE(e);
  EXPECT_EQ(e->index, 0);
  EXPECT_EQ(e->what.rfind("center ", 0), 0u) << e->what;
  p.obstacles.count = kMaxObstacles + 1;
  e = Validate(p);
  ASSERT_TRUE(e);
  EXPECT_EQ(e->index, -1);
  EXPECT_EQ(e->what.rfind("must be in [0, 8]", 0), 0u) << e->what;
}

// Pulled straight at the disc's centre, the proxy 1 cm inside, E stops on the near rim (kinematic: never
// inside at all; dynamic: at most kDynamicDepth in) and reports the contact; the spring shows the push. (A
// frictionless rim pushed at its apex is an unstable equilibrium: the dynamic E slides off it once pushed
// hard enough; the runner's tests pull a scripted hand through every shipped obstacle.)
TEST(ObstaclesTest, StraightPullThroughADiscNeverPutsEInside) {
  const Disc d{{0.22, 0.0}, 0.03};
  for (Behaviour b : kBehaviours) {
    Simulation sim(SerialWithDisc(b, d));
    const Eigen::Vector2d from(0.22, -0.09), to(0.22, -0.02);
    ASSERT_TRUE(sim.Reset(from, Mode{}));
    double depth = 0;
    int contact_steps = 0;
    Drag(sim, Line(from, to, 2.0), 2.5, [&](const StepInput&, const StepOutput& o) {
      depth = std::max(depth, d.radius - (o.p_WE - d.p_WC).norm());
      if (o.obstacle_contact == 0) ++contact_steps;
    });
    const StepOutput& o = sim.state();
    if (b == Behaviour::kKinematic) {
      EXPECT_LE(depth, 0.0) << "kinematic E entered the disc";
    } else {
      EXPECT_LE(depth, kDynamicDepth) << "dynamic E entered the disc";
    }
    EXPECT_LT(o.p_WE.y(), d.p_WC.y()) << ToString(b) << ": E went through";
    EXPECT_NEAR((o.p_WE - d.p_WC).norm(), d.radius, kDynamicDepth) << ToString(b) << ": E is not on the rim";
    EXPECT_EQ(o.obstacle_contact, 0) << ToString(b);
    EXPECT_GT(contact_steps, 500) << ToString(b);
    EXPECT_NEAR(o.f_coupler_W.norm(), sim.params().coupler.stiffness * 0.01, 1.0) << ToString(b) << ": the spring";
  }
}

// Pulled past the disc off its centre (the line passes half a radius from it), E slides around the rim and
// reaches the end of the line, never inside.
TEST(ObstaclesTest, TangentialPullSlidesAroundTheDisc) {
  const Disc d{{0.22, 0.0}, 0.03};
  for (Behaviour b : kBehaviours) {
    Simulation sim(SerialWithDisc(b, d));
    const Eigen::Vector2d from(0.235, -0.09), to(0.235, 0.09);
    ASSERT_TRUE(sim.Reset(from, Mode{}));
    double depth = 0, min_x = 1;
    Drag(sim, Line(from, to, 3.0), 3.5, [&](const StepInput&, const StepOutput& o) {
      depth = std::max(depth, d.radius - (o.p_WE - d.p_WC).norm());
      min_x = std::min(min_x, o.p_WE.x());
    });
    EXPECT_LE(depth, b == Behaviour::kKinematic ? 0.0 : kDynamicDepth) << ToString(b);
    EXPECT_LT((sim.state().p_WE - to).norm(), 2e-3) << ToString(b) << ": E did not get round";
    EXPECT_GT(min_x, 0.234) << ToString(b) << ": E went round the far side";  // it slid along the +x rim
  }
}

// The serial arm turned about its base (t2 fixed): link 1 sweeps through a disc that E never comes near.
// Without collide_links nothing stops it; with it, link 1 stops on the disc in both behaviours.
TEST(ObstaclesTest, CollideLinksStopsALinkSweepingThroughADisc) {
  const Disc d{{0.1 * std::cos(0.3), 0.1 * std::sin(0.3)}, 0.02};
  const Eigen::Vector2d e0(0.2, 0.15);
  auto path = [&](double t) {
    const double a = 0.6 * std::clamp(t / 2.0, 0.0, 1.0);
    return Eigen::Vector2d(std::cos(a) * e0.x() - std::sin(a) * e0.y(), std::sin(a) * e0.x() + std::cos(a) * e0.y());
  };
  const Eigen::Vector2d end = path(2.0);
  for (Behaviour b : kBehaviours) {
    for (bool collide : {false, true}) {
      SimulationParams p = SerialWithDisc(b, d);
      p.obstacles.collide_links = collide;
      Simulation sim(p);
      ASSERT_TRUE(sim.ResetJoints({0.0, mechanisms::kPi / 2}));
      ASSERT_LT((sim.state().p_WE - e0).norm(), 1e-9);
      double link_gap = 1;  // smallest distance from link 1 to the disc's rim [m]
      Drag(sim, path, 2.5, [&](const StepInput&, const StepOutput& o) {
        const Eigen::Vector4d q(o.q.x(), o.q.y(), 0, 0);
        const auto links = internal::Links(sim.params(), q);
        link_gap = std::min(link_gap, internal::SegmentDistance(links.s[0], d.p_WC) - d.radius);
      });
      const std::string what = std::string(ToString(b)) + (collide ? " colliding" : " passing");
      if (!collide) {
        EXPECT_LT(link_gap, -0.01) << what << ": link 1 should sweep through";
        EXPECT_LT((sim.state().p_WE - end).norm(), 2e-3) << what;
      } else {
        EXPECT_GE(link_gap, b == Behaviour::kKinematic ? -1e-9 : -kDynamicDepth) << what;
        EXPECT_GT((sim.state().p_WE - end).norm(), 0.03) << what << ": the arm was not stopped";
        EXPECT_EQ(sim.state().obstacle_contact, 0) << what;
      }
    }
  }
}

// The five-bar dragged 9 cm sideways from its start pose: proximal link 1 turns through a disc placed on its
// sweep (found from a free run), far from E's path. With collide_links the link stops on it, both behaviours.
TEST(ObstaclesTest, CollideLinksStopsAFiveBarLinkSweepingThroughADisc) {
  for (Behaviour b : kBehaviours) {
    SimulationParams p;
    p.linkage = kinhaptics::mechanisms::DefaultLinkage(MechanismKind::kFiveBar);
    p.behaviour = b;
    Simulation free_run(p);
    const Eigen::Vector2d e0 = free_run.state().p_WE, e1 = e0 + Eigen::Vector2d(0.09, 0.0);
    const double t1_start = free_run.state().q.x();
    double e_gap = 1;
    Drag(free_run, Line(e0, e1, 2.0), 2.5);
    const double t1_end = free_run.state().q.x();
    ASSERT_GT(std::abs(t1_end - t1_start), 0.12) << ToString(b) << ": link 1 hardly turns";
    const double tm = 0.5 * (t1_start + t1_end);
    const Disc d{
        0.6 * std::get<kinhaptics::mechanisms::FiveBar>(p.linkage).l1 * Eigen::Vector2d(std::cos(tm), std::sin(tm)),
        0.004};
    for (double s = 0; s <= 1.0; s += 0.01) e_gap = std::min(e_gap, (e0 + s * (e1 - e0) - d.p_WC).norm() - d.radius);
    ASSERT_GT(e_gap, 0.05) << "E's path should stay far from the disc";
    for (bool collide : {false, true}) {
      p.obstacles.count = 1;
      p.obstacles.discs[0] = d;
      p.obstacles.collide_links = collide;
      Simulation sim(p);
      double link_gap = 1;  // smallest distance from link 1 (A1 B1) to the disc's rim [m]
      Drag(sim, Line(e0, e1, 2.0), 2.5, [&](const StepInput&, const StepOutput& o) {
        const Eigen::Vector4d q(o.q.x(), o.q.y(), o.theta3, o.theta4);
        link_gap =
            std::min(link_gap, internal::SegmentDistance(internal::Links(sim.params(), q).s[0], d.p_WC) - d.radius);
      });
      const std::string what = std::string(ToString(b)) + (collide ? " colliding" : " passing");
      if (!collide) {
        EXPECT_LT(link_gap, -0.003) << what << ": link 1 should sweep through";
      } else {
        EXPECT_GE(link_gap, b == Behaviour::kKinematic ? -1e-9 : -kDynamicDepth) << what;
        EXPECT_GT((sim.state().p_WE - e1).norm(), 0.01) << what << ": the linkage was not stopped";
        EXPECT_EQ(sim.state().obstacle_contact, 0) << what;
      }
    }
  }
}

// Bullet's pair cache, pools and solver buffers are sized at construction: contacts that appear and vanish
// while stepping allocate nothing.
TEST(ObstaclesTest, DynamicContactsDoNotAllocateInTheStep) {
  const Disc d{{0.22, 0.0}, 0.03};
  SimulationParams p = SerialWithDisc(Behaviour::kDynamic, d);
  p.obstacles.collide_links = true;
  Simulation sim(p);
  const Eigen::Vector2d from(0.235, -0.09), to(0.235, 0.09);
  ASSERT_TRUE(sim.Reset(from, Mode{}));
  internal::BulletAllocationCount();
  const long before = internal::BulletAllocationCount();
  int contacts = 0;
  Drag(sim, Line(from, to, 3.0), 3.5,
       [&](const StepInput&, const StepOutput& o) { contacts += o.obstacle_contact >= 0; });
  EXPECT_GT(contacts, 100);
  EXPECT_EQ(internal::BulletAllocationCount(), before);
}

}  // namespace
}  // namespace kinhaptics::engine
