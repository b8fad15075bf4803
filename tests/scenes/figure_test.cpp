// Tests scenes/src/figure.cpp: the format follows the extension, each format is valid (PNG decodes, SVG is
// well-formed XML, PDF renders with pdftoppm), text is anti-aliased, ticks stay finite on any range, and
// write errors are reported.
#include "kinhaptics/scenes/figure.h"

#include <gtest/gtest.h>

#include <cmath>

#include "figure_check.h"
#include "test_util.h"

namespace kinhaptics::scenes {
namespace {

// A small figure with every helper: axes, a line, markers, a legend, a colour bar, a title.
std::optional<std::string> DrawSample(const std::string& path) {
  std::unique_ptr<Figure> fig;
  if (auto e = Figure::Create(path, 400, 300, &fig)) return e;
  PlotAxes ax{{60, 40, 300, 180}, 0, 10, 0, 5};
  fig->DrawAxes(ax, "trial [-]", "time [s]");
  fig->Polyline({{ax.X(0), ax.Y(1)}, {ax.X(10), ax.Y(4)}}, LineStyle{kParallelSingularColor, 3});
  fig->Disc({ax.X(5), ax.Y(2.5)}, 4, kMouseColor);
  fig->Text(200, 8, "Sample: mechanism, geometry, layer", TextStyle{14, true, kInk, Align::kCenter});
  fig->Legend(250, 50, {{"parallel singularity", LegendItem::Kind::kLine, LineStyle{kParallelSingularColor, 3}},
                        {"mouse", LegendItem::Kind::kDot, {}, kMouseColor}});
  fig->ColorBar({60, 260, 150, 10}, "index", "danger", "safe");
  return fig->Finish();
}

TEST(FigureTest, FormatFollowsTheExtension) {
  EXPECT_EQ(FigureFormatOf("a/b.png"), FigureFormat::kPng);
  EXPECT_EQ(FigureFormatOf("B.SVG"), FigureFormat::kSvg);
  EXPECT_EQ(FigureFormatOf("x.Pdf"), FigureFormat::kPdf);
  EXPECT_FALSE(FigureFormatOf("x.jpg"));
  EXPECT_FALSE(FigureFormatOf("png"));
  std::unique_ptr<Figure> fig;
  const auto e = Figure::Create("out.jpg", 100, 100, &fig);
  ASSERT_TRUE(e);
  EXPECT_NE(e->find("out.jpg"), std::string::npos) << *e;
  EXPECT_NE(e->find(".jpg"), std::string::npos) << *e;
  EXPECT_EQ(fig, nullptr);
}

TEST(FigureTest, RefusesImpossibleSizes) {
  std::unique_ptr<Figure> fig;
  EXPECT_TRUE(Figure::Create("a.png", 0, 100, &fig));
  EXPECT_TRUE(Figure::Create("a.png", 100, 40000, &fig));
  EXPECT_TRUE(Figure::Create("a.png", std::nan(""), 100, &fig));
  EXPECT_EQ(fig, nullptr);
}

TEST(FigureTest, PngHasTheSizeAndAntiAliasedText) {
  test::TempPath png("fig.png");
  ASSERT_FALSE(DrawSample(png.str()));
  const test::Pixels p = test::LoadPng(png.str());
  ASSERT_EQ(p.width, 400);
  ASSERT_EQ(p.height, 300);
  EXPECT_GT(test::CountGreyLevels(p), 20);  // a bitmap font has two levels, anti-aliased text dozens
  // The parallel-singularity magenta of the line is there.
  bool magenta = false;
  for (int y = 0; y < p.height && !magenta; ++y) {
    for (int x = 0; x < p.width && !magenta; ++x) {
      const auto c = p.At(x, y);
      magenta = c.r == 255 && c.g == 38 && c.b == 140;
    }
  }
  EXPECT_TRUE(magenta);
}

TEST(FigureTest, SvgIsWellFormedXmlWithItsSize) {
  test::TempPath svg("fig.svg");
  ASSERT_FALSE(DrawSample(svg.str()));
  const std::string text = test::ReadFile(svg.str());
  std::string why;
  EXPECT_TRUE(test::IsWellFormedXml(text, &why)) << why;
  EXPECT_NE(text.find("<svg"), std::string::npos);
  EXPECT_NE(text.find("width=\"400pt\""), std::string::npos);
}

TEST(FigureTest, PdfStartsWithItsHeaderAndRenders) {
  test::TempPath pdf("fig.pdf");
  ASSERT_FALSE(DrawSample(pdf.str()));
  EXPECT_TRUE(test::LooksLikePdf(test::ReadFile(pdf.str())));
  const test::Pixels p = test::RenderPdf(pdf.str(), 72);  // 72 dpi: one pixel per point
  ASSERT_GT(p.width, 0) << "pdftoppm could not read " << pdf.str();
  EXPECT_NEAR(p.width, 400, 1);
  EXPECT_NEAR(p.height, 300, 1);
  EXPECT_GT(test::CountGreyLevels(p), 20);
}

TEST(FigureTest, WriteErrorsAreReported) {
  for (const char* ext : {"png", "svg", "pdf"}) {
    const std::string path = std::string("/nonexistent-folder/fig.") + ext;
    const auto e = DrawSample(path);
    ASSERT_TRUE(e) << ext;
    EXPECT_NE(e->find(path), std::string::npos) << *e;
    EXPECT_NE(e->find("cannot write"), std::string::npos) << *e;
  }
}

TEST(FigureTest, NiceTicksAreRoundAndBoundedOnAnyRange) {
  EXPECT_EQ(NiceTicks(0, 10, 5), (std::vector<double>{0, 2, 4, 6, 8, 10}));
  EXPECT_EQ(NiceTicks(0, 1, 4), (std::vector<double>{0, 0.5, 1}));  // steps are 1, 2 or 5 times 10^k
  const auto t = NiceTicks(0.3, 2.7, 6);
  ASSERT_FALSE(t.empty());
  EXPECT_GE(t.front(), 0.3);
  EXPECT_LE(t.back(), 2.7);
  for (double lo_hi : {1e-300, 1e-15, 1e-320, 0.0}) {
    const auto ticks = NiceTicks(0, lo_hi, 6);
    EXPECT_FALSE(ticks.empty()) << lo_hi;
    EXPECT_LE(ticks.size(), 8u) << lo_hi;
  }
  EXPECT_LE(NiceTicks(1e9, 1e9 + 1e-6, 6).size(), 8u);
  EXPECT_TRUE(NiceTicks(0, std::nan(""), 6).empty());
  EXPECT_EQ(TickLabel(1e-17, 0.1), "0");
  EXPECT_EQ(TickLabel(2.5, 0.5), "2.5");
}

}  // namespace
}  // namespace kinhaptics::scenes
