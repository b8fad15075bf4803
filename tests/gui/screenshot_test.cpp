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

// Nothing dragged, no pointer over the view: the system pointer stays (the negative of the drags' check).
TEST(DefaultScreenshot, SystemPointerShownWhenNotDragging) {
  const Shot s = Load("default");
  EXPECT_EQ(s.status["system_pointer"].get<std::string>(), "normal");
  EXPECT_FALSE(s.status["cursor"]["hides_system_pointer"].get<bool>());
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

}  // namespace
