// Tests gui/src/script.cpp: the scripted-input format parses, and each bad line names its line.
#include "script.h"

#include <gtest/gtest.h>

#include <stdexcept>

namespace kinhaptics::gui {
namespace {

TEST(ScriptTest, ParsesEveryVerb) {
  const auto steps = ParseScript(
      "# comment\n"
      "case serial close\n"
      "hover fivebar 0.05 0.2\n"
      "catch serial\n"
      "move serial 0.3 -0.1 1.5   # trailing comment\n"
      "\n"
      "release\nwait 0.25\nframes 4\nkey r\nmode fivebar 1 -1 1\nlayer aspects on\nset serial.l1 0.25\n"
      "load other.toml\n",
      "t.script");
  ASSERT_EQ(steps.size(), 12u);
  EXPECT_EQ(steps[0].verb, ScriptVerb::kCase);
  EXPECT_EQ(steps[0].mechanism, 0);
  EXPECT_EQ(steps[0].text, "close");
  EXPECT_EQ(steps[1].mechanism, 1);
  EXPECT_DOUBLE_EQ(steps[1].p_W.y(), 0.2);
  EXPECT_EQ(steps[3].verb, ScriptVerb::kMove);
  EXPECT_DOUBLE_EQ(steps[3].p_W.x(), 0.3);
  EXPECT_DOUBLE_EQ(steps[3].seconds, 1.5);
  EXPECT_EQ(steps[3].line, 5);
  EXPECT_EQ(steps[6].frames, 4);
  EXPECT_EQ(steps[8].ints, (std::vector<int>{1, -1, 1}));
  EXPECT_EQ(steps[9].value, "on");
  EXPECT_EQ(steps[10].text, "serial.l1");
  EXPECT_EQ(steps[11].verb, ScriptVerb::kLoad);
}

void ExpectError(const std::string& text, const std::string& needle) {
  try {
    ParseScript(text, "bad.script");
    ADD_FAILURE() << "no error for: " << text;
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

TEST(ScriptTest, BadLinesNameFileAndLine) {
  ExpectError("wait 1\njump 3\n", "bad.script:2: unknown command 'jump'");
  ExpectError("move serial 0.1 nan 1\n", "bad.script:1: expected a finite number");
  ExpectError("move serial 0.1 0.2\n", "usage: move MECH X Y SECONDS");
  ExpectError("catch robot\n", "expected mechanism serial or fivebar");
  ExpectError("wait -1\n", "SECONDS must be in [0, 60]");
  ExpectError("frames 2.5\n", "N must be a whole number");
  ExpectError("mode serial 2\n", "mode signs must be +1 or -1");
  ExpectError("mode fivebar 1\n", "fivebar mode takes two or three signs");
  ExpectError("layer index maybe\n", "expected on or off");
  ExpectError("key q\n", "key must be r, t, c, l, n, h or z");
  ExpectError("rotate 10\n", "usage: rotate DX DY");
  ExpectError("zoom 1000\n", "STEPS must be within -100..100");
  ExpectError("panels shut\n", "expected open, tour, serial, fivebar, device, evaluation, view or friction");
  ExpectError("case serial\n", "usage: case MECH NAME");
}

// Every bad line is refused when the script is read, before the window opens: unknown layers and keys too
// (they were found only when played), and waits, moves and frames that would keep the window for hours.
TEST(ScriptTest, EveryBadLineIsRefusedBeforePlaying) {
  ExpectError("layer heat on\n", "bad.script:1: no layer 'heat' (layers: reachable, index,");
  ExpectError("set serial.l9 1\n", "bad.script:1: no parameter 'serial.l9'");
  ExpectError("wait 1e9\n", "bad.script:1: SECONDS must be in [0, 60] (got 'wait 1e9')");
  ExpectError("move serial 0.1 0.2 1e9\n", "SECONDS must be in [0, 60]");
  ExpectError(
      "wait 50\nwait 50\nwait 50\nwait 50\nwait 50\nwait 50\nwait 50\nwait 50\nwait 50\nwait 50\nwait 50\nwait "
      "50\nwait 50\n",
      "bad.script:13: the script's waits and moves add up to more than 600 s");
  ExpectError("frames 100000\n", "N must be a whole number in [0, 10000]");
  ExpectError("frames 6000\nframes 6000\n", "bad.script:2: the script's frames add up to more than 10000");
  ExpectError("load \"unclosed.toml\n", "a quote is not closed");
  // A name before the table: the line says the key that replaced it.
  ExpectError("set serial.K 1500\n",
              "bad.script:1: 'serial.K' is no longer a key: use 'simulation.coupler.stiffness VALUE serial'");
  // What is valid still parses: every layer, the GUI's own keys, an index into a list.
  EXPECT_EQ(ParseScript("layer ghosts off\nlayer cases on\nset evaluation.results r.csv\nset serial.masses[1] 0.1\n"
                        "set fivebar.compare on\nset simulation.coupler.stiffness 1500 serial\n",
                        "ok.script")
                .size(),
            6u);
}

// A `set` value is checked against its row of the parameter table when the script is read (its form and the
// row's own range), with the line, the key and the value as typed; values that depend on other parameters
// are left to the line's play.
TEST(ScriptTest, SetValuesAreCheckedAgainstTheParameterTableBeforePlaying) {
  ExpectError("set serial.l1 -0.25\n",
              "bad.script:1: serial.l1: expected > 0 and <= 10 [m], got '-0.25' (got 'set serial.l1 -0.25')");
  ExpectError("wait 1\nset serial.l1 abc\n", "bad.script:2: serial.l1: expected a number, got 'abc'");
  ExpectError("set simulation.dt 1e-6\n", "simulation.dt: expected [1e-5, 0.01] [s], got '1e-6'");
  ExpectError("set simulation.dt 0.05\n", "simulation.dt: expected [1e-5, 0.01] [s], got '0.05'");
  ExpectError("set simulation.coupler.stiffness 0 serial\n",
              "simulation.coupler.stiffness: expected > 0 [N/m], got '0'");
  ExpectError("set simulation.coupler.damping -1\n", "simulation.coupler.damping: expected >= 0 [N*s/m], got '-1'");
  ExpectError("set simulation.friction.f1 1.5\n", "simulation.friction.f1: expected (0, 1] [-], got '1.5'");
  ExpectError("set simulation.friction.f2 1\n", "simulation.friction.f2: expected [0, f1) [-], got '1'");
  ExpectError("set simulation.behaviour fast\n", "got 'fast'");
  ExpectError("set fivebar.theta1_limits 1.0,-1.0\n", "fivebar.theta1_limits: expected [min, max], min < max");
  ExpectError("set fivebar.theta1_limits -4,4\n", "got '-4,4'");
  ExpectError("set serial.theta2_limits 1.0\n", "serial.theta2_limits: expected MIN,MAX [rad] or off, got '1.0'");
  ExpectError("set serial.masses[1] 0\n", "serial.masses[1]: expected each > 0 [kg], got '0'");
  ExpectError("set fivebar.masses 0.1,0.1,-0.1,0.1\n",
              "fivebar.masses: expected each > 0 [kg], got '0.1,0.1,-0.1,0.1'");
  ExpectError("set fivebar.masses 0.1,0.1\n", "fivebar.masses: expected 4 masses");
  ExpectError("set serial.joint_damping nan\n", "serial.joint_damping: expected a number, got 'nan'");
  // Valid values of every check parse; f2 = 0.6 is kept for its play (it needs f1 above it, set before).
  EXPECT_EQ(ParseScript(
                "set simulation.dt 1e-5\nset simulation.dt 0.01\nset serial.l1 0.25\n"
                "set simulation.coupler.damping 0\nset simulation.friction.f1 1\nset simulation.friction.f2 0.6\n"
                "set serial.theta1_limits -1.5,1.0\nset serial.theta1_limits off\nset fivebar.masses 0.1,0.1,0.1,0.1\n"
                "set serial.masses[0] 0.05\nset simulation.behaviour dynamic\n",
                "ok.script")
                .size(),
            11u);
}

// A path with a space is given in double quotes.
TEST(ScriptTest, QuotedWordsKeepTheirSpaces) {
  const auto steps = ParseScript("load \"my scene.toml\"\nset evaluation.participant \"p 07 \"\"x\"\"\"\n", "q.script");
  ASSERT_EQ(steps.size(), 2u);
  EXPECT_EQ(steps[0].text, "my scene.toml");
  EXPECT_EQ(steps[1].value, "p 07 \"x\"");
}

TEST(ScriptTest, MissingFileIsAnInputError) {
  EXPECT_THROW(LoadScript("/nonexistent/dir/x.script"), std::invalid_argument);
}

// Found by fuzz_script: a zoom out was stored as a negative duration. The steps go in a field of their own
// and every duration stays >= 0.
TEST(ScriptTest, ZoomOutIsStepsNotANegativeDuration) {
  const auto steps = ParseScript("zoom -5\nzoom 2.5\n", "zoom.script");
  ASSERT_EQ(steps.size(), 2u);
  EXPECT_EQ(steps[0].verb, ScriptVerb::kZoom);
  EXPECT_EQ(steps[0].zoom_steps, -5.0);
  EXPECT_EQ(steps[0].seconds, 0.0);
  EXPECT_EQ(steps[1].zoom_steps, 2.5);
}

}  // namespace
}  // namespace kinhaptics::gui
