// Tests gui/src/script_player.cpp without a window: a fake target records what the steps do to it.
#include "script_player.h"

#include <gtest/gtest.h>

#include <map>

namespace kinhaptics::gui {
namespace {

struct FakeTarget final : ScriptTarget {
  std::vector<ScriptKnot> knots;
  Eigen::Vector2d e[2] = {{0.1, 0.2}, {-0.05, 0.3}};
  std::string keys, panels, loaded;
  double rotated_x = 0, rotated_y = 0, zoomed = 0;
  std::vector<std::pair<int, std::string>> cases{{0, "close"}, {1, "far"}};
  int selected = -2;
  mechanisms::Mode modes[2];
  int mode_sends = 0;
  std::map<std::string, bool> layers{{"aspects", false}, {"legend", true}};
  int tours = 0;
  int tour_frames_left = 0;
  std::vector<std::string> sets;

  void PointerKnot(const ScriptKnot& k) override { knots.push_back(k); }
  Eigen::Vector2d EndEffector(int m) const override { return e[m]; }
  void Key(char k) override { keys += k; }
  void RotateView(double dx, double dy) override { rotated_x += dx, rotated_y += dy; }
  void ZoomView(double s) override { zoomed += s; }
  bool SelectCase(int m, const std::string& name) override {
    selected = -1;
    for (std::size_t i = 0; i < cases.size(); ++i) {
      if (cases[i].first == m && cases[i].second == name) selected = static_cast<int>(i);
    }
    return selected >= 0;
  }
  mechanisms::Mode mode(int m) const override { return modes[m]; }
  void SendMode(int m, const mechanisms::Mode& mode) override {
    modes[m] = mode;
    ++mode_sends;
  }
  bool SetLayer(const std::string& name, bool on) override {
    auto it = layers.find(name);
    if (it == layers.end()) return false;
    it->second = on;
    return true;
  }
  void ShowPanels(const std::string& what) override { panels += what + ";"; }
  void StartTour() override {
    ++tours;
    tour_frames_left = 3;
  }
  bool TourActive() const override { return tour_frames_left > 0; }
  void LoadScene(const std::string& path) override { loaded = path; }
  std::optional<std::string> SetParameter(const std::string& key, const std::string& value, int linkage) override {
    sets.push_back(key + "=" + value + "@" + std::to_string(linkage));
    if (key == "serial.nope") return std::string("unknown parameter 'serial.nope'");
    return std::nullopt;
  }
};

ScriptPlayer Play(const std::string& text) {
  ScriptPlayer player;
  player.Load(ParseScript(text, "t.script"));
  return player;
}

TEST(ScriptPlayerTest, EmptyIsDone) {
  ScriptPlayer player;
  EXPECT_TRUE(player.Done());
  FakeTarget t;
  player.Step(0, 0, t);
  EXPECT_TRUE(t.knots.empty());  // nothing touched
  EXPECT_TRUE(player.error().empty());
}

TEST(ScriptPlayerTest, HoverCatchMoveReleaseDriveThePointer) {
  ScriptPlayer player = Play("hover serial 0.3 0.1\ncatch serial\nmove serial 0.3 0.4 1.0\nrelease\n");
  FakeTarget t;
  player.Step(10.0, 0, t);  // hover, catch at E, the move from E: its end is a knot at 11.0
  EXPECT_FALSE(player.Done());
  ScriptPointer p = player.PointerAt(10.0);
  EXPECT_TRUE(p.valid);
  EXPECT_TRUE(p.pressed);
  EXPECT_EQ(p.mechanism, 0);
  EXPECT_DOUBLE_EQ(p.p_W.x(), 0.1);  // E, not the hovered point
  EXPECT_DOUBLE_EQ(p.p_W.y(), 0.2);
  ASSERT_FALSE(t.knots.empty());
  EXPECT_DOUBLE_EQ(t.knots.back().t, 11.0);
  EXPECT_TRUE(t.knots.back().glide);
  player.Step(10.5, 1, t);  // half way from E (0.1, 0.2) to (0.3, 0.4)
  p = player.PointerAt(10.5);
  EXPECT_NEAR(p.p_W.x(), 0.2, 1e-12);
  EXPECT_NEAR(p.p_W.y(), 0.3, 1e-12);
  EXPECT_TRUE(p.pressed);
  player.Step(11.0, 2, t);  // at the end; release follows in the same frame
  EXPECT_TRUE(player.Done());
  p = player.PointerAt(11.0);
  EXPECT_NEAR(p.p_W.x(), 0.3, 1e-12);
  EXPECT_NEAR(p.p_W.y(), 0.4, 1e-12);
  EXPECT_FALSE(p.pressed);
  EXPECT_TRUE(p.valid);
}

TEST(ScriptPlayerTest, MoveOntoTheOtherMechanismJumpsThere) {
  ScriptPlayer player = Play("hover serial 0.3 0.1\nmove fivebar 0.0 0.25 2\n");
  FakeTarget t;
  player.Step(0, 0, t);
  ASSERT_EQ(t.knots.size(), 2u);
  EXPECT_EQ(t.knots[1].pointer.mechanism, 1);
  EXPECT_DOUBLE_EQ(t.knots[1].pointer.p_W.y(), 0.25);  // no glide across from the serial arm's W
  EXPECT_FALSE(t.knots[1].glide);
  EXPECT_FALSE(player.Done());
}

// The timeline: a move lasts its seconds from where the step before it was due, whichever frames run it;
// the pointer's steps are given ahead by the lookahead, the others wait for the clock.
TEST(ScriptPlayerTest, TimelineDoesNotDependOnTheFrames) {
  const std::string text = "catch serial\nmove serial 0.3 0.4 1.0\nwait 0.5\nrelease\nkey r\n";
  auto knot_times = [&](const std::vector<double>& frames) {
    ScriptPlayer player = Play(text);
    player.SetLookahead(0.5);
    FakeTarget t;
    for (std::size_t f = 0; f < frames.size(); ++f) player.Step(frames[f], static_cast<int>(f), t);
    std::vector<double> times;
    for (const ScriptKnot& k : t.knots) times.push_back(k.t);
    return std::make_pair(times, t.keys);
  };
  std::vector<double> fast, slow;
  for (int i = 0; i <= 120; ++i) fast.push_back(i / 60.0);
  for (int i = 0; i <= 16; ++i) slow.push_back(i / 8.0);
  const auto [fast_knots, fast_keys] = knot_times(fast);
  const auto [slow_knots, slow_keys] = knot_times(slow);
  EXPECT_EQ(fast_knots, slow_knots);
  ASSERT_EQ(fast_knots.size(), 4u);  // the catch, the move's start and end, the release
  EXPECT_DOUBLE_EQ(fast_knots[2], 1.0);
  EXPECT_DOUBLE_EQ(fast_knots[3], 1.5);
  EXPECT_EQ(fast_keys, "r");
  EXPECT_EQ(slow_keys, "r");
  // The key waits for the clock: not run at 1.0 + lookahead, only once the clock is at 1.5.
  ScriptPlayer player = Play(text);
  player.SetLookahead(0.5);
  FakeTarget t;
  player.Step(0.0, 0, t);
  player.Step(1.2, 1, t);
  EXPECT_EQ(t.knots.size(), 4u);  // the release (due at 1.5) is given ahead
  EXPECT_EQ(t.keys, "");
  EXPECT_FALSE(player.Done());
  player.Step(1.5, 2, t);
  EXPECT_EQ(t.keys, "r");
  EXPECT_TRUE(player.Done());
}

TEST(ScriptPlayerTest, WaitAndFramesHoldTheSteps) {
  ScriptPlayer player = Play("wait 0.5\nframes 2\nkey r\n");
  FakeTarget t;
  player.Step(1.0, 0, t);
  player.Step(1.4, 1, t);
  EXPECT_EQ(t.keys, "");
  player.Step(1.5, 2, t);  // the wait ends; frames 2 starts in frame 2
  player.Step(1.6, 3, t);
  EXPECT_EQ(t.keys, "");
  player.Step(1.7, 4, t);
  EXPECT_EQ(t.keys, "r");
  EXPECT_TRUE(player.Done());
}

TEST(ScriptPlayerTest, ViewKeysModesAndScene) {
  ScriptPlayer player = Play(
      "key t\nrotate 12 -3\nzoom 2\nzoom -0.5\nmode serial -1\nmode fivebar -1 1 -1\nmode fivebar 1 1\n"
      "load other.toml\npanels open\npanels device\n");
  FakeTarget t;
  t.modes[1].assembly = 1;
  player.Step(0, 0, t);
  EXPECT_TRUE(player.Done());
  EXPECT_EQ(t.keys, "t");
  EXPECT_DOUBLE_EQ(t.rotated_x, 12);
  EXPECT_DOUBLE_EQ(t.rotated_y, -3);
  EXPECT_DOUBLE_EQ(t.zoomed, 1.5);
  EXPECT_EQ(t.modes[0].posture, -1);
  EXPECT_EQ(t.mode_sends, 3);
  EXPECT_EQ(t.modes[1].working.s1, 1);
  EXPECT_EQ(t.modes[1].working.s2, 1);
  EXPECT_EQ(t.modes[1].assembly, 0);  // none given: the one the working mode has at E (Session::SendMode)
  EXPECT_EQ(t.loaded, "other.toml");
  EXPECT_EQ(t.panels, "open;device;");
}

TEST(ScriptPlayerTest, TourLastsUntilTheTargetEndsIt) {
  ScriptPlayer player = Play("panels tour\nkey h\n");
  FakeTarget t;
  for (int f = 0; f < 3; ++f) {
    player.Step(f * 0.1, f, t);
    EXPECT_EQ(t.keys, "") << f;
    --t.tour_frames_left;  // the panels step the tour a frame
  }
  player.Step(0.3, 3, t);
  EXPECT_EQ(t.tours, 1);  // started once, on the step's first frame
  EXPECT_EQ(t.keys, "h");
  EXPECT_TRUE(player.Done());
}

TEST(ScriptPlayerTest, BadCaseLayerAndSetNameTheirLine) {
  FakeTarget t;
  ScriptPlayer cases = Play("case fivebar far\ncase serial far\n");
  cases.Step(0, 0, t);
  EXPECT_EQ(t.selected, -1);  // the unknown case leaves none selected
  EXPECT_EQ(cases.error(), "script line 2: no case 'far'");
  // The parser refuses an unknown layer or key before the window opens (ScriptTest); a target that lacks
  // one at play time still names the line. The steps are made from valid lines, then renamed.
  std::vector<ScriptStep> layer_steps = ParseScript("layer aspects on\n\nlayer index on\n", "t.script");
  layer_steps[1].text = "shadows";
  ScriptPlayer layers;
  layers.Load(layer_steps);
  layers.Step(0, 0, t);
  EXPECT_TRUE(t.layers["aspects"]);
  EXPECT_EQ(layers.error(), "script line 3: no layer 'shadows'");
  std::vector<ScriptStep> set_steps =
      ParseScript("set serial.l1 0.25\nset simulation.dt 0.001 fivebar\nset serial.l2 1\n", "t.script");
  set_steps[2].text = "serial.nope";
  ScriptPlayer sets;
  sets.Load(set_steps);
  sets.Step(0, 0, t);
  ASSERT_EQ(t.sets.size(), 3u);
  EXPECT_EQ(t.sets[0], "serial.l1=0.25@-1");
  EXPECT_EQ(t.sets[1], "simulation.dt=0.001@1");
  EXPECT_EQ(sets.error(), "script line 3: unknown parameter 'serial.nope'");
}

}  // namespace
}  // namespace kinhaptics::gui
