// Checks the GUI's screenshots (made by ctest under xvfb-run) of the view and the panels: both linkages
// drawn, the index colour map, the cursor's colour and size cue in a singular and a safe drag, the coloured
// trajectory, a broken scene, the legends, the layout, labels, undo and the modes (the devices' and the
// trials' shots: device_screenshot_test.cpp).
// The PNG is the evidence; the status JSON written beside it only says where to look (view rectangle,
// cursor centre, trajectory sample points) and which colours the program meant to draw.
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

TEST(DefaultScreenshot, HasTheWindowSize) {
  const Shot s = Load("default");
  EXPECT_EQ(s.width, 1600);
  EXPECT_EQ(s.height, 900);
}

TEST(DefaultScreenshot, BothMechanismsDrawnSideBySide) { ExpectBothMechanismsDrawn(Load("default")); }

TEST(DefaultScreenshot, IndexColourMapPresentUnderBothMechanisms) {
  const Shot s = Load("default");
  const Rect v = View(s);
  const int mid = (v.x0 + v.x1) / 2;
  // Each map covers 100 000 px or more of the view. Counted at the default scene: about 40 000 green pixels
  // on the serial side and 12 000 on the five-bar's (its safe region is small); red in the singular bands.
  constexpr int kMinGreen = 8000;
  constexpr int kMinRed = 1500;
  for (const Rect& half : {Rect{v.x0, v.y0, mid, v.y1}, Rect{mid, v.y0, v.x1, v.y1}}) {
    EXPECT_GE(Count(s, half, Greenish), kMinGreen) << "half starting at x = " << half.x0;
    EXPECT_GE(Count(s, half, Reddish), kMinRed) << "half starting at x = " << half.x0;
  }
}

// Nothing dragged: the drawn cursor does not replace the system pointer; and in screenshot mode the window
// hides the X pointer anyway (a pointer left over the window must not show in the picture, nor hover a
// widget into a tooltip).
TEST(DefaultScreenshot, SystemPointerHiddenInScreenshotModeAndNotReplacedWhenNotDragging) {
  const Shot s = Load("default");
  EXPECT_EQ(s.status["system_pointer"].get<std::string>(), "hidden");
  EXPECT_FALSE(s.status["cursor"]["hides_system_pointer"].get<bool>());
  EXPECT_FALSE(s.status["tooltip_shown"].get<bool>());
}

TEST(DefaultScreenshot, NoErrorShown) {
  const Shot s = Load("default");
  EXPECT_TRUE(s.status["errors"].empty()) << s.status["errors"].dump();
}

struct CursorReading {
  double radius_px = 0;
  Rgb centre{0, 0, 0};
  double base_radius_px = 0;
};

CursorReading ReadCursor(const Shot& s) {
  const json& c = s.status["cursor"];
  EXPECT_TRUE(c["visible"].get<bool>());
  EXPECT_TRUE(c["caught"].get<bool>()) << "the script's drag did not catch the end-effector";
  EXPECT_TRUE(c["hides_system_pointer"].get<bool>()) << "the drawn cursor replaces the system pointer";
  EXPECT_EQ(s.status["system_pointer"].get<std::string>(), "hidden") << "the window's pointer is not hidden";
  CursorReading r;
  r.base_radius_px = c["base_radius_px"].get<double>();
  r.radius_px = MeasuredCursorRadius(s, c["px"][0].get<double>(), c["px"][1].get<double>(), &r.centre);
  return r;
}

TEST(SingularDrag, CursorIsRedAndAboutTwiceTheBaseSize) {
  const Shot s = Load("singular");
  const CursorReading c = ReadCursor(s);
  EXPECT_TRUE(Reddish(c.centre)) << "centre colour " << c.centre.r << "," << c.centre.g << "," << c.centre.b;
  // Definer near 0 at the stretched arm: the radius is close to 2x the base (1.7x leaves room for d > 0).
  EXPECT_GE(c.radius_px, 1.7 * c.base_radius_px) << "measured radius " << c.radius_px;
  EXPECT_LE(c.radius_px, 2.2 * c.base_radius_px) << "measured radius " << c.radius_px;
}

// The trajectory samples' pixels carry their definer's cue colour, and the drag into the singularity shows
// both ends of the scale.
void ExpectTrajectoryColoured(const Shot& s, bool expect_red) {
  const json& pts = s.status["trajectory"]["serial"];
  ASSERT_GE(pts.size(), 5u) << "no trajectory recorded";
  const Rect v = View(s);
  int matched = 0, green = 0, red = 0, checked = 0;
  for (const json& p : pts) {
    const int x = static_cast<int>(std::lround(p["px"][0].get<double>()));
    const int y = static_cast<int>(std::lround(p["px"][1].get<double>()));
    if (x < v.x0 || y < v.y0 || x >= v.x1 || y >= v.y1) continue;
    ++checked;
    const Rgb want = FromJson(p["rgb"]);
    const Rgb got = s.At(x, y);
    if (Near(got, want, kExactTolerance)) {
      ++matched;
      green += Greenish(got) ? 1 : 0;
      red += Reddish(got) ? 1 : 0;
    }
  }
  // The linkage and the cursor cover some samples (E's last points lie under the cursor); half must show.
  EXPECT_GE(2 * matched, checked) << matched << " of " << checked << " trajectory samples have their colour";
  EXPECT_GE(green, 1) << "no green trajectory pixels";
  if (expect_red) {
    EXPECT_GE(red, 1) << "no red trajectory pixels near the singularity";
  }
}

TEST(SingularDrag, TrajectoryRunsFromGreenToRed) { ExpectTrajectoryColoured(Load("singular"), true); }
TEST(SingularDrag, BothMechanismsStillDrawn) { ExpectBothMechanismsDrawn(Load("singular")); }

TEST(SafeDrag, CursorIsGreenAndNearTheBaseSize) {
  const Shot s = Load("safe");
  const CursorReading c = ReadCursor(s);
  EXPECT_TRUE(Greenish(c.centre)) << "centre colour " << c.centre.r << "," << c.centre.g << "," << c.centre.b;
  EXPECT_LE(c.radius_px, 1.3 * c.base_radius_px) << "measured radius " << c.radius_px;
  EXPECT_GE(c.radius_px, 0.8 * c.base_radius_px) << "measured radius " << c.radius_px;
}

TEST(SafeDrag, TrajectoryIsGreen) { ExpectTrajectoryColoured(Load("safe"), false); }

TEST(CursorCue, SingularCursorIsLargerThanSafeCursor) {
  const CursorReading singular = ReadCursor(Load("singular"));
  const CursorReading safe = ReadCursor(Load("safe"));
  EXPECT_GE(singular.radius_px, 1.5 * safe.radius_px);
}

void ExpectBrokenSceneShown(const Shot& s) {
  const json& errors = s.status["errors"];
  ASSERT_EQ(errors.size(), 1u) << errors.dump();
  const std::string e = errors[0].get<std::string>();
  EXPECT_NE(e.find("broken.toml:"), std::string::npos) << e;  // FILE:LINE:COL
  EXPECT_NE(e.find("serial.l1"), std::string::npos) << e;     // the field
  // The error banner (a filled rectangle of colour 150, 20, 25) at the top-left of the view.
  constexpr int kMinBannerPixels = 3000;  // one text line over a few hundred pixels
  const Rect v = View(s);
  EXPECT_GE(Count(s, {v.x0, v.y0, v.x1, v.y0 + 60},
                  [](Rgb c) {
                    return Near(c, {150, 20, 25}, 12);
                  }),
            kMinBannerPixels);
  // The app kept running on a valid scene: both linkages are still there.
  ExpectBothMechanismsDrawn(s);
}

TEST(BrokenScene, OnTheCommandLineShowsTheErrorAndRunsTheDefaultScene) {
  const Shot s = Load("broken_arg");
  ExpectBrokenSceneShown(s);
  EXPECT_EQ(s.status["scene"].get<std::string>(), "<default>");
}

TEST(BrokenScene, LoadedLaterShowsTheErrorAndKeepsTheSceneAndCase) {
  const Shot s = Load("broken_load");
  ExpectBrokenSceneShown(s);
  EXPECT_EQ(s.status["case"].get<std::string>(), "close");
  EXPECT_EQ(s.status["case_mechanism"].get<std::string>(), "serial");
}

// A script (saved with a BOM and CRLF) loads a scene that is valid TOML but dynamically unstable: the loader's
// error at the key is shown and the app keeps its scene and case (it once quit with exit 2).
TEST(BrokenScene, UnstableSceneLoadedByAScriptShowsTheErrorAndKeepsTheSceneAndCase) {
  const Shot s = Load("unstable_load");
  const json& errors = s.status["errors"];
  ASSERT_EQ(errors.size(), 1u) << errors.dump();
  const std::string e = errors[0].get<std::string>();
  EXPECT_NE(e.find("unstable.toml:8:25: simulation.coupler.stiffness: "), std::string::npos) << e;
  EXPECT_NE(e.find("is unstable"), std::string::npos) << e;
  EXPECT_EQ(s.status["scene"].get<std::string>(), "<default>");
  EXPECT_EQ(s.status["case"].get<std::string>(), "close");  // the script's first line ran: the BOM was dropped
  ExpectBothMechanismsDrawn(s);
}

// Each mechanism's legend lists exactly the layers shown that apply to it, in the table's
// order, and the picture has the box with the ramp (always: the cursor and trajectory wear its colours
// whatever the layers) and the dashed cyan of the joint limits only when they are shown.
void ExpectLegendOfTheLayersShown(const Shot& s) {
  const json& layers = s.status["layers"];
  for (const char* m : {"serial", "fivebar"}) {
    const bool fivebar = std::string(m) == "fivebar";
    const bool limits = s.status["mechanisms"][m]["has_limits"].get<bool>();
    json want = json::array();
    for (const char* l : {"index", "reachable", "singular", "limits", "aspects", "ghosts"}) {
      if (!layers[l].get<bool>()) continue;
      if (std::string(l) == "limits" && !limits) continue;
      if (std::string(l) == "ghosts" && !fivebar) continue;
      want.push_back(l);
    }
    EXPECT_EQ(s.status["legend"][m], want) << m;
    const json& r = s.status["legend_boxes"][m]["rect"];
    const Rect box{static_cast<int>(r[0].get<double>()), static_cast<int>(r[1].get<double>()),
                   static_cast<int>(r[2].get<double>()), static_cast<int>(r[3].get<double>())};
    ASSERT_GT(box.x1 - box.x0, 100) << m;
    ASSERT_GT(box.y1 - box.y0, 40) << m;
    const Rect v = View(s);
    EXPECT_TRUE(box.x0 >= v.x0 && box.y0 >= v.y0 && box.x1 <= v.x1 && box.y1 <= v.y1) << m << ": legend off the view";
    const int area = (box.x1 - box.x0) * (box.y1 - box.y0);
    // The box's dark ground (24, 26, 31) under the text: most of its area.
    EXPECT_GE(Count(s, box, [](Rgb c) { return Near(c, {24, 26, 31}, 6); }), area / 3) << m;
    // The ramp is there with the index map off too: the cursor and the trajectory still wear its colours.
    const int ramp_red = Count(s, box, Reddish), ramp_green = Count(s, box, Greenish);
    EXPECT_GE(ramp_red, 40) << m;
    EXPECT_GE(ramp_green, 40) << m;
    const int cyan = Count(s, box, [](Rgb c) { return Near(c, {51, 217, 255}, 20); });
    if (layers["limits"].get<bool>() && limits) {
      EXPECT_GE(cyan, 6) << m;
    } else {
      EXPECT_EQ(cyan, 0) << m;
    }
  }
  // The two boxes do not overlap.
  const json& a = s.status["legend_boxes"]["serial"]["rect"];
  const json& b = s.status["legend_boxes"]["fivebar"]["rect"];
  const bool apart = a[2].get<double>() <= b[0].get<double>() || b[2].get<double>() <= a[0].get<double>() ||
                     a[3].get<double>() <= b[1].get<double>() || b[3].get<double>() <= a[1].get<double>();
  EXPECT_TRUE(apart) << a.dump() << " " << b.dump();
}

TEST(Legend, DefaultLayersAt1600x900) { ExpectLegendOfTheLayersShown(Load("default")); }
TEST(Legend, DefaultLayersAt1280x720) {
  const Shot s = Load("default_720");
  EXPECT_EQ(s.width, 1280);
  EXPECT_EQ(s.height, 720);
  ExpectLegendOfTheLayersShown(s);
}
TEST(Legend, OtherLayersAt1600x900) {
  const Shot s = Load("layers_1600x900");
  EXPECT_TRUE(s.status["layers"]["aspects"].get<bool>());
  EXPECT_FALSE(s.status["layers"]["index"].get<bool>());
  ExpectLegendOfTheLayersShown(s);
}
TEST(Legend, OtherLayersAt1280x720) { ExpectLegendOfTheLayersShown(Load("layers_1280x720")); }

// Every panel header was seen wholly inside the window (the tour scrolls each tab from
// top to bottom with every header open), and no tab's widgets run past the window's right edge.
void ExpectEveryPanelReachable(const Shot& s) {
  const std::vector<std::pair<std::string, std::string>> want = {
      {"", "Study case"},
      {"Serial arm", "Parameters"},
      {"Serial arm", "Direct and inverse kinematics"},
      {"Serial arm", "Boundary definers and plots"},
      {"Serial arm", "Friction and force rendering"},
      {"Serial arm", "Posture / working mode / assembly mode"},
      {"Serial arm", "Behaviour and coupler"},
      {"Five-bar", "Parameters"},
      {"Five-bar", "Direct and inverse kinematics"},
      {"Five-bar", "Boundary definers and plots"},
      {"Five-bar", "Friction and force rendering"},
      {"Five-bar", "Posture / working mode / assembly mode"},
      {"Five-bar", "Behaviour and coupler"},
      {"Device", "Device"},
      {"Evaluation", "Evaluation"},
      {"View", "View and layers"},
      {"View", "Rates"}};
  const json& panels = s.status["panels"];
  for (const auto& [tab, name] : want) {
    bool found = false;
    for (const json& p : panels) {
      if (p["tab"].get<std::string>() != tab || p["name"].get<std::string>() != name) continue;
      found = true;
      EXPECT_TRUE(p["inside"].get<bool>()) << tab << "/" << name << " " << p.dump();
      const json& r = p["rect"];
      EXPECT_LE(r[2].get<double>(), s.width) << tab << "/" << name;
      EXPECT_LE(r[3].get<double>(), s.height) << tab << "/" << name;
    }
    EXPECT_TRUE(found) << tab << "/" << name << " never drawn";
  }
  const json& over = s.status["panel_overflow_px"];
  for (const char* tab : {"Serial arm", "Five-bar", "Device", "Evaluation", "View"}) {
    ASSERT_TRUE(over.contains(tab)) << tab << " never shown";
    EXPECT_LE(over[tab].get<double>(), 0.5) << tab << ": widgets run past the window's edge (clipped)";
  }
}

TEST(Layout, EveryPanelReachableAndNothingClippedAt1600x900) { ExpectEveryPanelReachable(Load("tour_1600x900")); }
TEST(Layout, EveryPanelReachableAndNothingClippedAt1280x720) { ExpectEveryPanelReachable(Load("tour_1280x720")); }

// In the close cases (obstacles between origin and target) both labels are readable: in
// each label's rectangle there are pixels of the label's colour and, around them, its dark outline, so the
// text differs from whatever lies under it (map, obstacle, link).
void ExpectCaseLabelsReadable(const Shot& s, const std::string& mechanism) {
  EXPECT_EQ(s.status["case"].get<std::string>(), "close");
  EXPECT_EQ(s.status["case_mechanism"].get<std::string>(), mechanism);
  const json& labels = s.status["case_labels"];
  ASSERT_EQ(labels.size(), 2u) << labels.dump();
  for (const json& l : labels) {
    const json& r = l["rect"];
    const Rect box{static_cast<int>(r[0].get<double>()), static_cast<int>(r[1].get<double>()),
                   static_cast<int>(std::ceil(r[2].get<double>())), static_cast<int>(std::ceil(r[3].get<double>()))};
    ASSERT_TRUE(s.Inside(box.x0, box.y0) && s.Inside(box.x1 - 1, box.y1 - 1)) << l.dump();
    const Rgb want = FromJson(l["rgb"]);
    // A 6-letter word in the 13 px font has about 30 pixels of its colour (measured: 28 to 31) and its
    // one-pixel outline over twice as many dark ones.
    constexpr int kMinTextPixels = 20, kMinOutlinePixels = 40;
    EXPECT_GE(Count(s, box, [&](Rgb c) { return Near(c, want, 30); }), kMinTextPixels) << l.dump();
    EXPECT_GE(Count(s, box, [](Rgb c) { return c.r + c.g + c.b < 90; }), kMinOutlinePixels) << l.dump();
  }
}

TEST(CaseLabels, ReadableInTheSerialCloseCase) { ExpectCaseLabelsReadable(Load("close_serial"), "serial"); }
TEST(CaseLabels, ReadableInTheFiveBarCloseCase) { ExpectCaseLabelsReadable(Load("close_fivebar"), "fivebar"); }

// Choosing a case shows its mechanism's tab (0 serial arm, 1 five-bar); the scripts only
// chose the case.
TEST(CaseLabels, ThePanelTabFollowsTheCase) {
  EXPECT_EQ(Load("close_serial").status["panel_tab"].get<int>(), 0);
  EXPECT_EQ(Load("close_fivebar").status["panel_tab"].get<int>(), 1);
}

// A serial-only lesson sets the serial arm and leaves the five-bar (L3 and the working
// mode changed before the load) as it was; the panel shows the tab of the lesson's case.
TEST(SceneKeeps, SerialOnlyLessonLeavesTheFiveBarAsItWas) {
  const Shot s = Load("serial_only");
  EXPECT_TRUE(s.status["errors"].empty()) << s.status["errors"].dump();
  EXPECT_NE(s.status["scene"].get<std::string>().find("serial_only.toml"), std::string::npos);
  EXPECT_EQ(s.status["case"].get<std::string>(), "reach");
  EXPECT_NEAR(s.status["mechanisms"]["serial"]["lengths"][0].get<double>(), 0.22, 1e-12);
  EXPECT_NEAR(s.status["mechanisms"]["fivebar"]["lengths"][3].get<double>(), 0.17, 1e-12);
  const json& wm = s.status["mechanisms"]["fivebar"]["mode_live"]["working"];
  EXPECT_EQ(wm[0].get<int>(), 1) << wm.dump();
  EXPECT_EQ(wm[1].get<int>(), 1) << wm.dump();
  EXPECT_EQ(s.status["panel_tab"].get<int>(), 0);
}

// Ctrl+Z (`key z`) undoes the last change, then the one before; F1 (`key h`) shows the help.
TEST(HelpAndUndo, TwoUndosTakeBackTheModeThenTheLength) {
  const Shot before = Load("undo_before"), after = Load("help_undo");
  EXPECT_NEAR(before.status["mechanisms"]["serial"]["lengths"][0].get<double>(), 0.22, 1e-12);
  EXPECT_EQ(before.status["mechanisms"]["serial"]["mode_live"]["posture"].get<int>(), -1);
  EXPECT_EQ(before.status["undo_depth"].get<int>(), 2);
  EXPECT_NEAR(after.status["mechanisms"]["serial"]["lengths"][0].get<double>(), 0.20, 1e-12);
  EXPECT_EQ(after.status["mechanisms"]["serial"]["mode_live"]["posture"].get<int>(), 1);
  EXPECT_EQ(after.status["undo_depth"].get<int>(), 0);
  EXPECT_TRUE(after.status["errors"].empty()) << after.status["errors"].dump();
}

TEST(HelpAndUndo, HelpOverlayShownInTheView) {
  const Shot s = Load("help_undo"), plain = Load("undo_before");
  EXPECT_TRUE(s.status["help_shown"].get<bool>());
  EXPECT_FALSE(plain.status["help_shown"].get<bool>());
  // Dear ImGui's active title bar (41, 74, 122): the help window's, inside the 3-D view (the panel's own
  // title bar lies right of it).
  const Rect v = View(s);
  auto title = [](Rgb c) { return Near(c, {41, 74, 122}, 6); };
  EXPECT_GE(Count(s, v, title), 3000);
  EXPECT_LT(Count(plain, v, title), 100);
}

// The largest per-channel difference between two shots over a square of half-side r around (x, y).
int PatchDifference(const Shot& a, const Shot& b, int x, int y, int r) {
  int worst = 0;
  for (int yy = y - r; yy <= y + r; ++yy) {
    for (int xx = x - r; xx <= x + r; ++xx) {
      if (!a.Inside(xx, yy) || !b.Inside(xx, yy)) continue;
      const Rgb p = a.At(xx, yy), q = b.At(xx, yy);
      worst = std::max({worst, std::abs(p.r - q.r), std::abs(p.g - q.g), std::abs(p.b - q.b)});
    }
  }
  return worst;
}

// Reset view (key r, the button) is the start view: the bases at the same pixels, and the
// pictures around them the same; the rotated and zoomed view in between had moved them.
TEST(ResetView, ResetIsTheStartView) {
  const Shot start = Load("view_start"), rotated = Load("view_rotated"), reset = Load("view_reset");
  EXPECT_TRUE(rotated.status["camera"]["touched"].get<bool>());
  EXPECT_FALSE(reset.status["camera"]["touched"].get<bool>());
  for (const char* m : {"serial", "fivebar"}) {
    const json& b0 = start.status["mechanisms"][m]["base_px"];
    const json& b1 = reset.status["mechanisms"][m]["base_px"];
    const json& b2 = rotated.status["mechanisms"][m]["base_px"];
    EXPECT_NEAR(b0[0].get<double>(), b1[0].get<double>(), 0.5) << m;
    EXPECT_NEAR(b0[1].get<double>(), b1[1].get<double>(), 0.5) << m;
    EXPECT_GT(std::hypot(b0[0].get<double>() - b2[0].get<double>(), b0[1].get<double>() - b2[1].get<double>()), 20.0)
        << m << ": the rotate and zoom did not move the view";
    const int x = static_cast<int>(std::lround(b0[0].get<double>())),
              y = static_cast<int>(std::lround(b0[1].get<double>()));
    // Same picture around the base (the linkages rest at their case's origin in both runs; 12 levels cover
    // Mesa's rasterization of the same triangles).
    EXPECT_LE(PatchDifference(start, reset, x, y, 20), 12) << m;
    EXPECT_GT(PatchDifference(start, rotated, x, y, 20), 40) << m;
  }
}

// The refused assembly change leaves the panel on the live mode, with the reason shown.
void ExpectModeRefusalShown(const Shot& s) {
  const json& fb = s.status["mechanisms"]["fivebar"];
  EXPECT_EQ(fb["mode_selected"], fb["mode_live"]) << fb.dump();
  EXPECT_EQ(fb["mode_live"]["assembly"].get<int>(), 1) << fb.dump();
  const std::string why = fb["mode_refusal"].get<std::string>();
  EXPECT_NE(why.find("assembly -1 is not reachable from here without crossing a parallel singularity"),
            std::string::npos)
      << why;
  bool listed = false;
  for (const auto& e : s.status["errors"]) listed |= e.get<std::string>() == why;
  EXPECT_TRUE(listed) << s.status["errors"].dump();
  // The reason's box under the five-bar (right half of the view), in its own orange: one or two text lines
  // a few hundred pixels wide.
  const Rect v = View(s);
  const Rgb box = FromJson(s.status["refusal_rgb"]);
  constexpr int kMinBoxPixels = 4000;
  EXPECT_GE(Count(s, {(v.x0 + v.x1) / 2 - 200, v.y0, v.x1, v.y1}, [&](Rgb c) { return Near(c, box, 12); }),
            kMinBoxPixels);
  EXPECT_EQ(s.status["mechanisms"]["serial"]["mode_refusal"].get<std::string>(), "");
}

TEST(ModeRefusal, RadioStaysOnTheLiveModeAndTheReasonIsOnScreenAt1600x900) {
  ExpectModeRefusalShown(Load("refused_mode"));
}
TEST(ModeRefusal, RadioStaysOnTheLiveModeAndTheReasonIsOnScreenAt1280x720) {
  const Shot s = Load("refused_mode_720");
  EXPECT_EQ(s.width, 1280);
  ExpectModeRefusalShown(s);
}

}  // namespace
