// Tests gui/src/mode_check.cpp: the panels' check of a mode change before it is sent (issue 14, item 1).
#include "mode_check.h"

#include <gtest/gtest.h>

#include "kinhaptics/mechanisms/five_bar.h"

namespace kinhaptics::gui {
namespace {

namespace mech = kinhaptics::mechanisms;

engine::SimulationParams FiveBarParams() {
  engine::SimulationParams p;
  p.linkage = kinhaptics::mechanisms::DefaultLinkage(engine::MechanismKind::kFiveBar);
  return p;
}

TEST(ModeCheckTest, FiveBarAssemblyOtherThanTheWorkingModesSolutionIsRefusedWithTheReason) {
  const engine::SimulationParams p = FiveBarParams();
  const Eigen::Vector2d p_WE(0.0, 0.18);  // the default five-bar "smooth" case's origin
  for (const mech::WorkingMode wm : mech::kWorkingModes) {
    const auto c = mech::SolveInverse(std::get<kinhaptics::mechanisms::FiveBar>(p.linkage), p_WE, wm);
    ASSERT_TRUE(c.has_value());
    engine::Mode same{1, wm, mech::AssemblyMode(*c)};
    EXPECT_FALSE(WhyModeUnreachable(p, p_WE, same).has_value()) << ModeName(false, same);
    engine::Mode other = same;
    other.assembly = -same.assembly;
    const auto why = WhyModeUnreachable(p, p_WE, other);
    ASSERT_TRUE(why.has_value()) << ModeName(false, other);
    EXPECT_NE(why->find("without crossing a parallel singularity"), std::string::npos) << *why;
  }
}

TEST(ModeCheckTest, PointOutOfReachIsRefused) {
  engine::SimulationParams p;  // serial, l1 + l2 = 0.35 m
  const auto why = WhyModeUnreachable(p, {0.5, 0.0}, engine::Mode{-1, {1, 1}, 1});
  ASSERT_TRUE(why.has_value());
  EXPECT_NE(why->find("no solution"), std::string::npos) << *why;
  EXPECT_FALSE(WhyModeUnreachable(p, {0.2, 0.1}, engine::Mode{-1, {1, 1}, 1}).has_value());
}

TEST(ModeCheckTest, SerialPostureBeyondAJointLimitIsRefusedNamingTheJoint) {
  engine::SimulationParams p;
  std::get<kinhaptics::mechanisms::SerialArm>(p.linkage).limits[1] = {true, 0.0, 3.0};  // theta2 in [0, 3] rad: posture -1 (theta2 < 0) is beyond it
  const auto why = WhyModeUnreachable(p, {0.2, 0.1}, engine::Mode{-1, {1, 1}, 1});
  ASSERT_TRUE(why.has_value());
  EXPECT_NE(why->find("joint 2"), std::string::npos) << *why;
  EXPECT_FALSE(WhyModeUnreachable(p, {0.2, 0.1}, engine::Mode{1, {1, 1}, 1}).has_value());
}

}  // namespace
}  // namespace kinhaptics::gui
