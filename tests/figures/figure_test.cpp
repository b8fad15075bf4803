// Tests figures/src/figure.cpp: the format follows the extension, each format is valid (PNG decodes, SVG is
// well-formed XML, PDF renders with pdftoppm), text is anti-aliased, ticks stay finite on any range, and
// write errors are reported.
#include "kinhaptics/figures/figure.h"

#include <cairo.h>
#include <gtest/gtest.h>

#include <zlib.h>

#include <cmath>
#include <cstring>
#include <random>

#include "kinhaptics/figures/png_file.h"

#include "figure_check.h"
#include "test_util.h"

namespace kinhaptics::figures {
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
  fig->Legend(250, 50,
              {{"parallel singularity", LegendItem::Kind::kLine, LineStyle{kParallelSingularColor, 3}},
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

// ImageXrgbRows writes a PNG's rows straight into its pixels where the image lands one to one; what Cairo's
// paint gives through ImageXrgb is the reference, at image tops between whole pixels (where Cairo blends the
// cut row, or samples the row above the image), over text and a disc beneath or drawn first (the paper then
// laid around it), with a line drawn over it; and where the image does not land one to one (a left edge
// between pixels, a scale, a clip).
TEST(FigureTest, ImageRowsGiveThePixelsOfTheImage) {
  const int w = 61, h = 37;
  std::vector<std::uint32_t> xrgb(static_cast<std::size_t>(w) * h);
  std::mt19937 rng(5);
  for (auto& px : xrgb) px = rng() & 0xffffffu;
  struct Case {
    Rect dst;
    bool clip;
    bool first;  // nothing drawn before the image
  };
  std::vector<Case> cases;
  for (double frac : {0.0, 0.25, 0.4296875, 0.5, 0.5078125, 0.75, 0.999}) {
    for (const bool first : {false, true}) {
      cases.push_back({{7, 10 + frac, w, h}, false, first});
      cases.push_back({{0, 63 - h + frac * 0.5, w, h}, false, first});  // at the left edge, near the bottom
    }
  }
  cases.push_back({{7.5, 10.25, w, h}, false, false});
  cases.push_back({{7, 10.25, w * 1.5, h * 1.25}, false, true});
  cases.push_back({{7, 10.25, w, h}, true, false});
  for (const Case& c : cases) {
    SCOPED_TRACE("dst " + std::to_string(c.dst.x) + ", " + std::to_string(c.dst.y) + ", " + std::to_string(c.dst.w) +
                 " x " + std::to_string(c.dst.h) + (c.clip ? ", clipped" : "") + (c.first ? ", first" : ""));
    test::Pixels p[2];
    for (int rows = 0; rows < 2; ++rows) {
      test::TempPath png(rows ? "rows.png" : "image.png");
      std::unique_ptr<Figure> fig;
      ASSERT_FALSE(Figure::Create(png.str(), 110, 64, &fig));
      if (!c.first) {
        fig->Disc({30, 12}, 9, kMouseColor);
        fig->Text(4, 2, "beneath the image", TextStyle{12, true});
      }
      if (c.clip) {
        cairo_save(fig->cairo());
        cairo_rectangle(fig->cairo(), 20.5, 0, 60, 64);
        cairo_clip(fig->cairo());
      }
      if (rows) {
        fig->ImageXrgbRows(c.dst, w, h, [&](int r, std::uint32_t* out) {
          ASSERT_GE(r, 0);
          ASSERT_LT(r, h);
          std::memcpy(out, xrgb.data() + static_cast<std::size_t>(r) * w, sizeof(std::uint32_t) * w);
        });
      } else {
        fig->ImageXrgb(c.dst, w, h, xrgb);
      }
      if (c.clip) cairo_restore(fig->cairo());
      if (c.first) fig->Text(4, 2, "over the paper", TextStyle{12, true});
      fig->Polyline({{0, 0}, {110, 64}}, LineStyle{kParallelSingularColor, 3});
      ASSERT_FALSE(fig->Finish());
      p[rows] = test::LoadPng(png.str());
    }
    ASSERT_EQ(p[1].width, 110);
    ASSERT_EQ(p[1].height, 64);
    EXPECT_TRUE(p[1].rgb == p[0].rgb);
    const auto corner = p[1].At(109, 0);  // the paper, which a PNG figure's pixels start with
    EXPECT_EQ(corner.r + corner.g + corner.b, 3 * 255);
  }
}

// png_file.cpp's encoder: every pixel comes back through two decoders, zlib's inflate (which also checks the
// Adler-32 sum) and stb_image, on pictures of every kind it meets (flat runs longer than a deflate match,
// gradients, noise, text-like detail) and on awkward sizes.
std::vector<std::uint8_t> Inflated(const std::string& png, int* width, int* height) {
  // Chunks after the 8-byte signature: length, type, data, CRC.
  std::string idat;
  std::size_t at = 8;
  while (at + 12 <= png.size()) {
    const std::uint32_t n = (std::uint32_t{static_cast<std::uint8_t>(png[at])} << 24) |
                            (std::uint32_t{static_cast<std::uint8_t>(png[at + 1])} << 16) |
                            (std::uint32_t{static_cast<std::uint8_t>(png[at + 2])} << 8) |
                            std::uint32_t{static_cast<std::uint8_t>(png[at + 3])};
    const std::string type = png.substr(at + 4, 4);
    if (type == "IHDR") {
      auto be = [&](std::size_t o) {
        return static_cast<int>((std::uint32_t{static_cast<std::uint8_t>(png[o])} << 24) |
                                (std::uint32_t{static_cast<std::uint8_t>(png[o + 1])} << 16) |
                                (std::uint32_t{static_cast<std::uint8_t>(png[o + 2])} << 8) |
                                std::uint32_t{static_cast<std::uint8_t>(png[o + 3])});
      };
      *width = be(at + 8);
      *height = be(at + 12);
    }
    if (type == "IDAT") idat += png.substr(at + 8, n);
    at += 12 + n;
  }
  const std::size_t line = static_cast<std::size_t>(*width) * 3 + 1;
  std::vector<std::uint8_t> raw(line * static_cast<std::size_t>(*height));
  uLongf size = static_cast<uLongf>(raw.size());
  if (uncompress(raw.data(), &size, reinterpret_cast<const Bytef*>(idat.data()), static_cast<uLong>(idat.size())) !=
          Z_OK ||
      size != raw.size()) {
    return {};
  }
  // Undo the filters this coder uses: 0 (none) and 2 (up).
  std::vector<std::uint8_t> rgb;
  for (int y = 0; y < *height; ++y) {
    const std::uint8_t* f = raw.data() + static_cast<std::size_t>(y) * line;
    if (f[0] != 0 && !(f[0] == 2 && y > 0)) return {};
    for (std::size_t i = 1; i < line; ++i) {
      const std::uint8_t up = f[0] == 2 ? rgb[rgb.size() - (line - 1)] : 0;
      rgb.push_back(static_cast<std::uint8_t>(f[i] + up));
    }
  }
  return rgb;
}

std::vector<std::uint8_t> Picture(int w, int h, int kind, unsigned seed) {
  std::mt19937 rng(seed);
  std::vector<std::uint8_t> rgb(static_cast<std::size_t>(w) * h * 3, 255);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      std::uint8_t* p = &rgb[(static_cast<std::size_t>(y) * w + x) * 3];
      const bool in_map = x > w / 5 && x < 4 * w / 5 && y > h / 6 && y < 5 * h / 6;
      if (kind == 0) {  // noise
        for (int c = 0; c < 3; ++c) p[c] = static_cast<std::uint8_t>(rng());
      } else if (kind == 1 && in_map) {  // a radial gradient on white, a dark ring, "text" specks
        const double r = std::hypot(x - w / 2.0, y - h / 2.0);
        p[0] = static_cast<std::uint8_t>(std::fmod(r * 3.7, 256));
        p[1] = static_cast<std::uint8_t>(255 - std::fmod(r * 1.3, 256));
        p[2] = 40;
        if (std::abs(r - h / 4.0) < 1.5) p[0] = p[1] = p[2] = 20;
      } else if (kind == 1 && rng() % 97 == 0) {
        p[0] = p[1] = p[2] = static_cast<std::uint8_t>(rng());
      } else if (kind == 2) {  // stripes of one colour, rows alike
        p[0] = static_cast<std::uint8_t>(x / 7);
        p[1] = 3;
        p[2] = static_cast<std::uint8_t>(x % 2);
      } else if (kind == 3) {  // rows alike but for one byte or two: runs of every length, over 258 and not
        p[0] = static_cast<std::uint8_t>(x / 5);
        p[1] = static_cast<std::uint8_t>(x % 3);
        p[2] = 9;
        const int at = (y * 131) % (3 * w), other = (y * 57 + 11) % (3 * w);
        if (3 * x <= at && at < 3 * x + 3) p[at - 3 * x] = static_cast<std::uint8_t>(y);
        if (y % 3 == 0 && 3 * x <= other && other < 3 * x + 3) p[other - 3 * x] ^= 0x5a;
      }
    }
  }
  return rgb;
}

TEST(PngFileTest, EveryPixelComesBackThroughZlibAndStb) {
  struct Case {
    int w, h, kind;
  };
  for (const Case c :
       {Case{1, 1, 0}, Case{1, 1, 1}, Case{2, 3, 0}, Case{3, 1, 2}, Case{7, 5, 1}, Case{86, 3, 2}, Case{87, 2, 1},
        Case{1000, 1, 2}, Case{300, 200, 1}, Case{301, 97, 0}, Case{640, 480, 1}, Case{513, 300, 2}, Case{1, 700, 1},
        Case{1366, 3, 2}, Case{2731, 2, 0},  // rows over 4096 bytes: Adler-32 in blocks
        Case{400, 300, 3}, Case{87, 40, 3}, Case{1000, 100, 3}}) {
    SCOPED_TRACE(std::to_string(c.w) + " x " + std::to_string(c.h) + " kind " + std::to_string(c.kind));
    const std::vector<std::uint8_t> rgb = Picture(c.w, c.h, c.kind, static_cast<unsigned>(c.w * 31 + c.h));
    std::string png;
    ASSERT_FALSE(EncodePng(c.w, c.h, rgb.data(), &png));
    int w = 0, h = 0;
    EXPECT_EQ(Inflated(png, &w, &h), rgb);
    EXPECT_EQ(w, c.w);
    EXPECT_EQ(h, c.h);
    int sw = 0, sh = 0, channels = 0;
    unsigned char* data = stbi_load_from_memory(reinterpret_cast<const unsigned char*>(png.data()),
                                                static_cast<int>(png.size()), &sw, &sh, &channels, 3);
    ASSERT_NE(data, nullptr) << stbi_failure_reason();
    EXPECT_EQ(std::vector<std::uint8_t>(data, data + rgb.size()), rgb);
    stbi_image_free(data);

    // The same picture from Cairo's 32-bit rows (with padding beyond the row) gives the same file.
    const std::size_t stride = static_cast<std::size_t>(c.w) * 4 + 12;
    std::vector<std::uint8_t> xrgb(stride * c.h, 0xab);
    for (int y = 0; y < c.h; ++y) {
      for (int x = 0; x < c.w; ++x) {
        const std::uint8_t* p = &rgb[(static_cast<std::size_t>(y) * c.w + x) * 3];
        const std::uint32_t px = (std::uint32_t{p[0]} << 16) | (std::uint32_t{p[1]} << 8) | p[2] | 0xff000000u;
        std::memcpy(&xrgb[static_cast<std::size_t>(y) * stride + static_cast<std::size_t>(x) * 4], &px, 4);
      }
    }
    std::string png32;
    ASSERT_FALSE(EncodePngXrgb(c.w, c.h, xrgb.data(), stride, &png32));
    EXPECT_EQ(png32, png);
  }
}

TEST(PngFileTest, FiguresCompressLikeZlibAndNoiseDoesNotGrowMuch) {
  // A figure-like picture: flat ground, a shaded disc, specks. zlib at level 1 as the yardstick.
  const int w = 640, h = 480;
  for (int kind : {1, 0}) {
    const std::vector<std::uint8_t> rgb = Picture(w, h, kind, 7);
    std::string png;
    ASSERT_FALSE(EncodePng(w, h, rgb.data(), &png));
    uLongf zsize = compressBound(static_cast<uLong>(rgb.size() + h));
    std::vector<std::uint8_t> z(zsize);
    std::vector<std::uint8_t> raw;
    for (int y = 0; y < h; ++y) {
      raw.push_back(0);
      raw.insert(raw.end(), rgb.begin() + static_cast<std::ptrdiff_t>(y) * w * 3,
                 rgb.begin() + static_cast<std::ptrdiff_t>(y + 1) * w * 3);
    }
    ASSERT_EQ(compress2(z.data(), &zsize, raw.data(), static_cast<uLong>(raw.size()), 1), Z_OK);
    if (kind == 1) {
      EXPECT_LT(png.size(), zsize * 3 / 2) << "figure: ours " << png.size() << " B, zlib " << zsize << " B";
    } else {
      EXPECT_LT(png.size(), rgb.size() * 21 / 20) << "noise: " << png.size() << " B for " << rgb.size() << " B";
    }
  }
}

}  // namespace
}  // namespace kinhaptics::figures
