// docs/images cannot drift from the program: tools/make-figures.sh regenerates every figure with the binary
// under test into a fresh folder, and each committed PNG must equal its new copy within anti-aliasing: the
// same size, and at most kMaxDifferingFraction of the pixels differing by more than kChannelTolerance in a
// channel. Every figure the script makes is committed, and every committed PNG is one the script makes but the
// GUI's screenshots (gui_*.png, which the GUI's --screenshot takes).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <set>
#include <string>

#include "figure_check.h"
#include "test_util.h"

namespace kinhaptics::figures {
namespace {

namespace fs = std::filesystem;

// A pixel counts as different beyond this in any channel [8-bit counts]: anti-aliased edges of the same
// curve differ by a few counts between two builds of the rasterizer, a moved curve or cell by far more.
constexpr int kChannelTolerance = 24;
// Fewer differing pixels than this fraction pass: a stale figure (a curve or a legend line changed) differs
// in hundreds of pixels, 0.1 % or more of a figure.
constexpr double kMaxDifferingFraction = 2e-4;

struct Diff {
  bool same_size = false;
  long differing = 0, pixels = 0;
};

Diff Compare(const test::Pixels& a, const test::Pixels& b) {
  Diff d;
  d.same_size = a.width == b.width && a.height == b.height && a.width > 0;
  if (!d.same_size) return d;
  d.pixels = static_cast<long>(a.width) * a.height;
  for (std::size_t i = 0; i + 2 < a.rgb.size(); i += 3) {
    const int m = std::max(
        {std::abs(a.rgb[i] - b.rgb[i]), std::abs(a.rgb[i + 1] - b.rgb[i + 1]), std::abs(a.rgb[i + 2] - b.rgb[i + 2])});
    d.differing += m > kChannelTolerance;
  }
  return d;
}

std::set<std::string> Pngs(const fs::path& dir) {
  std::set<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (e.path().extension() == ".png" && name.rfind("gui_", 0) != 0) names.insert(name);
  }
  return names;
}

TEST(DocsImagesTest, MakeFiguresReproducesEveryCommittedFigure) {
  const fs::path root = fs::path(KINHAPTICS_SCENES_SOURCE_DIR).parent_path();
  const fs::path docs = root / "docs" / "images";
  const fs::path fresh = fs::temp_directory_path() / ("kinhaptics_docs_images_" + std::to_string(::getpid()));
  fs::remove_all(fresh);
  const std::string cmd = "K='" + std::string(KINHAPTICS_HEADLESS_BIN) + "' '" +
                          (root / "tools" / "make-figures.sh").string() + "' '" + fresh.string() + "' png 2>/dev/null";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  const std::set<std::string> made = Pngs(fresh), committed = Pngs(docs);
  EXPECT_EQ(made, committed) << "tools/make-figures.sh and docs/images list different figures";
  for (const std::string& name : made) {
    if (!committed.count(name)) continue;
    const test::Pixels now = test::LoadPng((fresh / name).string()), then = test::LoadPng((docs / name).string());
    const Diff d = Compare(now, then);
    EXPECT_TRUE(d.same_size) << name << ": " << now.width << "x" << now.height << " made, " << then.width << "x"
                             << then.height << " committed (run tools/make-figures.sh)";
    EXPECT_LE(static_cast<double>(d.differing), kMaxDifferingFraction * static_cast<double>(d.pixels))
        << name << ": " << d.differing << " of " << d.pixels << " pixels differ (run tools/make-figures.sh)";
  }
  fs::remove_all(fresh);
}

}  // namespace
}  // namespace kinhaptics::figures
