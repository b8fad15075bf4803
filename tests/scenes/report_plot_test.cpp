// Tests scenes/src/report_plot.cpp: the report's PNG has one column per (case, device, feedback) and draws.
#include <gtest/gtest.h>

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wconversion"
#pragma GCC diagnostic ignored "-Wold-style-cast"
#pragma GCC diagnostic ignored "-Wsign-compare"
#pragma GCC diagnostic ignored "-Wunused-function"
#pragma GCC diagnostic ignored "-Wshadow"
#pragma GCC diagnostic ignored "-Wimplicit-fallthrough"
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#define STB_IMAGE_STATIC
#define STB_IMAGE_IMPLEMENTATION
#include <stb_image.h>
#pragma GCC diagnostic pop

#include "kinhaptics/scenes/report.h"
#include "test_util.h"

namespace kinhaptics::scenes {
namespace {

TrialResult Trial(const std::string& device, bool ff, double t) {
  TrialResult r;
  r.scene = "s.toml";
  r.mechanism = "serial";
  r.case_name = "smooth";
  r.device = device;
  r.force_feedback = ff;
  r.reached = true;
  r.time_s = t;
  return r;
}

// The layout's fixed sizes (report_plot.cpp): 90 px per column plus 90 px of margins, 480 px high.
constexpr int kColumnWidth = 90, kMargins = 90, kHeight = 480;

TEST(ReportPlotTest, OneColumnPerDeviceAndFeedbackWithColouredDots) {
  test::TempPath png("plot.png");
  const std::vector<TrialResult> rows{Trial("mouse", true, 5), Trial("mouse", true, 6), Trial("stylus", true, 3),
                                      Trial("stylus", false, 4)};
  ASSERT_FALSE(WriteReportPlot(rows, png.str()).has_value());
  int w = 0, h = 0, n = 0;
  unsigned char* px = stbi_load(png.str().c_str(), &w, &h, &n, 3);
  ASSERT_NE(px, nullptr);
  EXPECT_EQ(w, kMargins + 3 * kColumnWidth);
  EXPECT_EQ(h, kHeight);
  int blue = 0, orange = 0;
  for (int i = 0; i < w * h; ++i) {
    const unsigned char* p = px + 3 * i;
    if (p[0] == 40 && p[1] == 90 && p[2] == 200) ++blue;
    if (p[0] == 220 && p[1] == 110 && p[2] == 20) ++orange;
  }
  stbi_image_free(px);
  EXPECT_GT(blue, 20);    // mouse dots and labels
  EXPECT_GT(orange, 20);  // stylus dots and labels
}

TEST(ReportPlotTest, UnwritablePathIsAnError) {
  EXPECT_TRUE(WriteReportPlot({Trial("mouse", true, 5)}, "/nonexistent/dir/p.png").has_value());
}

}  // namespace
}  // namespace kinhaptics::scenes
