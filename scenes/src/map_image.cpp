#include "map_image.h"

#include "kinhaptics/scenes/png_file.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace kinhaptics::scenes {
namespace {

namespace mech = kinhaptics::mechanisms;

// 5x7 glyphs, one byte per row (bit 4 = leftmost dot), for ' ' .. 'Z'; lower case maps to upper case.
constexpr int kGlyphW = 5, kGlyphH = 7;
struct Glyph {
  char c;
  std::array<std::uint8_t, kGlyphH> rows;
};
constexpr Glyph kGlyphs[] = {
    {' ', {0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00}}, {'!', {0x04, 0x04, 0x04, 0x04, 0x04, 0x00, 0x04}},
    {'%', {0x18, 0x19, 0x02, 0x04, 0x08, 0x13, 0x03}}, {'\'', {0x0C, 0x04, 0x08, 0x00, 0x00, 0x00, 0x00}},
    {'(', {0x02, 0x04, 0x08, 0x08, 0x08, 0x04, 0x02}}, {')', {0x08, 0x04, 0x02, 0x02, 0x02, 0x04, 0x08}},
    {'*', {0x00, 0x04, 0x15, 0x0E, 0x15, 0x04, 0x00}}, {'+', {0x00, 0x04, 0x04, 0x1F, 0x04, 0x04, 0x00}},
    {',', {0x00, 0x00, 0x00, 0x00, 0x0C, 0x04, 0x08}}, {'-', {0x00, 0x00, 0x00, 0x1F, 0x00, 0x00, 0x00}},
    {'.', {0x00, 0x00, 0x00, 0x00, 0x00, 0x0C, 0x0C}}, {'/', {0x00, 0x01, 0x02, 0x04, 0x08, 0x10, 0x00}},
    {'0', {0x0E, 0x11, 0x13, 0x15, 0x19, 0x11, 0x0E}}, {'1', {0x04, 0x0C, 0x04, 0x04, 0x04, 0x04, 0x0E}},
    {'2', {0x0E, 0x11, 0x01, 0x02, 0x04, 0x08, 0x1F}}, {'3', {0x1F, 0x02, 0x04, 0x02, 0x01, 0x11, 0x0E}},
    {'4', {0x02, 0x06, 0x0A, 0x12, 0x1F, 0x02, 0x02}}, {'5', {0x1F, 0x10, 0x1E, 0x01, 0x01, 0x11, 0x0E}},
    {'6', {0x06, 0x08, 0x10, 0x1E, 0x11, 0x11, 0x0E}}, {'7', {0x1F, 0x01, 0x02, 0x04, 0x08, 0x08, 0x08}},
    {'8', {0x0E, 0x11, 0x11, 0x0E, 0x11, 0x11, 0x0E}}, {'9', {0x0E, 0x11, 0x11, 0x0F, 0x01, 0x02, 0x0C}},
    {':', {0x00, 0x0C, 0x0C, 0x00, 0x0C, 0x0C, 0x00}}, {';', {0x00, 0x0C, 0x0C, 0x00, 0x0C, 0x04, 0x08}},
    {'<', {0x02, 0x04, 0x08, 0x10, 0x08, 0x04, 0x02}}, {'=', {0x00, 0x00, 0x1F, 0x00, 0x1F, 0x00, 0x00}},
    {'>', {0x08, 0x04, 0x02, 0x01, 0x02, 0x04, 0x08}}, {'?', {0x0E, 0x11, 0x01, 0x02, 0x04, 0x00, 0x04}},
    {'A', {0x0E, 0x11, 0x11, 0x1F, 0x11, 0x11, 0x11}}, {'B', {0x1E, 0x11, 0x11, 0x1E, 0x11, 0x11, 0x1E}},
    {'C', {0x0E, 0x11, 0x10, 0x10, 0x10, 0x11, 0x0E}}, {'D', {0x1C, 0x12, 0x11, 0x11, 0x11, 0x12, 0x1C}},
    {'E', {0x1F, 0x10, 0x10, 0x1E, 0x10, 0x10, 0x1F}}, {'F', {0x1F, 0x10, 0x10, 0x1E, 0x10, 0x10, 0x10}},
    {'G', {0x0E, 0x11, 0x10, 0x17, 0x11, 0x11, 0x0F}}, {'H', {0x11, 0x11, 0x11, 0x1F, 0x11, 0x11, 0x11}},
    {'I', {0x0E, 0x04, 0x04, 0x04, 0x04, 0x04, 0x0E}}, {'J', {0x07, 0x02, 0x02, 0x02, 0x02, 0x12, 0x0C}},
    {'K', {0x11, 0x12, 0x14, 0x18, 0x14, 0x12, 0x11}}, {'L', {0x10, 0x10, 0x10, 0x10, 0x10, 0x10, 0x1F}},
    {'M', {0x11, 0x1B, 0x15, 0x15, 0x11, 0x11, 0x11}}, {'N', {0x11, 0x11, 0x19, 0x15, 0x13, 0x11, 0x11}},
    {'O', {0x0E, 0x11, 0x11, 0x11, 0x11, 0x11, 0x0E}}, {'P', {0x1E, 0x11, 0x11, 0x1E, 0x10, 0x10, 0x10}},
    {'Q', {0x0E, 0x11, 0x11, 0x11, 0x15, 0x12, 0x0D}}, {'R', {0x1E, 0x11, 0x11, 0x1E, 0x14, 0x12, 0x11}},
    {'S', {0x0F, 0x10, 0x10, 0x0E, 0x01, 0x01, 0x1E}}, {'T', {0x1F, 0x04, 0x04, 0x04, 0x04, 0x04, 0x04}},
    {'U', {0x11, 0x11, 0x11, 0x11, 0x11, 0x11, 0x0E}}, {'V', {0x11, 0x11, 0x11, 0x11, 0x11, 0x0A, 0x04}},
    {'W', {0x11, 0x11, 0x11, 0x15, 0x15, 0x15, 0x0A}}, {'X', {0x11, 0x11, 0x0A, 0x04, 0x0A, 0x11, 0x11}},
    {'Y', {0x11, 0x11, 0x11, 0x0A, 0x04, 0x04, 0x04}}, {'Z', {0x1F, 0x01, 0x02, 0x04, 0x08, 0x10, 0x1F}},
    {'[', {0x0E, 0x08, 0x08, 0x08, 0x08, 0x08, 0x0E}}, {']', {0x0E, 0x02, 0x02, 0x02, 0x02, 0x02, 0x0E}},
    {'_', {0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x1F}}, {'|', {0x04, 0x04, 0x04, 0x04, 0x04, 0x04, 0x04}},
};

const Glyph& FindGlyph(char c) {
  if (c >= 'a' && c <= 'z') c = static_cast<char>(c - 'a' + 'A');
  for (const Glyph& g : kGlyphs) {
    if (g.c == c) return g;
  }
  for (const Glyph& g : kGlyphs) {
    if (g.c == '?') return g;
  }
  return kGlyphs[0];
}

// Distinct tints (Okabe-Ito and Tol's muted palette), none close to the curves' pure blue, black, magenta.
constexpr Rgb kTints[] = {{230, 159, 0},   {86, 180, 233},  {0, 158, 115},   {240, 228, 66},
                          {213, 94, 0},    {204, 121, 167}, {153, 153, 51},  {136, 204, 238},
                          {68, 170, 153},  {221, 204, 119}, {170, 68, 153},  {117, 112, 179}};
constexpr int kTintCount = static_cast<int>(sizeof(kTints) / sizeof(kTints[0]));

Rgb Shade(Rgb c, double f) {
  auto s = [f](std::uint8_t v) { return static_cast<std::uint8_t>(std::clamp(v * f, 0.0, 255.0)); };
  return {s(c.r), s(c.g), s(c.b)};
}

// Tint brightness follows the index so that the singular curves show as dark valleys in the tints too.
Rgb Tint(Rgb c, double index) { return Shade(c, 0.7 + 0.3 * std::sqrt(std::clamp(index, 0.0, 1.0))); }

std::string ModeName(mech::MapMechanism m, int mode) {
  if (m == mech::MapMechanism::kSerial) return mode == 0 ? "POSTURE +1" : "POSTURE -1";
  const mech::WorkingMode wm = mech::kWorkingModes[mode];
  return std::string("MODE (") + (wm.s1 > 0 ? "+" : "-") + "," + (wm.s2 > 0 ? "+" : "-") + ")";
}

const char* IndexName(MapIndex index) {
  switch (index) {
    case MapIndex::kJ: return "INDEX_J = |SIN T2|";
    case MapIndex::kA: return "INDEX_A = |SIN(T4-T3)|";
    case MapIndex::kB: return "INDEX_B = |SIN(T3-T1) SIN(T4-T2)|";
    case MapIndex::kProduct: return "INDEX_A * INDEX_B";
    case MapIndex::kLimit: return "1 - JOINT-LIMIT INDEX";
  }
  return "";
}

// The definer the index layer shows for one mode and cell, in [0, 1] with 1 safe.
double CellDefiner(const mech::WorkspaceMap& map, MapIndex index, int mode, int k) {
  const mech::ModeFields& f = map.modes[mode];
  switch (index) {
    case MapIndex::kJ:
    case MapIndex::kProduct: return f.index[k];
    case MapIndex::kA: return f.index_a.empty() ? f.index[k] : f.index_a[k];
    case MapIndex::kB: return map.index_b.empty() ? f.index[k] : map.index_b[k];
    case MapIndex::kLimit: return 1.0 - f.limit_index[k];
  }
  return 0.0;
}

std::vector<std::string> WrapWords(const std::string& text, int max_chars) {
  std::vector<std::string> lines;
  std::istringstream is(text);
  std::string word, line;
  while (is >> word) {
    if (!line.empty() && static_cast<int>(line.size() + 1 + word.size()) > max_chars) {
      lines.push_back(line);
      line.clear();
    }
    line += (line.empty() ? "" : " ") + word;
  }
  if (!line.empty()) lines.push_back(line);
  return lines;
}

// A square brush of side t at (x, y).
void Dot(RgbImage& img, int x, int y, int t, Rgb c, int x0, int y0, int x1, int y1) {
  for (int dy = 0; dy < t; ++dy) {
    for (int dx = 0; dx < t; ++dx) {
      const int px = x + dx - t / 2, py = y + dy - t / 2;
      if (px >= x0 && px < x1 && py >= y0 && py < y1) img.Set(px, py, c);
    }
  }
}

struct CurveStyle {
  Rgb color;
  int thickness;
  bool dashed;
};

CurveStyle StyleOf(mech::CurveKind kind, int scale) {
  switch (kind) {
    case mech::CurveKind::kSerialSingularity: return {kSerialCurveColor, 2 * scale, false};
    case mech::CurveKind::kParallelSingularity: return {kParallelCurveColor, 2 * scale, false};
    case mech::CurveKind::kJointLimit: return {kLimitCurveColor, 2 * scale, true};
    case mech::CurveKind::kReachBoundary: return {kReachCurveColor, 1, false};
  }
  return {kSerialCurveColor, 1, false};
}

// Draws a polyline from (xa, ya) to (xb, yb) in pixels, clipped to [x0, x1) x [y0, y1); dash phase in px.
void Line(RgbImage& img, double xa, double ya, double xb, double yb, const CurveStyle& st, double* phase, int x0,
          int y0, int x1, int y1) {
  const double len = std::hypot(xb - xa, yb - ya);
  const int steps = std::max(1, static_cast<int>(std::ceil(len * 2.0)));
  for (int s = 0; s <= steps; ++s) {
    const double t = static_cast<double>(s) / steps;
    const double along = *phase + t * len;
    if (st.dashed && std::fmod(along, 10.0) >= 6.0) continue;
    Dot(img, static_cast<int>(std::floor(xa + t * (xb - xa))), static_cast<int>(std::floor(ya + t * (yb - ya))),
        st.thickness, st.color, x0, y0, x1, y1);
  }
  *phase += len;
}

struct Panel {
  int x = 0, y = 0;  // top-left pixel of the cells
  int mode = -1;     // -1: union of the modes
  std::string caption;
};

}  // namespace

void RgbImage::Resize(int w, int h, Rgb fill) {
  width = w;
  height = h;
  rgb.assign(static_cast<std::size_t>(w) * h * 3, 0);
  for (std::size_t i = 0; i < rgb.size(); i += 3) {
    rgb[i] = fill.r;
    rgb[i + 1] = fill.g;
    rgb[i + 2] = fill.b;
  }
}

void RgbImage::Set(int x, int y, Rgb c) {
  if (x < 0 || y < 0 || x >= width || y >= height) return;
  const std::size_t i = (static_cast<std::size_t>(y) * width + x) * 3;
  rgb[i] = c.r;
  rgb[i + 1] = c.g;
  rgb[i + 2] = c.b;
}

Rgb RgbImage::At(int x, int y) const {
  const std::size_t i = (static_cast<std::size_t>(y) * width + x) * 3;
  return {rgb[i], rgb[i + 1], rgb[i + 2]};
}

Rgb IndexColor(double index) {
  const double t = std::isfinite(index) ? std::clamp(index, 0.0, 1.0) : 0.0;
  // red (215, 25, 28) -> yellow (250, 230, 40) -> green (26, 150, 65)
  auto mix = [](double a, double b, double u) { return static_cast<std::uint8_t>(std::lround(a + (b - a) * u)); };
  if (t < 0.5) {
    const double u = t / 0.5;
    return {mix(215, 250, u), mix(25, 230, u), mix(28, 40, u)};
  }
  const double u = (t - 0.5) / 0.5;
  return {mix(250, 26, u), mix(230, 150, u), mix(40, 65, u)};
}

int TextWidth(std::string_view text, int scale) { return static_cast<int>(text.size()) * (kGlyphW + 1) * scale; }

void DrawText(RgbImage& image, int x, int y, std::string_view text, Rgb color, int scale) {
  for (char ch : text) {
    const Glyph& g = FindGlyph(ch);
    for (int r = 0; r < kGlyphH; ++r) {
      for (int c = 0; c < kGlyphW; ++c) {
        if (((g.rows[r] >> (kGlyphW - 1 - c)) & 1) == 0) continue;
        for (int sy = 0; sy < scale; ++sy) {
          for (int sx = 0; sx < scale; ++sx) image.Set(x + c * scale + sx, y + r * scale + sy, color);
        }
      }
    }
    x += (kGlyphW + 1) * scale;
  }
}

RgbImage RenderMapImage(const mech::WorkspaceMap& map, const MapImageOptions& opt) {
  const int n_modes = static_cast<int>(map.modes.size());
  const bool one_panel = opt.layer == MapLayer::kIndex || opt.mode >= 0;
  std::vector<Panel> panels;
  if (one_panel) {
    Panel p;
    p.mode = opt.mode;
    panels.push_back(p);
  } else {
    for (int m = 0; m < n_modes; ++m) {
      Panel p;
      p.mode = m;
      panels.push_back(p);
    }
  }
  for (Panel& p : panels) {
    if (p.mode < 0) {
      p.caption = map.mechanism == mech::MapMechanism::kSerial ? "BEST OF BOTH POSTURES" : "BEST OF THE 4 WORKING MODES";
    } else {
      p.caption = ModeName(map.mechanism, p.mode);
      if (opt.layer == MapLayer::kAspects) {
        const int count = map.AspectCount(p.mode);
        p.caption += ": " + std::to_string(count) + (count == 1 ? " ASPECT" : " ASPECTS");
      }
    }
  }
  const int cols = panels.size() > 1 ? 2 : 1;
  const int rows = (static_cast<int>(panels.size()) + cols - 1) / cols;
  constexpr int kPad = 8;
  const int width = std::max(320, kPad + cols * (map.nx + kPad));
  const int scale = width >= 480 ? 2 : 1;
  const int line_h = (kGlyphH + 3) * scale;
  const int max_chars = (width - 2 * kPad) / ((kGlyphW + 1) * scale);

  // Title: the caller's lines, then what the layer shows.
  std::string what;
  switch (opt.layer) {
    case MapLayer::kIndex: what = std::string("LAYER INDEX: ") + IndexName(opt.index); break;
    case MapLayer::kModes: what = "LAYER MODES: CELLS WHERE EACH MODE HAS A SOLUTION, SHADED BY ITS INDEX"; break;
    case MapLayer::kAspects:
      what = "LAYER ASPECTS: " + std::to_string(map.aspects.size()) + " SINGULARITY-FREE REGIONS, ONE TINT EACH";
      break;
  }
  std::vector<std::string> title;
  for (const std::string& t : {opt.title, what}) {
    for (auto& l : WrapWords(t, max_chars)) title.push_back(l);
  }

  // Legend: the curve kinds present, the colour bar, the background.
  bool has_kind[4] = {false, false, false, false};
  for (const mech::Curve& c : map.curves) has_kind[static_cast<int>(c.kind)] = true;
  struct LegendItem {
    CurveStyle style;
    std::string text;
  };
  std::vector<LegendItem> legend;
  const bool five_bar = map.mechanism == mech::MapMechanism::kFiveBar;
  if (has_kind[0]) {
    legend.push_back({StyleOf(mech::CurveKind::kSerialSingularity, scale),
                      five_bar ? "SERIAL SINGULARITY, DET B = 0" : "SINGULARITY, DET J = 0"});
  }
  if (has_kind[1]) legend.push_back({StyleOf(mech::CurveKind::kParallelSingularity, scale), "PARALLEL SINGULARITY, DET A = 0"});
  if (has_kind[2]) legend.push_back({StyleOf(mech::CurveKind::kJointLimit, scale), "JOINT LIMIT"});
  legend.push_back({{kUnreachableColor, 0, false}, "NO SOLUTION"});
  if (opt.layer == MapLayer::kAspects) legend.push_back({{kNoAspectColor, 0, false}, "IN NO ASPECT"});
  const bool color_bar = opt.layer == MapLayer::kIndex;

  const int title_h = static_cast<int>(title.size()) * line_h;
  const int panel_block = rows * (line_h + map.ny + kPad);
  const int legend_h = static_cast<int>(legend.size()) * line_h + (color_bar ? 2 * line_h : 0);
  const int height = kPad + title_h + kPad + panel_block + legend_h + kPad;
  RgbImage img;
  img.Resize(width, height, Rgb{255, 255, 255});

  int y = kPad;
  for (const std::string& l : title) {
    DrawText(img, kPad, y, l, Rgb{0, 0, 0}, scale);
    y += line_h;
  }
  y += kPad;
  for (std::size_t p = 0; p < panels.size(); ++p) {
    const int c = static_cast<int>(p) % cols, r = static_cast<int>(p) / cols;
    panels[p].x = kPad + c * (map.nx + kPad);
    panels[p].y = y + r * (line_h + map.ny + kPad) + line_h;
  }

  for (const Panel& p : panels) {
    DrawText(img, p.x, p.y - line_h, p.caption, Rgb{0, 0, 0}, scale);
    for (int j = 0; j < map.ny; ++j) {
      for (int i = 0; i < map.nx; ++i) {
        const int k = j * map.nx + i;
        Rgb col = kUnreachableColor;
        if (opt.layer == MapLayer::kIndex) {
          double best = -1.0;
          for (int m = 0; m < n_modes; ++m) {
            if ((p.mode >= 0 && m != p.mode) || !map.modes[m].reachable[k]) continue;
            best = std::max(best, CellDefiner(map, opt.index, m, k));
          }
          if (best >= 0.0) col = IndexColor(best);
        } else if (map.modes[p.mode].reachable[k]) {
          const double index = map.modes[p.mode].index[k];
          if (opt.layer == MapLayer::kModes) {
            col = Tint(kTints[p.mode % kTintCount], index);
          } else {
            const int a = map.modes[p.mode].aspect[k];
            col = a < 0 ? kNoAspectColor : Tint(kTints[a % kTintCount], index);
          }
        }
        img.Set(p.x + i, p.y + map.ny - 1 - j, col);
      }
    }
    // Curves of this panel's mode (and those of every mode), the thin reach boundary first.
    for (int pass = 0; pass < 2; ++pass) {
      for (const mech::Curve& c : map.curves) {
        const bool reach = c.kind == mech::CurveKind::kReachBoundary;
        if (reach != (pass == 0)) continue;
        if (reach && p.mode >= 0) continue;  // the union's boundary belongs to the union's panel only
        if (p.mode >= 0 && c.mode >= 0 && c.mode != p.mode) continue;
        const CurveStyle st = StyleOf(c.kind, scale);
        auto px = [&](const Eigen::Vector2d& q) { return p.x + (q.x() - map.box.min_W.x()) / map.dx; };
        auto py = [&](const Eigen::Vector2d& q) { return p.y + map.ny - (q.y() - map.box.min_W.y()) / map.dy; };
        double phase = 0.0;
        const int n = c.end - c.begin;
        for (int v = 0; v + 1 < n + (c.closed ? 1 : 0); ++v) {
          const Eigen::Vector2d& a = map.curve_points[c.begin + v];
          const Eigen::Vector2d& b = map.curve_points[c.begin + (v + 1) % n];
          Line(img, px(a), py(a), px(b), py(b), st, &phase, p.x, p.y, p.x + map.nx, p.y + map.ny);
        }
      }
    }
  }

  y += panel_block;
  const int swatch = 24 * scale;
  for (const LegendItem& item : legend) {
    const int cy = y + (kGlyphH * scale) / 2;
    if (item.style.thickness == 0) {
      for (int yy = y; yy < y + kGlyphH * scale; ++yy) {
        for (int xx = kPad; xx < kPad + swatch; ++xx) img.Set(xx, yy, item.style.color);
      }
    } else {
      double phase = 0.0;
      Line(img, kPad, cy, kPad + swatch, cy, item.style, &phase, 0, 0, width, height);
    }
    DrawText(img, kPad + swatch + 4 * scale, y, item.text, Rgb{0, 0, 0}, scale);
    y += line_h;
  }
  if (color_bar) {
    const int bar_w = std::min(width - 2 * kPad, 200 * scale);
    for (int xx = 0; xx < bar_w; ++xx) {
      const Rgb c = IndexColor(static_cast<double>(xx) / (bar_w - 1));
      for (int yy = y; yy < y + kGlyphH * scale; ++yy) img.Set(kPad + xx, yy, c);
    }
    y += line_h;
    DrawText(img, kPad, y, "0 DANGER", Rgb{0, 0, 0}, scale);
    DrawText(img, kPad + bar_w - TextWidth("1 SAFE", scale), y, "1 SAFE", Rgb{0, 0, 0}, scale);
  }
  return img;
}

std::optional<std::string> WritePng(const std::string& path, const RgbImage& image) {
  return WritePngFile(path, image.width, image.height, image.rgb.data());
}

}  // namespace kinhaptics::scenes
