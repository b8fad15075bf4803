// Tests gui::Session without a window (no ImGui context): the scene and its cases, the loops it starts, the
// commands it sends and the hooks through which it tells the App of a case change or a mode change.
#include "session.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "kinhaptics/haptics/servo_loop.h"

namespace kinhaptics::gui {
namespace {

SessionOptions Bare() {
  SessionOptions o;
  o.start_servo_threads = false;  // the test ticks the loops
  o.probe_stylus = false;
  return o;
}

// Ticks both loops n times and reads their snapshots (what a frame does).
void Tick(Session& s, int n) {
  for (int i = 0; i < n; ++i) {
    for (int m = 0; m < 2; ++m) s.side(m).loop->Tick();
  }
  s.ReadSnapshots();
}

struct Recorded {
  std::vector<std::string> ended;
  std::vector<int> cases, modes;
};

Session::Hooks Hooks(Recorded* r) {
  Session::Hooks h;
  h.end_trial_early = [r](const char* why) { r->ended.emplace_back(why); };
  h.case_selected = [r](int m) { r->cases.push_back(m); };
  h.device_failed = [](int) {};
  h.mode_sending = [r](int m) { r->modes.push_back(m); };
  return h;
}

TEST(SessionTest, StartRunsBothLoopsOnTheDefaultSceneAndSelectsItsFirstCase) {
  Session s(Bare());
  Recorded r;
  s.Start(Hooks(&r));
  ASSERT_FALSE(s.scene().cases.empty());
  EXPECT_EQ(s.current_case(), 0);
  const int m = s.scene().cases[0].mechanism == engine::MechanismKind::kSerial ? kSerial : kFiveBar;
  EXPECT_EQ(r.cases, std::vector<int>({m}));
  EXPECT_EQ(r.ended, std::vector<std::string>({"a scene was loaded", "the case was changed or restarted"}));
  for (int k = 0; k < 2; ++k) {
    ASSERT_NE(s.side(k).loop, nullptr);
    EXPECT_TRUE(s.side(k).have_snap);
  }
  EXPECT_EQ(s.StylusStatus(), "not probed");
  EXPECT_EQ(s.ReconnectStylus().value_or(""), "stylus: not probed (this run does not use OpenHaptics)");
  // The case's origin reaches E once the loop has run the reset.
  Tick(s, 3);
  EXPECT_LT((s.side(m).snap.step.p_WE - s.scene().cases[0].p_WOrigin).norm(), 1e-6);
}

TEST(SessionTest, ABadSceneFileKeepsTheSceneAndSaysWhy) {
  Session s(Bare());
  Recorded r;
  s.Start(Hooks(&r));
  const std::string before = s.scene().path;
  EXPECT_FALSE(s.LoadSceneFile("/nonexistent/never.toml"));
  EXPECT_NE(s.scene_error().find("never.toml"), std::string::npos);
  EXPECT_EQ(s.scene().path, before);
}

TEST(SessionTest, ParametersReachTheLoopOnTheNextFlush) {
  Session s(Bare());
  Recorded r;
  s.Start(Hooks(&r));
  mechanisms::AsSerial(s.side(kSerial).params.linkage)->l1 = 0.27;
  s.SetNow(10.0);
  s.SendParams(kSerial);
  EXPECT_TRUE(s.side(kSerial).params_pending);
  s.FlushCommands(10.0);
  EXPECT_FALSE(s.side(kSerial).params_pending);
  Tick(s, 2);
  EXPECT_EQ(mechanisms::AsSerial(s.side(kSerial).snap.params.linkage)->l1, 0.27);
  // A second change within 0.2 s waits for the next flush after it.
  mechanisms::AsSerial(s.side(kSerial).params.linkage)->l1 = 0.26;
  s.SendParams(kSerial);
  s.FlushCommands(10.1);
  EXPECT_TRUE(s.side(kSerial).params_pending);
  s.FlushCommands(10.25);
  EXPECT_FALSE(s.side(kSerial).params_pending);
}

TEST(SessionTest, AModeChangeIsCheckedAndTheOwnerToldBeforeItGoes) {
  Session s(Bare());
  Recorded r;
  s.Start(Hooks(&r));
  Tick(s, 3);
  Session::Side& arm = s.side(kSerial);
  engine::Mode other = arm.snap.step.mode;
  other.posture = -other.posture;
  const bool sent = s.SendMode(kSerial, other);
  if (sent) {
    EXPECT_EQ(r.modes, std::vector<int>({kSerial}));
    EXPECT_TRUE(arm.mode_pending);
    Tick(s, 3);
    EXPECT_FALSE(arm.mode_pending);
    EXPECT_EQ(arm.mode.posture, arm.snap.step.mode.posture);  // the panel shows the live mode
  } else {
    EXPECT_TRUE(r.modes.empty());  // refused before it went: nothing to undo
    EXPECT_NE(arm.mode_refusal.find("refused"), std::string::npos);
  }
}

TEST(SessionTest, ACaseChangeMovesTheObstaclesToItsMechanism) {
  Session s(Bare());
  Recorded r;
  s.Start(Hooks(&r));
  for (std::size_t i = 0; i < s.scene().cases.size(); ++i) {
    const scenes::StudyCase& c = s.scene().cases[i];
    s.SelectCase(static_cast<int>(i));
    EXPECT_EQ(s.current_case(), static_cast<int>(i));
    const int m = c.mechanism == engine::MechanismKind::kSerial ? kSerial : kFiveBar;
    EXPECT_EQ(r.cases.back(), m);
    EXPECT_EQ(s.LoopParams(s.side(m)).obstacles.count, static_cast<int>(c.obstacles.size()));
    EXPECT_EQ(s.LoopParams(s.side(1 - m)).obstacles.count, 0);
  }
  s.SelectCase(-1);  // out of range: nothing happens
  s.SelectCase(static_cast<int>(s.scene().cases.size()));
  EXPECT_EQ(s.current_case(), static_cast<int>(s.scene().cases.size()) - 1);
}

// The compare panel's toggle goes through the session: the ghost runs in that side's loop only, and stops.
TEST(SessionTest, TheCompareGhostRunsInItsSidesLoopOnceAskedAndStops) {
  Session s(Bare());
  Recorded r;
  s.Start(Hooks(&r));
  Tick(s, 3);
  EXPECT_FALSE(s.side(kFiveBar).snap.compare);
  s.SetCompare(kFiveBar, true);
  EXPECT_TRUE(s.side(kFiveBar).compare);
  Tick(s, 3);
  EXPECT_TRUE(s.side(kFiveBar).snap.compare);
  EXPECT_FALSE(s.side(kSerial).snap.compare);
  EXPECT_FALSE(s.side(kSerial).compare);
  s.SetCompare(kFiveBar, false);
  EXPECT_FALSE(s.side(kFiveBar).compare);
  Tick(s, 3);
  EXPECT_FALSE(s.side(kFiveBar).snap.compare);
}

}  // namespace
}  // namespace kinhaptics::gui
