// Tests the workspace-map pictures of scenes/src/map_image.h (colour map, font, curves, layout) and the
// `kinhaptics map` verb end to end: exit codes, the PNG's size and its green, red and curve-coloured pixels.
#include "map_image.h"

#include <gtest/gtest.h>
#include <stb_image.h>

#include <cmath>
#include <cstdlib>
#include <sys/wait.h>
#include <filesystem>
#include <fstream>
#include <string>

#include "kinhaptics/mechanisms/five_bar.h"
#include "kinhaptics/mechanisms/serial_arm.h"

namespace kinhaptics::scenes {
namespace {

namespace mech = kinhaptics::mechanisms;
namespace fs = std::filesystem;

bool Greenish(Rgb c) { return c.g > c.r + 60 && c.g > c.b + 40; }
bool Reddish(Rgb c) { return c.r > c.g + 60 && c.r > c.b + 60; }

struct Counts {
  int green = 0, red = 0, blue_curve = 0, black = 0, magenta = 0, background = 0;
};

Counts Count(const RgbImage& img) {
  Counts n;
  for (int y = 0; y < img.height; ++y) {
    for (int x = 0; x < img.width; ++x) {
      const Rgb c = img.At(x, y);
      n.green += Greenish(c);
      n.red += Reddish(c);
      n.blue_curve += c == kParallelCurveColor;
      n.black += c == kSerialCurveColor;
      n.magenta += c == kLimitCurveColor;
      n.background += c == kUnreachableColor;
    }
  }
  return n;
}

TEST(MapImageTest, IndexColorRunsFromRedThroughYellowToGreen) {
  EXPECT_TRUE(Reddish(IndexColor(0.0)));
  EXPECT_TRUE(Greenish(IndexColor(1.0)));
  const Rgb mid = IndexColor(0.5);
  EXPECT_GT(mid.r, 200);
  EXPECT_GT(mid.g, 200);
  EXPECT_EQ(IndexColor(-3.0), IndexColor(0.0));  // clamped
  EXPECT_EQ(IndexColor(7.0), IndexColor(1.0));
  EXPECT_EQ(IndexColor(std::nan("")), IndexColor(0.0));
}

TEST(MapImageTest, FontDrawsDistinctGlyphsAndMeasuresSixDotsPerCharacter) {
  RgbImage a, b;
  a.Resize(40, 10, {255, 255, 255});
  b.Resize(40, 10, {255, 255, 255});
  DrawText(a, 1, 1, "A1", {0, 0, 0}, 1);
  DrawText(b, 1, 1, "B1", {0, 0, 0}, 1);
  EXPECT_NE(a.rgb, b.rgb);
  RgbImage lower;
  lower.Resize(40, 10, {255, 255, 255});
  DrawText(lower, 1, 1, "a1", {0, 0, 0}, 1);
  EXPECT_EQ(lower.rgb, a.rgb);  // lower case is drawn as upper case
  EXPECT_EQ(TextWidth("ABC", 2), 36);
}

TEST(MapImageTest, SerialIndexPictureHasGreenRedAndTheSingularCircles) {
  const mech::SerialArm arm;
  const mech::WorkspaceMap map = mech::ComputeMap(arm, mech::DefaultBox(arm), 128, 128);
  MapImageOptions opt;
  opt.title = "SERIAL TEST";
  const RgbImage img = RenderMapImage(map, opt);
  const Counts n = Count(img);
  EXPECT_GT(n.green, 1000);   // the middle of the annulus, |sin t2| near 1
  EXPECT_GT(n.red, 100);      // near the circles
  EXPECT_GT(n.black, 400);    // the two circles and the text
  EXPECT_GT(n.background, 1000);
  EXPECT_EQ(n.blue_curve, 0);  // no parallel singularity on a serial arm
}

TEST(MapImageTest, FiveBarAspectsPictureHasOnePanelPerWorkingModeAndBlueCurves) {
  const mech::FiveBar fb;
  const mech::WorkspaceMap map = mech::ComputeMap(fb, mech::DefaultBox(fb), 160, 160);
  MapImageOptions opt;
  opt.layer = MapLayer::kAspects;
  const RgbImage img = RenderMapImage(map, opt);
  EXPECT_EQ(img.width, 8 + 2 * (160 + 8));  // two columns of panels, 8 px apart
  EXPECT_GT(img.height, 2 * 160);           // two rows
  EXPECT_GT(Count(img).blue_curve, 200);
}

TEST(MapImageTest, JointLimitsAreDrawnDashedInMagenta) {
  mech::SerialArm arm;
  arm.limits[0] = {true, -mech::kPi / 2, mech::kPi / 2};
  const mech::WorkspaceMap map = mech::ComputeMap(arm, mech::DefaultBox(arm), 128, 128);
  MapImageOptions opt;
  opt.layer = MapLayer::kModes;
  EXPECT_GT(Count(RenderMapImage(map, opt)).magenta, 50);
}

class MapVerbTest : public ::testing::Test {
 protected:
  // ctest runs each test as a process of its own, two at a time: every test gets a folder of its own so that
  // two tests never write (and read back) the same out.txt / err.txt.
  void SetUp() override {
    dir_ /= ::testing::UnitTest::GetInstance()->current_test_info()->name();
    fs::create_directories(dir_);
  }
  int Run(const std::string& args) {
    const std::string cmd = std::string(KINHAPTICS_HEADLESS_BIN) + " map " + args + " > " + (dir_ / "out.txt").string() +
                            " 2> " + (dir_ / "err.txt").string();
    const int status = std::system(cmd.c_str());
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }
  std::string Png(const std::string& name) const { return (dir_ / name).string(); }
  fs::path dir_ = KINHAPTICS_MAP_TEST_TMP;
};

TEST_F(MapVerbTest, SerialIndexWritesAPngWithGreenRedAndBlackCurves) {
  const std::string out = Png("serial.png");
  fs::remove(out);
  ASSERT_EQ(Run("serial --lengths 0.20,0.15 --layer index --size 200 --out " + out), 0);
  int w = 0, h = 0, comp = 0;
  unsigned char* data = stbi_load(out.c_str(), &w, &h, &comp, 3);
  ASSERT_NE(data, nullptr);
  EXPECT_EQ(w, 320);  // one 200-px panel, padded to the minimum picture width
  EXPECT_GT(h, 200);
  RgbImage img;
  img.width = w;
  img.height = h;
  img.rgb.assign(data, data + static_cast<std::size_t>(w) * h * 3);
  stbi_image_free(data);
  const Counts n = Count(img);
  EXPECT_GT(n.green, 1000);
  EXPECT_GT(n.red, 100);
  EXPECT_GT(n.black, 300);
}

TEST_F(MapVerbTest, FiveBarAspectsWithLimitsWritesBlueAndMagentaCurves) {
  const std::string out = Png("fivebar.png");
  fs::remove(out);
  ASSERT_EQ(Run("fivebar --lengths 0.10,0.12,0.12,0.16,0.16 --joint-limits 0,3.14,0,3.14 --layer aspects --size 160 "
                "--out " + out),
            0);
  int w = 0, h = 0, comp = 0;
  unsigned char* data = stbi_load(out.c_str(), &w, &h, &comp, 3);
  ASSERT_NE(data, nullptr);
  EXPECT_EQ(w, 8 + 2 * (160 + 8));
  RgbImage img;
  img.width = w;
  img.height = h;
  img.rgb.assign(data, data + static_cast<std::size_t>(w) * h * 3);
  stbi_image_free(data);
  const Counts n = Count(img);
  EXPECT_GT(n.blue_curve, 50);
  EXPECT_GT(n.magenta, 50);
}

TEST_F(MapVerbTest, OneModeAndJointOneLimitsAreAccepted) {
  EXPECT_EQ(Run("serial --lengths 0.2,0.15 --joint-limits -1.57,1.57 --layer aspects --mode -1 --size 64 --out " +
                Png("a.png")),
            0);
  EXPECT_EQ(Run("fivebar --lengths 0.1,0.12,0.12,0.16,0.16 --layer modes --mode +- --size 64 --out " + Png("b.png")), 0);
  EXPECT_EQ(Run("fivebar --lengths 0.1,0.12,0.12,0.16,0.16 --layer index --index a --mode 1,-1 --size 64 --out " +
                Png("c.png")),
            0);
}

TEST_F(MapVerbTest, BadInputExitsTwoWithOneLineOnStderr) {
  const std::string out = Png("bad.png");
  const char* bad[] = {
      "serial --lengths 0.2 --layer index --size 64 --out ",                        // too few lengths
      "serial --lengths -1,0.15 --layer index --size 64 --out ",                    // invalid length
      "serial --lengths 0.2,0.15 --layer colours --size 64 --out ",                 // unknown layer
      "serial --lengths 0.2,0.15 --layer index --size 5 --out ",                    // size too small
      "serial --lengths 0.2,0.15 --layer index --size abc --out ",                  // not a number
      "serial --lengths 0.2,0.15 --joint-limits 1,0 --layer index --size 64 --out ",  // min > max
      "serial --lengths 0.2,0.15 --index a --layer index --size 64 --out ",          // five-bar index
      "fivebar --lengths 0.1,0.12,0.12,0.16,0.16 --mode 2,1 --layer index --size 64 --out ",
      "fivebar --lengths 1.0,0.1,0.1,0.1,0.1 --layer index --size 64 --out ",        // cannot assemble
  };
  for (const char* args : bad) {
    EXPECT_EQ(Run(std::string(args) + out), 2) << args;
    std::ifstream err(dir_ / "err.txt");
    std::string line, extra;
    std::getline(err, line);
    EXPECT_FALSE(line.empty()) << args;
    EXPECT_FALSE(std::getline(err, extra)) << args << ": more than one line: " << extra;
  }
  EXPECT_EQ(Run("serial --lengths 0.2,0.15 --layer index --size 64"), 2);  // --out missing
}

TEST_F(MapVerbTest, UnwritableOutputExitsOne) {
  EXPECT_EQ(Run("serial --lengths 0.2,0.15 --layer index --size 64 --out /nonexistent-dir/x.png"), 1);
}

}  // namespace
}  // namespace kinhaptics::scenes
