// Checks the GUI's screenshots (made by ctest under xvfb-run) of the devices and the trials: the evaluation's
// results file, the compare ghost's two trials, an abandoned trial, the stylus (found, dropped, reconnected,
// on the five-bar), the fitted friction and a force pause. Read as screenshot_test.cpp reads its shots.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "shot_check.h"

namespace {

using namespace shot_check;

// The comma-separated fields of the one row of a results file (the header, a schema line and the columns,
// then exactly one row), or nothing.
std::vector<std::string> OnlyResultsRow(const std::string& path) {
  std::ifstream f(path);
  std::vector<std::string> lines;
  for (std::string line; std::getline(f, line);) lines.push_back(line);
  if (lines.size() != 3 || lines[0].rfind("#kinhaptics-results schema=", 0) != 0 ||
      lines[1].rfind("timestamp,participant,scene,case,", 0) != 0) {
    ADD_FAILURE() << path << ": expected the header and one row, got " << lines.size() << " lines";
    return {};
  }
  std::vector<std::string> cols;
  std::stringstream row(lines[2]);
  for (std::string c; std::getline(row, c, ',');) cols.push_back(c);
  return cols;
}

// The evaluation script: the foreign file was refused with its reason on screen, the command line's results
// file kept, and the trial it drove landed there as one row with the script's participant label.
TEST(Evaluation, ForeignResultsFileRefusedAndTheTrialRecordedWhereTheCommandLineSaid) {
  const Shot s = Load("evaluation");
  const std::string results = s.status["results_path"].get<std::string>();
  EXPECT_EQ(results.substr(results.rfind('/') + 1), "evaluation_results.csv");
  EXPECT_EQ(s.status["participant"].get<std::string>(), "p07");
  bool refused = false;
  for (const auto& e : s.status["errors"]) {
    refused |= e.get<std::string>().find("foreign.csv:1: not a kinhaptics results file") != std::string::npos;
  }
  EXPECT_TRUE(refused) << s.status["errors"].dump();
  EXPECT_EQ(s.status["trials_recorded"].get<int>(), 1);

  // timestamp,participant,scene,case,mechanism,device,force_feedback,behaviour,reached,...
  const std::vector<std::string> cols = OnlyResultsRow(results);
  ASSERT_GE(cols.size(), 9u) << "no single results row in " << results;
  EXPECT_EQ(cols[1], "p07");
  EXPECT_EQ(cols[3], "smooth");
  EXPECT_EQ(cols[4], "serial");
  EXPECT_EQ(cols[5], "mouse");
  EXPECT_EQ(cols[8], "1") << "the drag did not reach the target";
}

// The compare ghost during the five-bar flick: on, kinematic against the lesson's dynamic five-bar, which
// went through the parallel singularity (assembly -1) while the ghost stayed at the wall (assembly +1), the
// distance between them labelled next to the ghost, and the trial recorded in both behaviours.
TEST(CompareGhost, OtherBehaviourDrawnApartAndBothTrialsRecorded) {
  const Shot s = Load("compare");
  const json& c = s.status["mechanisms"]["fivebar"]["compare"];
  ASSERT_TRUE(c["on"].get<bool>()) << c.dump();
  EXPECT_EQ(c["behaviour"].get<std::string>(), "kinematic");
  EXPECT_EQ(c["assembly"].get<int>(), -1);
  EXPECT_EQ(c["ghost_assembly"].get<int>(), 1);
  EXPECT_GT(c["distance_m"].get<double>(), 0.02);  // measured: 48 mm, the ghost held at the wall
  EXPECT_TRUE(s.status["errors"].empty()) << s.status["errors"].dump();
  // The label's text colour (115, 230, 255) left of and above the ghost's end-effector.
  const double gx = c["ghost_px"][0].get<double>(), gy = c["ghost_px"][1].get<double>();
  const Rect label{static_cast<int>(gx) - 260, static_cast<int>(gy) - 50, static_cast<int>(gx), static_cast<int>(gy)};
  EXPECT_GE(Count(s, label, [](Rgb p) { return Near(p, {115, 230, 255}, 40); }), 20) << "no ghost label";

  std::ifstream f(s.status["results_path"].get<std::string>());
  std::vector<std::vector<std::string>> rows;
  for (std::string line; std::getline(f, line);) {
    std::vector<std::string> cols;
    std::stringstream row(line);
    for (std::string col; std::getline(row, col, ',');) cols.push_back(col);
    if (cols.size() >= 9 && cols[0] != "timestamp") rows.push_back(cols);
  }
  ASSERT_EQ(rows.size(), 2u) << "expected the user's trial and the ghost's";
  // timestamp,participant,scene,case,mechanism,device,force_feedback,behaviour,reached,...
  EXPECT_EQ(rows[0][3], "flick");
  EXPECT_EQ(rows[0][7], "dynamic");
  EXPECT_EQ(rows[0][8], "1");
  EXPECT_EQ(rows[1][3], "flick");
  EXPECT_EQ(rows[1][7], "kinematic");
  EXPECT_EQ(rows[1][8], "0");  // the ghost never got past the wall
}

// A case change while a trial runs ends it as a row "not reached", and says so.
TEST(AbandonedTrial, RecordedAsNotReachedWithTheReason) {
  const Shot s = Load("abandoned");
  EXPECT_EQ(s.status["trials_recorded"].get<int>(), 1);
  EXPECT_EQ(s.status["trials_abandoned"].get<int>(), 1);
  const std::string why = s.status["trial_abandoned"].get<std::string>();
  EXPECT_NE(why.find("the case was changed"), std::string::npos) << why;
  const std::vector<std::string> cols = OnlyResultsRow(s.status["results_path"].get<std::string>());
  ASSERT_GE(cols.size(), 9u);
  EXPECT_EQ(cols[3], "smooth");
  EXPECT_EQ(cols[8], "0") << "recorded as reached";
  EXPECT_EQ(s.status["case"].get<std::string>(), "close");
}

// The stylus run (the stand-in HD library): found, driving the serial arm on the fitted workspace with its
// springs capped for the device, and the scripted catch-and-drag recorded as a reached trial of the stylus.
TEST(Stylus, FoundFittedCappedAndItsTrialRecorded) {
  const Shot s = Load("stylus");
  const json& st = s.status["stylus"];
  ASSERT_TRUE(st["found"].get<bool>()) << st.dump();
  EXPECT_EQ(st["side"].get<std::string>(), "serial");
  EXPECT_EQ(st["loop_device"].get<std::string>(), "stylus");
  // The device (160 x 120 mm) covers the serial arm's map box, 2.1 (l1 + l2) = 0.735 m square: 0.735 / 0.12.
  EXPECT_NEAR(st["scale"].get<double>(), 0.735 / 0.12, 1e-9);
  // Felt at the device: the springs at most half its 1260 N/m.
  const double cap = st["max_scene_stiffness"].get<double>();
  EXPECT_NEAR(cap * st["scale"].get<double>(), 630.0, 1e-6);
  EXPECT_NEAR(st["loop_coupler_stiffness"].get<double>(), cap, 1e-9);
  EXPECT_LE(st["loop_friction_stiffness"].get<double>(), cap + 1e-9);
  // Held 0.1 m beyond the stretched arm for over a second: the capped coupler asks for ~10 N; the device gets
  // its continuous force at most (0.88 N, after 0.2 s of peak), pulling the hand back inwards (-y mostly).
  const json& force = st["f_D_sent"];
  for (const auto& c : force) ASSERT_TRUE(std::isfinite(c.get<double>()));
  const double fx = force[0].get<double>(), fy = force[1].get<double>();
  EXPECT_GT(std::hypot(fx, fy), 0.5) << force.dump();
  EXPECT_LE(std::hypot(fx, fy), 0.88 + 1e-9) << force.dump();
  EXPECT_LT(fy, 0.0) << force.dump();
  EXPECT_TRUE(s.status["errors"].empty()) << s.status["errors"].dump();

  const std::string results = s.status["results_path"].get<std::string>();
  const std::vector<std::string> cols = OnlyResultsRow(results);
  ASSERT_GE(cols.size(), 9u) << "no single results row in " << results << ": the stylus trial was not recorded";
  EXPECT_EQ(cols[1], "stylus-test");
  EXPECT_EQ(cols[3], "smooth");
  EXPECT_EQ(cols[5], "stylus");
  EXPECT_EQ(cols[8], "1") << "the stylus drag did not reach the target";
}

// The stylus dropped mid-drag: the reason is on screen (banner and panel), the serial arm is back on the mouse,
// nothing is sent to the device any more, and the program went on to write its screenshot (ctest saw exit 0).
TEST(StylusDrop, SaidOnScreenFellBackToTheMouseWithZeroForce) {
  const Shot s = Load("stylus_drop");
  const json& st = s.status["stylus"];
  ASSERT_TRUE(st["found"].get<bool>()) << st.dump();
  EXPECT_EQ(st["loop_device"].get<std::string>(), "mouse");
  for (const auto& c : st["f_D_sent"]) EXPECT_EQ(c.get<double>(), 0.0) << st.dump();
  bool said = false;
  for (const auto& e : s.status["errors"]) {
    const std::string text = e.get<std::string>();
    said |= text.rfind("serial arm: ", 0) == 0 && text.find("mouse") != std::string::npos;
  }
  EXPECT_TRUE(said) << s.status["errors"].dump();
  // The banner: a dark red box at the top left of the view.
  const Rect v = View(s);
  const int red = Count(s, {v.x0 + 10, v.y0 + 10, v.x0 + 400, v.y0 + 40},
                        [](const Rgb& c) { return c.r > 120 && c.r < 180 && c.g < 50 && c.b < 50; });
  EXPECT_GT(red, 2000) << "no banner at the top of the view";
  // The trial the drop interrupted measures the fault, not the person: not recorded.
  EXPECT_EQ(s.status["trials_recorded"].get<int>(), 0);
  EXPECT_NE(s.status["trial_abandoned"].get<std::string>().find("the device failed"), std::string::npos)
      << s.status["trial_abandoned"].dump();
}

// After the drop, a reconnect gives the serial arm its stylus back and clears the banner.
TEST(StylusReconnect, BackOnTheStylusWithNoErrorShown) {
  const Shot s = Load("stylus_reconnect");
  const json& st = s.status["stylus"];
  ASSERT_TRUE(st["found"].get<bool>()) << st.dump();
  EXPECT_EQ(st["loop_device"].get<std::string>(), "stylus") << st.dump();
  EXPECT_TRUE(s.status["errors"].empty()) << s.status["errors"].dump();
}

// The stylus on the five-bar: its loop drives it on the five-bar's fit (the map box of the default five-bar,
// 2.1 x 0.28 m = 0.588 m wide, over the device's 0.12 m height) with the springs capped for the device.
TEST(StylusOnTheFiveBar, FittedAndCappedForTheFiveBar) {
  const Shot s = Load("stylus_fivebar");
  const json& st = s.status["stylus"];
  ASSERT_TRUE(st["found"].get<bool>()) << st.dump();
  EXPECT_EQ(st["side"].get<std::string>(), "fivebar");
  EXPECT_EQ(st["loop_device"].get<std::string>(), "stylus");
  EXPECT_NEAR(st["scale"].get<double>(), 0.588 / 0.12, 1e-9);
  const double cap = st["max_scene_stiffness"].get<double>();
  EXPECT_NEAR(cap * st["scale"].get<double>(), 630.0, 1e-6);
  EXPECT_NEAR(st["loop_coupler_stiffness"].get<double>(), cap, 1e-9);
  EXPECT_TRUE(s.status["errors"].empty()) << s.status["errors"].dump();
}

// A scene whose c (1.5 N) is above 75 % of the stylus' 0.88 N continuous force. The Friction panel's
// line says which c is rendered and why, and the Device panel says the c fitted into each envelope: drawn
// whole inside the window at 1600 x 900 and at 1280 x 720 (the panels note each such line, by its text).
std::vector<json> NotedLines(const Shot& s, const std::string& part) {
  std::vector<json> found;
  for (const auto& p : s.status["panels"]) {
    if (p["name"].get<std::string>().find(part) != std::string::npos) found.push_back(p);
  }
  return found;
}

void ExpectLineInside(const Shot& s, const std::string& part, std::size_t at_least) {
  const std::vector<json> lines = NotedLines(s, part);
  ASSERT_GE(lines.size(), at_least) << "no line with '" << part << "' drawn: " << s.status["panels"].dump();
  for (const json& l : lines) {
    EXPECT_TRUE(l["inside"].get<bool>()) << l.dump();
    const json& r = l["rect"];
    EXPECT_LE(r[2].get<double>(), s.width) << l.dump();
    EXPECT_LE(r[3].get<double>(), s.height) << l.dump();
  }
}

TEST(FittedFriction, TheFrictionPanelSaysWhichCIsRenderedAndWhy) {
  for (const char* name : {"fitted_friction_1600x900", "fitted_friction_1280x720"}) {
    SCOPED_TRACE(name);
    const Shot s = Load(name);
    EXPECT_EQ(s.width, std::string(name).find("1280") != std::string::npos ? 1280 : 1600);
    EXPECT_EQ(s.status["stylus"]["loop_device"].get<std::string>(), "stylus") << s.status["stylus"].dump();
    ExpectLineInside(s, "rendered on the stylus: c = 1.5 N fitted to 0.66 N (75 % of the 0.88 N continuous force", 1);
    EXPECT_TRUE(s.status["errors"].empty()) << s.status["errors"].dump();
  }
}

TEST(FittedFriction, TheDevicePanelSaysTheFittedC) {
  for (const char* name : {"fitted_device_1600x900", "fitted_device_1280x720"}) {
    SCOPED_TRACE(name);
    const Shot s = Load(name);
    // The stylus' envelope for the serial arm; the five-bar is on the mouse, whose friction is pseudo-haptic
    // (the cursor's lag): no newtons are said for it.
    ExpectLineInside(s, "friction c 0.66 N (the scene's 1.50 N fitted into the envelope)", 1);
  }
}

// A force error held when the shot is taken: the forces are paused, said in a banner at the top of the view
// and in the Device panel, and the stylus still drives the serial arm. With the error cleared before the
// shot, the forces resumed: the banner is gone, the stylus stayed.
int BannerPixels(const Shot& s) {
  const Rect v = View(s);
  return Count(s, {v.x0 + 10, v.y0 + 10, v.x0 + 400, v.y0 + 40},
               [](const Rgb& c) { return c.r > 120 && c.r < 180 && c.g < 50 && c.b < 50; });
}

TEST(ForcePause, ShownWhilePausedWithTheStylusKept) {
  const Shot s = Load("force_paused");
  const json& st = s.status["stylus"];
  ASSERT_TRUE(st["found"].get<bool>()) << st.dump();
  EXPECT_EQ(st["loop_device"].get<std::string>(), "stylus") << st.dump();
  EXPECT_TRUE(st["forces_paused"].get<bool>()) << st.dump();
  const std::string notice = st["notice"].get<std::string>();
  EXPECT_NE(notice.find("forces paused until it clears (the stylus stays)"), std::string::npos) << notice;
  for (const auto& c : st["f_D_sent"]) EXPECT_EQ(c.get<double>(), 0.0) << st.dump();
  EXPECT_GT(BannerPixels(s), 2000) << "no banner at the top of the view";
  ExpectLineInside(s, "forces paused until it clears", 1);
}

TEST(ForcePause, GoneWhenTheForcesResumeWithTheStylusKept) {
  const Shot s = Load("force_resumed");
  const json& st = s.status["stylus"];
  ASSERT_TRUE(st["found"].get<bool>()) << st.dump();
  EXPECT_EQ(st["loop_device"].get<std::string>(), "stylus") << st.dump();
  EXPECT_FALSE(st["forces_paused"].get<bool>()) << st.dump();
  // The latest notice is the resume: the pause did happen, and it ended.
  const std::string notice = st["notice"].get<std::string>();
  EXPECT_NE(notice.find("force error cleared, forces ramp back in"), std::string::npos) << notice;
  EXPECT_LT(BannerPixels(s), 50) << "a banner is still shown";
  EXPECT_TRUE(s.status["errors"].empty()) << s.status["errors"].dump();
}

}  // namespace
