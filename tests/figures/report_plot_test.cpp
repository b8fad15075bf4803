// Tests scenes/src/report_plot.cpp: one facet per group with the conditions in the devices' colours, every
// format valid, pages so that 3,000 cases stay under 4,000 px wide, a tiny time that finishes at once.
#include <gtest/gtest.h>

#include <chrono>

#include "figure_check.h"
#include "kinhaptics/figures/palette.h"
#include "kinhaptics/figures/report_plot.h"
#include "test_util.h"

namespace kinhaptics::figures {
using evaluation::ComputeReport;
using evaluation::TrialResult;
namespace {

TrialResult Trial(const std::string& device, bool ff, double t, const std::string& case_name = "smooth") {
  TrialResult r;
  r.scene = "s.toml";
  r.mechanism = "serial";
  r.case_name = case_name;
  r.device = device;
  r.force_feedback = ff;
  r.behaviour = "kinematic";
  r.reached = true;
  r.time_s = t;
  return r;
}

std::optional<std::string> Plot(const std::vector<TrialResult>& rows, const std::string& path,
                                std::vector<std::string>* pages = nullptr) {
  return WriteReportPlot(ComputeReport(rows), rows, path, pages);
}

int CountColour(const test::Pixels& p, const Color& c) {
  int n = 0;
  for (std::size_t i = 0; i + 2 < p.rgb.size(); i += 3) {
    n += p.rgb[i] == ColorByte(c.r) && p.rgb[i + 1] == ColorByte(c.g) && p.rgb[i + 2] == ColorByte(c.b);
  }
  return n;
}

TEST(ReportPlotTest, ConditionsInTheDevicesColours) {
  test::TempPath png("plot.png");
  const std::vector<TrialResult> rows{Trial("mouse", true, 5), Trial("mouse", true, 6), Trial("stylus", true, 3),
                                      Trial("stylus", false, 4)};
  std::vector<std::string> pages;
  ASSERT_FALSE(Plot(rows, png.str(), &pages).has_value());
  EXPECT_EQ(pages, std::vector<std::string>{png.str()});
  const test::Pixels p = test::LoadPng(png.str());
  ASSERT_GT(p.width, 0);
  EXPECT_GT(CountColour(p, kMouseColor), 20);   // mouse dots, box and labels
  EXPECT_GT(CountColour(p, kStylusColor), 20);  // stylus dots, ring, box and labels
  EXPECT_GT(test::CountGreyLevels(p), 20);      // anti-aliased text
}

// Beside the times, the index along the trajectories: per condition a bar from its lowest index_min to its
// highest index_max in the device's colour, longer for a wider range (the first facet's index plot spans
// x 302 .. 366: kMargin + kIndexLeft, kIndexW).
TEST(ReportPlotTest, TheIndexRangeIsDrawnBesideTheTimes) {
  auto count_in_index_plot = [](double lo, double hi) {
    std::vector<TrialResult> rows;
    for (double t : {3.0, 4.0, 5.0}) {
      TrialResult r = Trial("stylus", true, t);
      r.index_min = lo;
      r.index_max = hi;
      rows.push_back(r);
    }
    test::TempPath png("plot_index.png");
    EXPECT_FALSE(Plot(rows, png.str()).has_value());
    const test::Pixels p = test::LoadPng(png.str());
    int n = 0;
    for (int y = 0; y < p.height; ++y) {
      for (int x = 302; x < 366 && x < p.width; ++x) {
        const auto c = p.At(x, y);
        n += c.r == ColorByte(kStylusColor.r) && c.g == ColorByte(kStylusColor.g) && c.b == ColorByte(kStylusColor.b);
      }
    }
    return n;
  };
  const int wide = count_in_index_plot(0.1, 0.9), narrow = count_in_index_plot(0.45, 0.55);
  EXPECT_GT(wide, 200);  // a bar over 0.8 of the plot's height
  EXPECT_GT(wide, 3 * narrow);
}

TEST(ReportPlotTest, HaplyTrialsInTheirOwnColour) {
  test::TempPath png("plot_haply.png"), without("plot_no_haply.png");
  const std::vector<TrialResult> rows{Trial("mouse", true, 5), Trial("stylus", true, 3), Trial("haply", true, 4),
                                      Trial("haply", false, 4.5)};
  ASSERT_FALSE(Plot(rows, png.str()).has_value());
  const test::Pixels p = test::LoadPng(png.str());
  ASSERT_GT(p.width, 0);
  EXPECT_GT(CountColour(p, kHaplyColor), 20);  // haply dots, ring, box, labels and legend
  const std::vector<TrialResult> no_haply{Trial("mouse", true, 5), Trial("stylus", true, 3)};
  ASSERT_FALSE(Plot(no_haply, without.str()).has_value());
  EXPECT_EQ(CountColour(test::LoadPng(without.str()), kHaplyColor), 0);  // no legend entry without its trials
}

TEST(ReportPlotTest, SvgIsXmlAndPdfRenders) {
  const std::vector<TrialResult> rows{Trial("mouse", true, 5), Trial("stylus", true, 3)};
  test::TempPath svg("plot.svg"), pdf("plot.pdf");
  ASSERT_FALSE(Plot(rows, svg.str()).has_value());
  std::string why;
  EXPECT_TRUE(test::IsWellFormedXml(test::ReadBytes(svg.str()), &why)) << why;
  ASSERT_FALSE(Plot(rows, pdf.str()).has_value());
  EXPECT_TRUE(test::LooksLikePdf(test::ReadBytes(pdf.str())));
  EXPECT_GT(test::RenderPdf(pdf.str(), 36).width, 0);
}

// 3,000 cases: PDF pages of kPlotFacetsPerPage facets, each page (rendered at 72 dpi, one pixel per point)
// under 4,000 px wide; the PNG of 30 cases is three pages of the same width.
TEST(ReportPlotTest, ThreeThousandCasesStayUnderFourThousandPixelsWide) {
  std::vector<TrialResult> rows;
  for (int c = 0; c < 3000; ++c) {
    rows.push_back(Trial("mouse", true, 1 + c % 7, "case" + std::to_string(c)));
    rows.push_back(Trial("stylus", true, 1 + c % 5, "case" + std::to_string(c)));
  }
  test::TempPath pdf("many.pdf");
  std::vector<std::string> pages;
  ASSERT_FALSE(Plot(rows, pdf.str(), &pages).has_value());
  EXPECT_EQ(pages.size(), 1u);  // one file
  const test::Pixels first = test::RenderPdf(pdf.str(), 72);
  ASSERT_GT(first.width, 0);
  EXPECT_LT(first.width, 4000);
  const std::string bytes = test::ReadBytes(pdf.str());
  EXPECT_NE(bytes.find("/Count " + std::to_string(3000 / kPlotFacetsPerPage)), std::string::npos);

  rows.resize(60);  // 30 cases
  test::TempPath png("many.png");
  pages.clear();
  ASSERT_FALSE(Plot(rows, png.str(), &pages).has_value());
  ASSERT_EQ(pages.size(), 3u);
  for (const std::string& page : pages) {
    const test::Pixels p = test::LoadPng(page);
    EXPECT_GT(p.width, 0) << page;
    EXPECT_LT(p.width, 4000) << page;
    if (page != png.str()) std::filesystem::remove(page);
  }
  EXPECT_NE(pages[1].find("many-p2.png"), std::string::npos) << pages[1];
}

// One valid row with time 1e-300 s never finished (1e-15 s took 3 s).
TEST(ReportPlotTest, TinyTimesFinishAtOnce) {
  for (double t : {1e-300, 1e-15, 4.9e-324, 0.0}) {
    test::TempPath png("tiny.png");
    const auto start = std::chrono::steady_clock::now();
    ASSERT_FALSE(Plot({Trial("mouse", true, t)}, png.str()).has_value()) << t;
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    EXPECT_LT(s, 2.0) << t;
    EXPECT_GT(test::LoadPng(png.str()).width, 0) << t;
  }
}

TEST(ReportPlotTest, NoTrialsStillDrawsAndBadPathsAreErrors) {
  test::TempPath png("empty.png");
  EXPECT_FALSE(Plot({}, png.str()).has_value());
  EXPECT_GT(test::LoadPng(png.str()).width, 0);
  EXPECT_TRUE(Plot({Trial("mouse", true, 5)}, "/nonexistent/dir/p.png").has_value());
  const auto e = Plot({Trial("mouse", true, 5)}, "p.gif");
  ASSERT_TRUE(e.has_value());
  EXPECT_NE(e->find(".gif"), std::string::npos) << *e;
}

}  // namespace
}  // namespace kinhaptics::figures
