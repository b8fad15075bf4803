// Workspace-map figures: cell colours per panel, then figure.h draws the cells as an image, the curves as
// vectors, axes in metres, the legend and the title.
#include "map_image.h"

#include <cairo.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>

#include "kinhaptics/scenes/figure.h"

namespace kinhaptics::scenes {
namespace {

namespace mech = kinhaptics::mechanisms;

// Tint brightness follows the index so that the singular curves show as dark valleys in the tints too.
Color Tint(const Color& c, double index) {
  const double f = 0.7 + 0.3 * std::sqrt(std::clamp(index, 0.0, 1.0));
  return {c.r * f, c.g * f, c.b * f};
}

std::string ModeName(mech::MapMechanism m, int mode) {
  if (mode < 0) return m == mech::MapMechanism::kSerial ? "best of both postures" : "best of the 4 working modes";
  if (m == mech::MapMechanism::kSerial) return mode == 0 ? "posture +1" : "posture -1";
  const mech::WorkingMode wm = mech::kWorkingModes[static_cast<std::size_t>(mode)];
  return std::string("working mode (") + (wm.s1 > 0 ? "+" : "-") + "," + (wm.s2 > 0 ? "+" : "-") + ")";
}

const char* IndexName(MapIndex index) {
  switch (index) {
    case MapIndex::kJ: return "index_j = |sin \u03b82|";
    case MapIndex::kA: return "index_a = |sin(\u03b84 \u2212 \u03b83)|";
    case MapIndex::kB: return "index_b = |sin(\u03b83 \u2212 \u03b81) sin(\u03b84 \u2212 \u03b82)|";
    case MapIndex::kProduct: return "index_a \u00d7 index_b";
    case MapIndex::kLimit: return "1 \u2212 joint-limit index";
  }
  return "";
}

// The definer the index layer shows for one mode and cell, in [0, 1] with 1 safe.
double CellDefiner(const mech::WorkspaceMap& map, MapIndex index, int mode, std::size_t k) {
  const mech::ModeFields& f = map.modes[static_cast<std::size_t>(mode)];
  switch (index) {
    case MapIndex::kJ:
    case MapIndex::kProduct: return f.index[k];
    case MapIndex::kA: return f.index_a.empty() ? f.index[k] : f.index_a[k];
    case MapIndex::kB: return map.index_b.empty() ? f.index[k] : map.index_b[k];
    case MapIndex::kLimit: return 1.0 - f.limit_index[k];
  }
  return 0.0;
}

struct CurveLook {
  LineStyle line;
  std::string label;
};

// The GUI's line for a legend entry (legend.h: colour, width, dashes), with its dark outline.
LineStyle LegendLine(std::string_view key) {
  const LegendEntry* e = FindLegendEntry(key);
  if (e == nullptr) return LineStyle{kInk, 1};
  LineStyle st{ToColor(e->colour), e->width_px};
  if (e->style == LegendStyle::kDashedLine) {
    st.dash = e->dash_on_px;
    st.gap = e->dash_off_px;
  }
  st.casing = kCasing;
  return st;
}

CurveLook LookOf(mech::CurveKind kind, bool five_bar) {
  switch (kind) {
    case mech::CurveKind::kSerialSingularity:
      return {LegendLine("serial_singularity"),
              five_bar ? "serial (type-1) singularity, det B = 0" : "singularity, det J = 0"};
    case mech::CurveKind::kParallelSingularity:
      return {LegendLine("parallel_singularity"), "parallel (type-2) singularity, det A = 0"};
    case mech::CurveKind::kJointLimit: return {LegendLine("joint_limit"), "joint limit"};
    case mech::CurveKind::kReachBoundary:
      return {LineStyle{kReachBoundaryColor, 1.2, 0, 0, Color{0.35, 0.35, 0.35}}, "workspace boundary (all modes)"};
  }
  return {};
}

}  // namespace

std::vector<int> MapPanels(const mech::WorkspaceMap& map, const MapImageOptions& opt) {
  if (opt.mode >= 0) return {opt.mode};
  if (opt.layer == MapLayer::kIndex) return {-1};
  std::vector<int> panels;
  for (int m = 0; m < static_cast<int>(map.modes.size()); ++m) panels.push_back(m);
  return panels;
}

std::vector<std::uint8_t> MapPanelCells(const mech::WorkspaceMap& map, const MapImageOptions& opt, int panel_mode) {
  const int n_modes = static_cast<int>(map.modes.size());
  std::vector<std::uint8_t> rgb(static_cast<std::size_t>(map.Cells()) * 3);
  // The index colours in steps of 1/1024 (finer than 8-bit channels resolve), looked up per cell.
  constexpr int kSteps = 1024;
  std::array<std::array<std::uint8_t, 3>, kSteps + 1> lut{};
  for (int s = 0; s <= kSteps; ++s) {
    const Color c = DefinerColor(static_cast<double>(s) / kSteps);
    lut[static_cast<std::size_t>(s)] = {ColorByte(c.r), ColorByte(c.g), ColorByte(c.b)};
  }
  for (int j = 0; j < map.ny; ++j) {
    for (int i = 0; i < map.nx; ++i) {
      const std::size_t k = static_cast<std::size_t>(j) * map.nx + i;
      Color col = kUnreachableColor;
      int lut_index = -1;
      if (opt.layer == MapLayer::kIndex) {
        double best = -1.0;
        for (int m = 0; m < n_modes; ++m) {
          if ((panel_mode >= 0 && m != panel_mode) || !map.modes[static_cast<std::size_t>(m)].reachable[k]) continue;
          best = std::max(best, CellDefiner(map, opt.index, m, k));
        }
        if (best >= 0.0) lut_index = static_cast<int>((std::isfinite(best) ? std::min(best, 1.0) : 0.0) * kSteps + 0.5);
      } else if (panel_mode >= 0 && map.modes[static_cast<std::size_t>(panel_mode)].reachable[k]) {
        const mech::ModeFields& f = map.modes[static_cast<std::size_t>(panel_mode)];
        if (opt.layer == MapLayer::kModes) {
          col = Tint(AspectTint(static_cast<std::size_t>(panel_mode)), f.index[k]);
        } else {
          const int a = f.aspect[k];
          if (a < 0 || (opt.aspect >= 0 && a != opt.aspect)) {
            col = kNoAspectColor;
          } else {
            col = Tint(AspectTint(static_cast<std::size_t>(a)), f.index[k]);
          }
        }
      }
      const std::size_t out = (static_cast<std::size_t>(map.ny - 1 - j) * map.nx + i) * 3;
      if (lut_index >= 0) {
        const auto& c = lut[static_cast<std::size_t>(lut_index)];
        rgb[out] = c[0];
        rgb[out + 1] = c[1];
        rgb[out + 2] = c[2];
        continue;
      }
      rgb[out] = ColorByte(col.r);
      rgb[out + 1] = ColorByte(col.g);
      rgb[out + 2] = ColorByte(col.b);
    }
  }
  return rgb;
}

std::string MapLayerTitle(const mech::WorkspaceMap& map, const MapImageOptions& opt) {
  switch (opt.layer) {
    case MapLayer::kIndex:
      return std::string("Index layer: ") + IndexName(opt.index) + ", green 1 safe to red 0 " +
             (opt.index == MapIndex::kLimit ? "at a joint stop; " : "singular; ") +
             ModeName(map.mechanism, opt.mode);
    case MapLayer::kModes:
      return map.mechanism == mech::MapMechanism::kSerial
                 ? "Postures layer: where each posture (inverse solution) reaches, shaded by index_j"
                 : "Working-modes layer: where each of the four inverse solutions reaches, shaded by index_a \u00d7 index_b";
    case MapLayer::kAspects: {
      const bool limits = std::any_of(map.curves.begin(), map.curves.end(),
                                      [](const mech::Curve& c) { return c.kind == mech::CurveKind::kJointLimit; });
      std::string s = "Aspects layer: " + std::to_string(map.aspects.size()) + " singularity-free regions" +
                      (limits ? " within the joint limits" : "") + ", one tint each";
      if (opt.aspect >= 0) s += "; aspect " + std::to_string(opt.aspect) + " shown";
      return s;
    }
  }
  return "";
}

std::optional<std::string> WriteMapFigure(const mech::WorkspaceMap& map, const MapImageOptions& opt,
                                          const std::string& path, MapFigureSize* size) {
  const bool five_bar = map.mechanism == mech::MapMechanism::kFiveBar;
  const std::vector<int> panels = MapPanels(map, opt);
  // One figure unit per cell, panels at least 240 units wide so that the text fits.
  const double scale = std::max(1.0, 240.0 / map.nx);
  const double pw = map.nx * scale, ph = map.ny * scale;
  const int cols = panels.size() > 1 ? 2 : 1;
  const int rows = (static_cast<int>(panels.size()) + cols - 1) / cols;
  constexpr double kLeft = 62, kRight = 18, kGapX = 62, kCaptionH = 20, kTickH = 40, kMargin = 12;
  const double width = kLeft + cols * pw + (cols - 1) * kGapX + kRight;

  // Legend: the curve kinds present, the grounds, the colour bar of the index layer.
  bool has_kind[4] = {false, false, false, false};
  for (const mech::Curve& c : map.curves) has_kind[static_cast<int>(c.kind)] = true;
  std::vector<LegendItem> legend;
  for (const auto kind : {mech::CurveKind::kParallelSingularity, mech::CurveKind::kSerialSingularity,
                          mech::CurveKind::kJointLimit, mech::CurveKind::kReachBoundary}) {
    if (!has_kind[static_cast<int>(kind)]) continue;
    if (kind == mech::CurveKind::kReachBoundary && opt.layer != MapLayer::kIndex) continue;
    const CurveLook look = LookOf(kind, five_bar);
    legend.push_back({look.label, LegendItem::Kind::kLine, look.line});
  }
  legend.push_back({"no solution in the panel's mode(s)", LegendItem::Kind::kSwatch, {}, kUnreachableColor});
  if (opt.layer == MapLayer::kAspects) {
    legend.push_back({opt.aspect >= 0 ? "reachable, another aspect or none" : "reachable, in no aspect (on a curve)",
                      LegendItem::Kind::kSwatch, {}, kNoAspectColor});
  }

  // Measure the text first (a throw-away figure of the same format), then lay out.
  TextStyle title_style;
  title_style.size = 15;
  title_style.bold = true;
  title_style.max_width = width - 2 * kMargin;
  TextStyle sub_style;
  sub_style.size = 12;
  sub_style.max_width = width - 2 * kMargin;
  const std::string subtitle = MapLayerTitle(map, opt);
  double title_h = 0, sub_h = 0, legend_h = 0;
  int legend_cols = 2;
  {
    std::unique_ptr<Figure> probe;
    if (auto e = Figure::Create(path, width, 100, &probe)) return e;
    title_h = probe->MeasureText(opt.title, title_style).y;
    sub_h = probe->MeasureText(subtitle, sub_style).y;
    Point ls = probe->MeasureLegend(legend, legend_cols);
    while (ls.x > width - 2 * kMargin && legend_cols > 1) ls = probe->MeasureLegend(legend, --legend_cols);
    legend_h = ls.y;
  }
  const bool color_bar = opt.layer == MapLayer::kIndex;
  const double top = kMargin + title_h + 4 + sub_h + 10;
  const double panels_h = rows * (kCaptionH + ph + kTickH);
  const double legend_top = top + panels_h + 4;
  const double bar_block = color_bar ? 48 : 0;
  const double height = legend_top + legend_h + bar_block + kMargin;

  std::unique_ptr<Figure> fig;
  if (auto e = Figure::Create(path, width, height, &fig)) return e;
  fig->Text(kMargin, kMargin, opt.title, title_style);
  TextStyle sub = sub_style;
  fig->Text(kMargin, kMargin + title_h + 4, subtitle, sub);

  cairo_t* cr = fig->cairo();
  for (std::size_t p = 0; p < panels.size(); ++p) {
    const int c = static_cast<int>(p) % cols, r = static_cast<int>(p) / cols;
    const Rect area{kLeft + c * (pw + kGapX), top + r * (kCaptionH + ph + kTickH) + kCaptionH, pw, ph};
    const int mode = panels[p];
    std::string caption = ModeName(map.mechanism, mode);
    if (opt.layer == MapLayer::kAspects && mode >= 0) {
      const int count = map.AspectCount(mode);
      caption += ": " + std::to_string(count) + (count == 1 ? " aspect" : " aspects");
    }
    TextStyle cap;
    cap.size = 12;
    cap.bold = true;
    cap.v = Align::kEnd;
    fig->Text(area.x, area.y - 4, caption, cap);
    fig->Image(area, map.nx, map.ny, MapPanelCells(map, opt, mode));

    // Curves of this panel's mode and of every mode; the union's boundary on the union's panel only.
    PlotAxes ax{area, map.box.min_W.x(), map.box.max_W.x(), map.box.min_W.y(), map.box.max_W.y()};
    cairo_save(cr);
    cairo_rectangle(cr, area.x, area.y, area.w, area.h);
    cairo_clip(cr);
    for (int pass = 0; pass < 2; ++pass) {
      for (const mech::Curve& cv : map.curves) {
        const bool reach = cv.kind == mech::CurveKind::kReachBoundary;
        if (reach != (pass == 0)) continue;
        if (reach && mode >= 0) continue;
        if (mode >= 0 && cv.mode >= 0 && cv.mode != mode) continue;
        std::vector<Point> pts;
        pts.reserve(static_cast<std::size_t>(cv.end - cv.begin));
        for (int v = cv.begin; v < cv.end; ++v) {
          const Eigen::Vector2d& q = map.curve_points[static_cast<std::size_t>(v)];
          pts.push_back({ax.X(q.x()), ax.Y(q.y())});
        }
        fig->Polyline(pts, LookOf(cv.kind, five_bar).line, cv.closed);
      }
    }
    cairo_restore(cr);
    fig->DrawAxes(ax, "x [m]", "y [m]", std::nullopt, std::nullopt, false);
  }

  fig->Legend(kMargin, legend_top, legend, legend_cols);
  if (color_bar) {
    const double bar_w = std::min(260.0, width - 2 * kMargin);
    fig->ColorBar({kMargin, legend_top + legend_h + 20, bar_w, 10}, IndexName(opt.index),
                  opt.index == MapIndex::kLimit ? "at a stop" : "singular", "safe");
  }
  if (size != nullptr) *size = {width, height};
  return fig->Finish();
}

}  // namespace kinhaptics::scenes
