// Checks the GUI's screenshots (made by ctest under xvfb-run): both linkages drawn, the index colour map,
// the cursor's colour and size cue in a singular and a safe drag, the coloured trajectory, a broken scene.
// The PNG is the evidence; the status JSON written beside it only says where to look (view rectangle,
// cursor centre, trajectory sample points) and which colours the program meant to draw.
#include <gtest/gtest.h>
#include <stb_image.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace {

using nlohmann::json;

struct Rgb {
  int r, g, b;
};

struct Shot {
  int width = 0, height = 0;
  std::vector<unsigned char> pixels;  // RGB, top row first
  json status;

  Rgb At(int x, int y) const {
    const std::size_t k = (static_cast<std::size_t>(y) * width + x) * 3;
    return {pixels[k], pixels[k + 1], pixels[k + 2]};
  }
  bool Inside(int x, int y) const { return x >= 0 && y >= 0 && x < width && y < height; }
};

Shot Load(const std::string& name) {
  const char* dir = std::getenv("KINHAPTICS_GUI_SHOTS");
  const std::string base = std::string(dir != nullptr ? dir : ".") + "/" + name + ".png";
  Shot s;
  int n = 0;
  unsigned char* data = stbi_load(base.c_str(), &s.width, &s.height, &n, 3);
  if (data == nullptr) {
    ADD_FAILURE() << "cannot read " << base;
    return s;
  }
  s.pixels.assign(data, data + static_cast<std::size_t>(s.width) * s.height * 3);
  stbi_image_free(data);
  std::ifstream f(base + ".json");
  if (!f) {
    ADD_FAILURE() << "cannot read " << base << ".json";
    return s;
  }
  f >> s.status;
  return s;
}

// Colour match per channel: the renderer writes exact 8-bit colours for flat faces; 10 covers rounding and
// the blending at polygon edges that Mesa's rasterizer leaves on a few pixels.
constexpr int kExactTolerance = 10;
bool Near(const Rgb& a, const Rgb& b, int tol) {
  return std::abs(a.r - b.r) <= tol && std::abs(a.g - b.g) <= tol && std::abs(a.b - b.b) <= tol;
}
Rgb FromJson(const json& j) { return {j[0].get<int>(), j[1].get<int>(), j[2].get<int>()}; }

bool Greenish(const Rgb& c) { return c.g > 140 && c.g > c.r + 60 && c.g > c.b + 60; }
bool Reddish(const Rgb& c) { return c.r > 160 && c.r > c.g + 90 && c.r > c.b + 90; }

struct Rect {
  int x0, y0, x1, y1;
};
Rect View(const Shot& s) {
  const json& v = s.status["view"];
  return {static_cast<int>(v["x"].get<double>()), static_cast<int>(v["y"].get<double>()),
          static_cast<int>(v["x"].get<double>() + v["width"].get<double>()),
          static_cast<int>(v["y"].get<double>() + v["height"].get<double>())};
}

template <typename Pred>
int Count(const Shot& s, const Rect& r, Pred pred) {
  int n = 0;
  for (int y = r.y0; y < r.y1; ++y) {
    for (int x = r.x0; x < r.x1; ++x) n += pred(s.At(x, y)) ? 1 : 0;
  }
  return n;
}

// Radius of the cursor disc: from its centre, walk along 16 rays while the pixels keep the centre's colour;
// the median length ignores the few rays that run along a trajectory of the same colour. The dark rim stops
// the walk at the disc's edge.
double MeasuredCursorRadius(const Shot& s, double cx, double cy, Rgb* centre) {
  *centre = s.At(static_cast<int>(std::lround(cx)), static_cast<int>(std::lround(cy)));
  constexpr int kRays = 16;
  constexpr int kColourTolerance = 40;  // the disc is anti-aliased only at its edge
  std::vector<double> lengths;
  for (int k = 0; k < kRays; ++k) {
    const double a = 2 * 3.14159265358979 * k / kRays;
    double len = 0;
    for (double t = 0; t < 80; t += 0.5) {
      const int x = static_cast<int>(std::lround(cx + t * std::cos(a)));
      const int y = static_cast<int>(std::lround(cy + t * std::sin(a)));
      if (!s.Inside(x, y) || !Near(s.At(x, y), *centre, kColourTolerance)) break;
      len = t;
    }
    lengths.push_back(len);
  }
  std::sort(lengths.begin(), lengths.end());
  return lengths[kRays / 2];
}

void ExpectBothMechanismsDrawn(const Shot& s) {
  const Rect v = View(s);
  const int mid = (v.x0 + v.x1) / 2;
  const Rgb serial = FromJson(s.status["link_top_colour"]["serial"]);
  const Rgb fivebar = FromJson(s.status["link_top_colour"]["fivebar"]);
  // A link's top face at the default zoom covers a few hundred pixels; 150 means "a link is there".
  constexpr int kMinLinkPixels = 150;
  EXPECT_GE(Count(s, {v.x0, v.y0, mid, v.y1}, [&](Rgb c) { return Near(c, serial, kExactTolerance); }),
            kMinLinkPixels)
      << "no serial-arm link colour in the left half";
  EXPECT_GE(Count(s, {mid, v.y0, v.x1, v.y1}, [&](Rgb c) { return Near(c, fivebar, kExactTolerance); }),
            kMinLinkPixels)
      << "no five-bar link colour in the right half";
  EXPECT_LT(Count(s, {mid, v.y0, v.x1, v.y1}, [&](Rgb c) { return Near(c, serial, 4); }), kMinLinkPixels)
      << "serial-arm colour on the five-bar's side: the two linkages are not side by side";
}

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
  EXPECT_GE(Count(s, {v.x0, v.y0, v.x1, v.y0 + 60}, [](Rgb c) { return Near(c, {150, 20, 25}, 12); }),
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

// Issue 14, item 2: each mechanism's legend lists exactly the layers shown that apply to it, in the table's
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

// Issue 14, item 3: every panel header was seen wholly inside the window (the tour scrolls each tab from
// top to bottom with every header open), and no tab's widgets run past the window's right edge.
void ExpectEveryPanelReachable(const Shot& s) {
  const std::vector<std::pair<std::string, std::string>> want = {
      {"", "Study case"},
      {"Serial arm", "Parameters"}, {"Serial arm", "Direct and inverse kinematics"},
      {"Serial arm", "Boundary definers and plots"}, {"Serial arm", "Friction and force rendering"},
      {"Serial arm", "Posture / working mode / assembly mode"}, {"Serial arm", "Behaviour and coupler"},
      {"Five-bar", "Parameters"}, {"Five-bar", "Direct and inverse kinematics"},
      {"Five-bar", "Boundary definers and plots"}, {"Five-bar", "Friction and force rendering"},
      {"Five-bar", "Posture / working mode / assembly mode"}, {"Five-bar", "Behaviour and coupler"},
      {"Device", "Device"}, {"Evaluation", "Evaluation"}, {"View", "View and layers"}, {"View", "Rates"}};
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

// Issue 14, item 4: in the close cases (obstacles between origin and target) both labels are readable: in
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

// Issue 14, item 8: choosing a case shows its mechanism's tab (0 serial arm, 1 five-bar); the scripts only
// chose the case.
TEST(CaseLabels, ThePanelTabFollowsTheCase) {
  EXPECT_EQ(Load("close_serial").status["panel_tab"].get<int>(), 0);
  EXPECT_EQ(Load("close_fivebar").status["panel_tab"].get<int>(), 1);
}

// Issue 14, item 8: a serial-only lesson sets the serial arm and leaves the five-bar (L3 and the working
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

// Issue 14, item 11: Ctrl+Z (`key z`) undoes the last change, then the one before; F1 (`key h`) shows the help.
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

// Issue 14, item 7: reset view (key r, the button) is the start view: the bases at the same pixels, and the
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
    const int x = static_cast<int>(std::lround(b0[0].get<double>())), y = static_cast<int>(std::lround(b0[1].get<double>()));
    // Same picture around the base (the linkages rest at their case's origin in both runs; 12 levels cover
    // Mesa's rasterization of the same triangles).
    EXPECT_LE(PatchDifference(start, reset, x, y, 20), 12) << m;
    EXPECT_GT(PatchDifference(start, rotated, x, y, 20), 40) << m;
  }
}

// Issue 14, item 1: the refused assembly change leaves the panel on the live mode, with the reason shown.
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

// Issue 14, item 10: a case change while a trial runs ends it as a row "not reached", and says so.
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

// Issue 10: a scene whose c (1.5 N) is above 75 % of the stylus' 0.88 N continuous force. The Friction panel's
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
