// Tests the workspace-map figures of figures/map_image.h (cell colours per layer, panels, curves in the
// GUI's colours) and the `kinhaptics map` verb end to end: exit codes, a valid PNG / SVG / PDF of each layer,
// and the index colours and curve colours in the pixels.
#include "kinhaptics/figures/map_image.h"

#include <gtest/gtest.h>

#include <sys/wait.h>
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>

#include "figure_check.h"
#include "kinhaptics/figures/palette.h"
#include "kinhaptics/mechanisms/five_bar.h"
#include "kinhaptics/mechanisms/serial_arm.h"

namespace kinhaptics::figures {
namespace {

namespace mech = kinhaptics::mechanisms;
namespace fs = std::filesystem;

struct Rgb8 {
  int r, g, b;
};
bool Greenish(Rgb8 c) { return c.g > c.r + 60 && c.g > c.b + 40; }
bool Reddish(Rgb8 c) { return c.r > c.g + 60 && c.r > c.b + 60; }
bool Is(Rgb8 c, const Color& want) {  // within one step of rounding
  return std::abs(c.r - ColorByte(want.r)) <= 1 && std::abs(c.g - ColorByte(want.g)) <= 1 &&
         std::abs(c.b - ColorByte(want.b)) <= 1;
}

struct Counts {
  int green = 0, red = 0, parallel = 0, limit = 0, unreachable = 0;
};
Counts Count(const std::vector<std::uint8_t>& rgb) {
  Counts n;
  for (std::size_t i = 0; i + 2 < rgb.size(); i += 3) {
    const Rgb8 c{rgb[i], rgb[i + 1], rgb[i + 2]};
    n.green += Greenish(c);
    n.red += Reddish(c);
    n.parallel += Is(c, kParallelSingularColor);
    n.limit += Is(c, kJointLimitColor);
    n.unreachable += Is(c, kUnreachableColor);
  }
  return n;
}

mech::WorkspaceMap SerialMap(int n, bool limits) {
  mech::SerialArm arm;
  arm.l1 = 0.2;
  arm.l2 = 0.15;
  if (limits) arm.limits[0] = {true, -1.57, 1.57};
  return mech::ComputeMap(arm, mech::DefaultBox(arm), n, n);
}

TEST(MapImageTest, DefinerColorRunsFromRedThroughYellowToGreen) {
  auto rgb = [](double d) {
    const Color c = DefinerColor(d);
    return Rgb8{ColorByte(c.r), ColorByte(c.g), ColorByte(c.b)};
  };
  EXPECT_TRUE(Reddish(rgb(0.0)));
  EXPECT_TRUE(Greenish(rgb(1.0)));
  EXPECT_GT(rgb(0.5).r, 200);
  EXPECT_GT(rgb(0.5).g, 200);
  EXPECT_EQ(rgb(-3.0).g, rgb(0.0).g);  // clamped
  EXPECT_EQ(rgb(7.0).r, rgb(1.0).r);
  EXPECT_EQ(rgb(std::nan("")).g, rgb(0.0).g);  // non-finite is dangerous
}

TEST(MapImageTest, SerialIndexCellsAreGreenInsideRedNearTheCirclesGreyOutside) {
  const mech::WorkspaceMap map = SerialMap(100, false);
  MapImageOptions opt;
  EXPECT_EQ(MapPanels(map, opt), std::vector<int>{-1});
  const auto cells = MapPanelCells(map, opt, -1);
  ASSERT_EQ(cells.size(), 100u * 100u * 3u);
  const Counts n = Count(cells);
  EXPECT_GT(n.green, 1000);
  EXPECT_GT(n.red, 100);
  EXPECT_GT(n.unreachable, 1000);  // the box corners and the hole |p| < l1 - l2
  // Row 0 is the top: the top-left corner is outside the disk, the middle of the annulus at the right is green.
  EXPECT_TRUE(Is({cells[0], cells[1], cells[2]}, kUnreachableColor));
}

// The index layer's colours cell by cell in doubles (the rule of the first version: the best definer over the
// reachable modes, rounded to the nearest of 1024 steps, +inf as 0) against MapPanelCells, whose rows take
// the best in floats, four cells at a time: values on and beside the half steps, 0, -0, 1, above 1, +inf,
// NaN and random ones, in both postures, reachable or not, and a row length that is not a multiple of 4 or 8.
TEST(MapImageTest, IndexColoursMatchTheCellByCellRuleOnRoundingEdges) {
  constexpr int kSteps = 1024;
  mech::WorkspaceMap map;
  map.mechanism = mech::MechanismKind::kSerial;
  map.nx = 103;
  map.ny = 40;
  map.modes.resize(2);
  std::vector<float> special = {
      0.0f, -0.0f, 1.0f, 1.5f, std::numeric_limits<float>::infinity(), std::numeric_limits<float>::quiet_NaN(), 1e-30f};
  for (int k = 0; k < kSteps; k += 37) {
    const float h = (static_cast<float>(k) + 0.5f) / kSteps;  // exactly half a step
    special.insert(special.end(),
                   {h, std::nextafter(h, 0.0f), std::nextafter(h, 1.0f), static_cast<float>(k) / kSteps});
  }
  std::uint32_t seed = 12345;
  auto next = [&seed] { return seed = seed * 1664525u + 1013904223u; };
  for (auto& f : map.modes) {
    f.reachable.resize(static_cast<std::size_t>(map.Cells()));
    f.index.resize(f.reachable.size());
    f.limit_index.resize(f.reachable.size());
    for (std::size_t c = 0; c < f.reachable.size(); ++c) {
      f.reachable[c] = (next() >> 8) % 5 != 0 ? 1 : 0;
      const std::uint32_t r = next();
      const float v =
          r % 3 == 0 ? special[(r >> 8) % special.size()] : static_cast<float>((r >> 8) & 0xffff) / 65535.0f;
      f.index[c] = v;
      f.limit_index[c] = v;
    }
  }
  for (const bool avx2 : {false, true}) {  // the SSE2 loops, then AVX2's where the CPU has it
    SetCellsAvx2ForTesting(avx2);
    for (const MapIndex index : {MapIndex::kJ, MapIndex::kLimit}) {
      MapImageOptions opt;
      opt.index = index;
      for (const int panel : {-1, 0, 1}) {
        const std::vector<std::uint8_t> rgb = MapPanelCells(map, opt, panel);
        ASSERT_EQ(rgb.size(), static_cast<std::size_t>(map.Cells()) * 3);
        int checked_reachable = 0;
        for (int j = 0; j < map.ny; ++j) {
          for (int i = 0; i < map.nx; ++i) {
            const std::size_t k = static_cast<std::size_t>(j) * map.nx + i;
            double best = -1.0;
            for (int m = 0; m < 2; ++m) {
              if (panel >= 0 && m != panel) continue;
              const auto& f = map.modes[static_cast<std::size_t>(m)];
              const double d = index == MapIndex::kLimit ? 1.0 - f.limit_index[k] : static_cast<double>(f.index[k]);
              if (f.reachable[k] != 0) best = std::max(best, d);
            }
            Color want = kUnreachableColor;
            if (best >= 0.0) {
              const double b = std::isfinite(best) ? std::min(best, 1.0) : 0.0;
              want = DefinerColor(static_cast<double>(static_cast<int>(b * kSteps + 0.5)) / kSteps);
              ++checked_reachable;
            }
            const std::size_t at = (static_cast<std::size_t>(map.ny - 1 - j) * map.nx + i) * 3;  // row 0 on top
            ASSERT_EQ(rgb[at], ColorByte(want.r)) << "cell " << i << "," << j << " panel " << panel;
            ASSERT_EQ(rgb[at + 1], ColorByte(want.g)) << "cell " << i << "," << j << " panel " << panel;
            ASSERT_EQ(rgb[at + 2], ColorByte(want.b)) << "cell " << i << "," << j << " panel " << panel;
          }
        }
        EXPECT_GT(checked_reachable, map.Cells() / 2);
      }
    }
  }
  SetCellsAvx2ForTesting(true);
}

// The serial arm's reach boundary without joint limits lies on the points of its det J = 0 circles, which are
// stroked over it with a wider casing: DrawMapCurves leaves it out. Against the figure with it stroked first
// (as before), only anti-aliased pixels at the casing's edges differ, and by a tinge.
TEST(MapImageTest, AReachBoundaryUnderACurveOfItsOwnPointsIsLeftOutButForItsEdges) {
  const mech::WorkspaceMap map = SerialMap(256, false);
  auto same = [&](const mech::Curve& a, const mech::Curve& b) {
    return a.closed == b.closed && a.end - a.begin == b.end - b.begin &&
           std::equal(map.curve_points.begin() + a.begin, map.curve_points.begin() + a.end,
                      map.curve_points.begin() + b.begin);
  };
  std::vector<const mech::Curve*> reach;
  for (const mech::Curve& c : map.curves) {
    if (c.kind != mech::CurveKind::kReachBoundary) continue;
    reach.push_back(&c);
    EXPECT_TRUE(std::any_of(map.curves.begin(), map.curves.end(), [&](const mech::Curve& o) {
      return o.kind == mech::CurveKind::kSerialSingularity && same(o, c);
    }));
  }
  ASSERT_EQ(reach.size(), 2u);  // |E| = l1 + l2 and |E| = |l1 - l2|
  const PlotAxes ax{{22, 22, 256, 256}, map.box.min_W.x(), map.box.max_W.x(), map.box.min_W.y(), map.box.max_W.y()};
  test::Pixels p[2];
  for (int with_reach = 0; with_reach < 2; ++with_reach) {
    const fs::path dir = fs::path(KINHAPTICS_MAP_TEST_TMP) / "reach_left_out";
    fs::create_directories(dir);
    const std::string png = (dir / (with_reach ? "with_reach.png" : "curves.png")).string();
    std::unique_ptr<Figure> fig;
    ASSERT_FALSE(Figure::Create(png, 300, 300, &fig));
    fig->FillRect(ax.area, Color{0.2, 0.8, 0.2});
    if (with_reach) {
      for (const mech::Curve* c : reach) {
        std::vector<Point> pts;
        for (int v = c->begin; v < c->end; ++v) {
          pts.push_back({ax.X(map.curve_points[static_cast<std::size_t>(v)].x()),
                         ax.Y(map.curve_points[static_cast<std::size_t>(v)].y())});
        }
        fig->Polyline(SimplifyPolyline(pts, 0.1), MapCurveStyle(c->kind), c->closed);
      }
    }
    DrawMapCurves(*fig, map, ax, -1);
    ASSERT_FALSE(fig->Finish());
    p[with_reach] = test::LoadPng(png);
  }
  ASSERT_EQ(p[0].rgb.size(), p[1].rgb.size());
  // The circles' centre and radii in pixels; the casing's edges lie 2 px from them.
  const double cx = ax.X(0), cy = ax.Y(0), px_per_m = ax.area.w / (ax.x1 - ax.x0);
  int differ = 0, most = 0, off_the_edges = 0;
  for (int y = 0; y < p[0].height; ++y) {
    for (int x = 0; x < p[0].width; ++x) {
      const auto a = p[0].At(x, y), b = p[1].At(x, y);
      const int d = std::max({std::abs(a.r - b.r), std::abs(a.g - b.g), std::abs(a.b - b.b)});
      if (d == 0) continue;
      ++differ;
      most = std::max(most, d);
      const double r = std::hypot(x + 0.5 - cx, y + 0.5 - cy);
      const double from_path = std::min(std::abs(r - 0.35 * px_per_m), std::abs(r - 0.05 * px_per_m));
      off_the_edges += from_path < 1.0 || from_path > 3.0;
    }
  }
  EXPECT_GT(differ, 0);         // left out: the grey line's edges no longer tinge the casing's
  EXPECT_EQ(off_the_edges, 0);  // only pixels at the casing's edges, 1 to 3 px from the path
  EXPECT_LE(most, 32);          // by a tinge
}

TEST(MapImageTest, AspectsLayerHasOnePanelPerModeAndOneAspectCanBeSingledOut) {
  const mech::WorkspaceMap map = SerialMap(80, true);
  MapImageOptions opt;
  opt.layer = MapLayer::kAspects;
  EXPECT_EQ(MapPanels(map, opt), (std::vector<int>{0, 1}));
  ASSERT_GE(map.aspects.size(), 2u);
  // Singling out aspect 0 lays the pale "rest of the workspace" ground on every reachable cell of the other
  // posture's panel, and on the cells of aspect 0's own panel that other aspects or the other posture reach:
  // the aspect shows inside the whole workspace (Fig. 2 (c)), the unreachable grey only outside it.
  const int other = 1 - map.aspects[0].mode;
  const auto all = MapPanelCells(map, opt, other);
  opt.aspect = 0;
  const auto one = MapPanelCells(map, opt, other);
  const auto own = MapPanelCells(map, opt, map.aspects[0].mode);
  int pale_all = 0, pale_one = 0, pale_own = 0, aspect_cells = 0, grey_reached = 0;
  for (std::size_t i = 0; i + 2 < all.size(); i += 3) {
    pale_all += Is({all[i], all[i + 1], all[i + 2]}, kOutsideAspectColor);
    pale_one += Is({one[i], one[i + 1], one[i + 2]}, kOutsideAspectColor);
    pale_own += Is({own[i], own[i + 1], own[i + 2]}, kOutsideAspectColor);
    const std::size_t k = i / 3;  // the cell of image pixel k: row 0 is the map's top row
    const std::size_t cell = static_cast<std::size_t>(map.ny - 1 - static_cast<int>(k) / map.nx) * map.nx + k % map.nx;
    aspect_cells += map.modes[static_cast<std::size_t>(map.aspects[0].mode)].aspect[cell] == 0;
    grey_reached += map.reachable_any[cell] && Is({own[i], own[i + 1], own[i + 2]}, kUnreachableColor);
  }
  EXPECT_EQ(pale_all, 0);
  EXPECT_GT(pale_one, 100);
  EXPECT_GT(pale_own, 100);
  EXPECT_GT(aspect_cells, 100);
  EXPECT_EQ(grey_reached, 0);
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
    const std::string cmd = std::string(KINHAPTICS_HEADLESS_BIN) + " map " + args + " > " +
                            (dir_ / "out.txt").string() + " 2> " + (dir_ / "err.txt").string();
    const int status = std::system(cmd.c_str());
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }
  std::string Png(const std::string& name) const { return (dir_ / name).string(); }
  fs::path dir_ = KINHAPTICS_MAP_TEST_TMP;
};

TEST_F(MapVerbTest, SerialIndexWritesAPngWithGreenRedAndTheCurves) {
  const std::string out = Png("serial.png");
  fs::remove(out);
  ASSERT_EQ(Run("serial --lengths 0.20,0.15 --layer index --size 200 --out " + out), 0);
  const test::Pixels p = test::LoadPng(out);
  ASSERT_GT(p.width, 200);  // the panel and its axes
  EXPECT_GT(p.height, 200);
  const Counts n = Count(p.rgb);
  EXPECT_GT(n.green, 1000);
  EXPECT_GT(n.red, 100);
  EXPECT_EQ(n.parallel, 0);                 // no parallel singularity on a serial arm
  EXPECT_GT(test::CountGreyLevels(p), 20);  // anti-aliased text
  const auto j = nlohmann::json::parse(test::ReadBytes((dir_ / "out.txt").string()));
  EXPECT_EQ(j["format"], "png");
  EXPECT_EQ(j["width"].get<double>(), p.width);
}

TEST_F(MapVerbTest, FiveBarAspectsWithLimitsWritesParallelAndJointLimitCurves) {
  const std::string out = Png("fivebar.png");
  fs::remove(out);
  ASSERT_EQ(Run("fivebar --lengths 0.10,0.12,0.12,0.16,0.16 --joint-limits 0,3.14,0,3.14 --layer aspects --size 160 "
                "--out " +
                out),
            0);
  const test::Pixels p = test::LoadPng(out);
  ASSERT_GT(p.width, 2 * 160);   // two columns of panels
  EXPECT_GT(p.height, 2 * 160);  // two rows
  const Counts n = Count(p.rgb);
  EXPECT_GT(n.parallel, 50);
  EXPECT_GT(n.limit, 50);
}

// Every figure command of the docs (tools/make-figures.sh), in each format: a PNG that decodes, an SVG that
// parses as XML, a PDF that starts with %PDF and that pdftoppm renders.
TEST_F(MapVerbTest, EveryLayerWritesValidPngSvgAndPdf) {
  const char* commands[] = {
      "serial --lengths 0.2,0.15 --layer aspects --size 64",
      "serial --lengths 0.2,0.15 --joint-limits -1.57,1.57 --layer aspects --size 64",
      "serial --lengths 0.2,0.15 --joint-limits -1.57,1.57 --layer aspects --mode +1 --aspect 0 --size 64",
      "serial --lengths 0.2,0.15 --joint-limits -1.57,1.57 --layer index --index limit --size 64",
      "fivebar --lengths 0.1,0.12,0.12,0.16,0.16 --layer modes --size 64",
      "fivebar --lengths 0.1,0.12,0.12,0.16,0.16 --layer index --size 64",
  };
  int k = 0;
  for (const char* args : commands) {
    for (const char* ext : {"png", "svg", "pdf"}) {
      const std::string out = Png("fig" + std::to_string(k++) + "." + ext);
      ASSERT_EQ(Run(std::string(args) + " --out " + out), 0) << args << " " << ext;
      const std::string bytes = test::ReadBytes(out);
      if (std::string(ext) == "png") {
        EXPECT_GT(test::LoadPng(out).width, 0) << args;
      } else if (std::string(ext) == "svg") {
        std::string why;
        EXPECT_TRUE(test::IsWellFormedXml(bytes, &why)) << args << ": " << why;
      } else {
        EXPECT_TRUE(test::LooksLikePdf(bytes)) << args;
        const test::Pixels p = test::RenderPdf(out, 36);
        EXPECT_GT(p.width, 0) << args << ": pdftoppm could not read it";
        EXPECT_GT(Count(p.rgb).unreachable + Count(p.rgb).green, 100) << args;
      }
    }
  }
}

TEST_F(MapVerbTest, OneModeAndJointOneLimitsAreAccepted) {
  EXPECT_EQ(Run("serial --lengths 0.2,0.15 --joint-limits -1.57,1.57 --layer aspects --mode -1 --size 64 --out " +
                Png("a.png")),
            0);
  EXPECT_EQ(Run("fivebar --lengths 0.1,0.12,0.12,0.16,0.16 --layer modes --mode +- --size 64 --out " + Png("b.png")),
            0);
  EXPECT_EQ(Run("fivebar --lengths 0.1,0.12,0.12,0.16,0.16 --layer index --index a --mode 1,-1 --size 64 --out " +
                Png("c.png")),
            0);
}

TEST_F(MapVerbTest, BadInputExitsTwoWithOneLineOnStderr) {
  const std::string out = Png("bad.png");
  const char* bad[] = {
      "serial --lengths 0.2 --layer index --size 64 --out ",                          // too few lengths
      "serial --lengths -1,0.15 --layer index --size 64 --out ",                      // invalid length
      "serial --lengths 0.2,0.15 --layer colours --size 64 --out ",                   // unknown layer
      "serial --lengths 0.2,0.15 --layer index --size 5 --out ",                      // size too small
      "serial --lengths 0.2,0.15 --layer index --size abc --out ",                    // not a number
      "serial --lengths 0.2,0.15 --joint-limits 1,0 --layer index --size 64 --out ",  // min > max
      "serial --lengths 0.2,0.15 --index a --layer index --size 64 --out ",           // five-bar index
      "fivebar --lengths 0.1,0.12,0.12,0.16,0.16 --mode 2,1 --layer index --size 64 --out ",
      "fivebar --lengths 1.0,0.1,0.1,0.1,0.1 --layer index --size 64 --out ",    // cannot assemble
      "serial --lengths 0.2,0.15 --layer aspects --aspect 99 --size 64 --out ",  // no such aspect
      "serial --lengths 0.2,0.15 --layer index --aspect 0 --size 64 --out ",     // aspect without aspects
  };
  for (const char* args : bad) {
    EXPECT_EQ(Run(std::string(args) + out), 2) << args;
    std::ifstream err(dir_ / "err.txt");
    std::string line, extra;
    std::getline(err, line);
    EXPECT_FALSE(line.empty()) << args;
    EXPECT_FALSE(std::getline(err, extra)) << args << ": more than one line: " << extra;
  }
  EXPECT_EQ(Run("serial --lengths 0.2,0.15 --layer index --size 64"), 2);                        // --out missing
  EXPECT_EQ(Run("serial --lengths 0.2,0.15 --layer index --size 64 --out " + Png("x.jpg")), 2);  // no figure format
  EXPECT_FALSE(fs::exists(Png("x.jpg")));
}

TEST_F(MapVerbTest, UnwritableOutputExitsOne) {
  for (const char* ext : {"png", "svg", "pdf"}) {
    EXPECT_EQ(Run(std::string("serial --lengths 0.2,0.15 --layer index --size 64 --out /nonexistent-dir/x.") + ext), 1);
  }
}

// `kinhaptics plot`: the line figures (paper Figs. 3, 6, 11) in every format, and bad input.
class PlotVerbTest : public MapVerbTest {
 protected:
  int Plot(const std::string& args) {
    const std::string cmd = std::string(KINHAPTICS_HEADLESS_BIN) + " plot " + args + " > " +
                            (dir_ / "out.txt").string() + " 2> " + (dir_ / "err.txt").string();
    const int status = std::system(cmd.c_str());
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }
};

TEST_F(PlotVerbTest, EachFigureWritesValidPngSvgAndPdf) {
  const char* commands[] = {
      "limit-index --joint-limits -1.57,1.57 --margin 0.15",
      "friction --c 1.5 --f1 0.5 --f2 0.1",
      "assembly --lengths 0.1,0.12,0.12,0.16,0.16 --dk 1.9,1.2",
  };
  int k = 0;
  for (const char* args : commands) {
    for (const char* ext : {"png", "svg", "pdf"}) {
      const std::string out = Png("plot" + std::to_string(k++) + "." + ext);
      ASSERT_EQ(Plot(std::string(args) + " --out " + out), 0) << args << " " << ext;
      const std::string bytes = test::ReadBytes(out);
      if (std::string(ext) == "png") {
        const test::Pixels p = test::LoadPng(out);
        EXPECT_EQ(p.width, 640) << args;
        EXPECT_GT(Count(p.rgb).parallel, 50) << args;  // the curve or the end-effector in magenta
      } else if (std::string(ext) == "svg") {
        std::string why;
        EXPECT_TRUE(test::IsWellFormedXml(bytes, &why)) << args << ": " << why;
      } else {
        EXPECT_TRUE(test::LooksLikePdf(bytes)) << args;
        EXPECT_EQ(test::RenderPdf(out, 72).width, 640) << args;
      }
    }
  }
}

TEST_F(PlotVerbTest, BadInputExitsTwoWithOneLine) {
  const std::string out = Png("bad.png");
  const char* bad[] = {
      "limit-index --joint-limits 1,0 --out ",        // min > max
      "limit-index --margin 5 --out ",                // margin wider than half the range
      "friction --f1 0.1 --f2 0.5 --out ",            // f2 >= f1
      "friction --c -1 --out ",                       // negative force
      "assembly --dk 1.9 --out ",                     // one angle
      "assembly --lengths 1,0.1,0.1,0.1,0.1 --out ",  // cannot assemble
      "friction --out ",                              // completed below with a .txt name
  };
  for (const char* args : bad) {
    const std::string a = std::string(args) + (std::string(args) == "friction --out " ? Png("x.txt") : out);
    EXPECT_EQ(Plot(a), 2) << a;
    std::ifstream err(dir_ / "err.txt");
    std::string line, extra;
    std::getline(err, line);
    EXPECT_FALSE(line.empty()) << a;
    EXPECT_FALSE(std::getline(err, extra)) << a << ": more than one line: " << extra;
  }
  EXPECT_EQ(Plot("friction --out /nonexistent-dir/f.pdf"), 1);
}

// A fault the figure finds in its arguments (paper_plot.h, trajectory_plot.h: the struct's field) is said
// after the flag that set the field, with the value.
TEST_F(PlotVerbTest, AFiguresFaultIsSaidAfterTheFlagThatSetTheField) {
  const std::string out = Png("fault.png");
  const std::string scene = std::string(KINHAPTICS_SCENES_SOURCE_DIR) + "/default.toml";
  const std::pair<std::string, std::string> cases[] = {
      {"limit-index --margin 5", "kinhaptics: --margin: expected 0 < w <= (max - min) / 2 = 1.57 rad, got 5"},
      {"assembly --dk 3,0", "kinhaptics: --dk: the five-bar cannot assemble at theta1, theta2 = 3,0 rad"},
      {"working-modes --ik 0.5,0.5", "kinhaptics: --ik: P = 0.5,0.5 m is out of reach of a leg"},
      {"trajectory '" + scene + "' --size 10", "kinhaptics: --size: expected 64 <= N <= 1024"},
  };
  for (const auto& [args, line] : cases) {
    EXPECT_EQ(Plot(args + " --out " + out), 2) << args;
    std::ifstream err(dir_ / "err.txt");
    std::string got;
    std::getline(err, got);
    EXPECT_EQ(got.rfind(line, 0), 0u) << args << ": " << got;
    EXPECT_FALSE(fs::exists(out)) << args;
  }
}

}  // namespace
}  // namespace kinhaptics::figures
