// Tests gui/src/mode_check.cpp: the panels' check of a mode change before it is sent.
#include "mode_check.h"

#include <gtest/gtest.h>

#include <algorithm>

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
    EXPECT_FALSE(WhyModeUnreachable(p, p_WE, same).has_value())
        << kinhaptics::mechanisms::ModeText(kinhaptics::mechanisms::MechanismKind::kFiveBar, same);
    engine::Mode other = same;
    other.assembly = -same.assembly;
    const auto why = WhyModeUnreachable(p, p_WE, other);
    ASSERT_TRUE(why.has_value()) << kinhaptics::mechanisms::ModeText(kinhaptics::mechanisms::MechanismKind::kFiveBar,
                                                                     other);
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
  std::get<kinhaptics::mechanisms::SerialArm>(p.linkage).limits[1] = {
      true, 0.0, 3.0};  // theta2 in [0, 3] rad: posture -1 (theta2 < 0) is beyond it
  const auto why = WhyModeUnreachable(p, {0.2, 0.1}, engine::Mode{-1, {1, 1}, 1});
  ASSERT_TRUE(why.has_value());
  EXPECT_NE(why->find("joint 2"), std::string::npos) << *why;
  EXPECT_FALSE(WhyModeUnreachable(p, {0.2, 0.1}, engine::Mode{1, {1, 1}, 1}).has_value());
}

// A panel click: a working mode takes the assembly mode its solution has at E; an assembly mode the working
// mode that has it there, the current one first; what is reachable is said for a refusal.
TEST(ModeCheckTest, PanelClicksResolveToAModeThatExistsAtE) {
  const engine::SimulationParams p = FiveBarParams();
  const Eigen::Vector2d p_WE(0.0, 0.18);
  const std::vector<engine::Mode> here = ReachableModes(p, p_WE);
  ASSERT_EQ(here.size(), 4u);
  const engine::Mode current = here[0];
  for (const engine::Mode& m : here) {
    engine::Mode click = m;
    click.assembly = 0;
    const auto r = ResolveFiveBarMode(p, p_WE, current, click);
    ASSERT_TRUE(r.has_value());
    EXPECT_EQ(*r, m);
    EXPECT_FALSE(WhyModeUnreachable(p, p_WE, *r).has_value());
  }
  for (int assembly : {1, -1}) {
    engine::Mode click = current;
    click.working = {0, 0};
    click.assembly = assembly;
    const auto r = ResolveFiveBarMode(p, p_WE, current, click);
    const bool exists =
        std::any_of(here.begin(), here.end(), [&](const engine::Mode& m) { return m.assembly == assembly; });
    ASSERT_EQ(r.has_value(), exists) << assembly;
    if (!r) continue;
    EXPECT_EQ(r->assembly, assembly);
    if (assembly == current.assembly) {
      EXPECT_EQ(r->working, current.working);  // the current one first
    }
  }
  const std::string text = ReachableText(kinhaptics::mechanisms::MechanismKind::kFiveBar, here);
  EXPECT_EQ(text.rfind("reachable here: working mode (", 0), 0u) << text;
  EXPECT_EQ(ReachableText(kinhaptics::mechanisms::MechanismKind::kFiveBar, {}), "no mode is reachable here");
  EXPECT_TRUE(ReachableModes(p, {2.0, 2.0}).empty());  // out of reach
}

}  // namespace
}  // namespace kinhaptics::gui
