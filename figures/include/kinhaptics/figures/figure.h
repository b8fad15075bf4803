#pragma once
/// Figures for slides and papers: one Cairo surface chosen by the output file's extension (.png, .svg, .pdf),
/// text set by Pango (DejaVu Sans, anti-aliased), axes with ticks and units, a legend and a title. Coordinates
/// are figure units with y down: pixels in a PNG, points (1/72 in) in SVG and PDF. PNGs go through
/// WritePngFile and SVG / PDF through WriteFileChecked, so that a failed write is reported, never lost.
///
///   auto fig = Figure::Create("times.svg", 800, 600);   // error text for an unknown extension
///   PlotAxes ax{{60, 40, 700, 480}, {0, 10}, {0, 5}};
///   fig->DrawAxes(ax, "trial", "time [s]");
///   fig->Polyline({{ax.X(0), ax.Y(1)}, {ax.X(10), ax.Y(4)}}, {kInk, 2});
///   if (auto e = fig->Finish()) ...                      // "PATH: cannot write the SVG: REASON"

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "kinhaptics/figures/palette.h"

typedef struct _cairo cairo_t;  // NOLINT: Cairo's own spelling, so that users need not include cairo.h

namespace kinhaptics::figures {

enum class FigureFormat { kPng, kSvg, kPdf };
/// The format named by path's extension (case-insensitive .png, .svg, .pdf); nullopt for any other.
std::optional<FigureFormat> FigureFormatOf(const std::string& path);
/// "png", "svg", "pdf".
const char* FigureFormatName(FigureFormat format);
/// An output path's fault as a command line says it after the flag: nullopt when FigureFormatOf knows its
/// extension, else "expected a file name ending in .png, .svg or .pdf, got 'PATH'".
std::optional<std::string> CheckFigurePath(const std::string& path);

/// Axis-aligned rectangle in figure units (y down).
struct Rect {
  double x = 0, y = 0, w = 0, h = 0;
};
struct Point {
  double x = 0, y = 0;
};
/// A written figure's size [figure units].
struct FigureSize {
  double width = 0, height = 0;
};

/// Where a text's anchor point lies on its box.
enum class Align { kStart, kCenter, kEnd };
struct TextStyle {
  double size = 11;  ///< font size [figure units]
  bool bold = false;
  Color color = kInk;
  Align h = Align::kStart;  ///< horizontal anchor: left edge, centre, right edge
  Align v = Align::kStart;  ///< vertical anchor: top, middle, bottom
  double rotate_deg = 0;    ///< counter-clockwise as read (90: reads bottom to top)
  double max_width = 0;     ///< wrap at word boundaries beyond this width; 0: one line
};
struct LineStyle {
  Color color = kInk;
  double width = 1;          ///< [figure units]
  double dash = 0;           ///< dash length; 0: solid
  double gap = 0;            ///< gap between dashes; 0: 0.6 of a dash
  Color casing{0, 0, 0, 0};  ///< drawn 2 units wider underneath when its alpha > 0 (a light line on any ground)
};

/// Data ranges mapped onto a plot rectangle (y up in data).
struct PlotAxes {
  Rect area;
  double x0 = 0, x1 = 1;  ///< data range along x (left to right)
  double y0 = 0, y1 = 1;  ///< data range along y (bottom to top)
  double X(double x) const { return area.x + (x - x0) / (x1 - x0) * area.w; }
  double Y(double y) const { return area.y + area.h - (y - y0) / (y1 - y0) * area.h; }
};

/// An argument a figure cannot draw: the field of its argument struct ("margin", "theta") and the rest of
/// the sentence, which quotes the value ("expected 0 < w <= (max - min) / 2 = 1.57 rad, got 5"). The figures'
/// Write functions say it as "FIELD: WHAT"; a command line says the WHAT after the flag that set the field.
struct PlotArgFault {
  std::string field;
  std::string what;
};
/// "FIELD: WHAT".
std::string ToString(const PlotArgFault& fault);

/// Up to max_ticks + 1 round tick values (1, 2, 5 times a power of ten) covering [lo, hi]; lo and hi must
/// be finite. A degenerate or tiny range still gives a finite list (never an endless loop).
std::vector<double> NiceTicks(double lo, double hi, int max_ticks = 6);
/// Tick label: shortest of %g with up to 4 significant digits, "0" for values within 1e-9 of the step of 0.
std::string TickLabel(double v, double step);
/// A number in a title, caption or argument's fault: 3 significant digits (%.3g: "1.57", "0.05", "1e+03").
std::string CaptionNumber(double v);

/// The polyline with the vertices dropped that lie within `tolerance` of the simplified one (Douglas-Peucker);
/// the first and last vertex stay. For dense curves (a vertex per map cell) that would cost Cairo's stroker a
/// join each.
std::vector<Point> SimplifyPolyline(const std::vector<Point>& points, double tolerance);

/// One legend entry: a line sample (style.width > 0), a filled swatch (swatch), or a marker.
struct LegendItem {
  std::string label;
  /// kDiamond: filled with `fill`, outlined in ink; kCross: an x in `line`.
  enum class Kind { kLine, kSwatch, kDot, kRing, kDiamond, kCross } kind = Kind::kLine;
  LineStyle line;     ///< kLine, kCross
  Color fill = kInk;  ///< kSwatch, kDot, kRing, kDiamond
};

class Figure {
 public:
  /// A blank white figure of width x height [figure units] to be written to path (format by extension);
  /// an error text naming the path and extension when it is none of .png, .svg, .pdf or the size is bad.
  static std::optional<std::string> Create(const std::string& path, double width, double height,
                                           std::unique_ptr<Figure>* out);
  ~Figure();
  Figure(const Figure&) = delete;
  Figure& operator=(const Figure&) = delete;

  FigureFormat format() const { return format_; }
  double width() const { return width_; }
  double height() const { return height_; }
  /// The Cairo context, for drawing beyond these helpers (save and restore around changes).
  cairo_t* cairo();

  /// Size of text set in style (wrapped when style.max_width > 0).
  Point MeasureText(const std::string& text, const TextStyle& style) const;
  /// Draws text with its anchor at (x, y); returns its box.
  Rect Text(double x, double y, const std::string& text, const TextStyle& style);
  void FillRect(const Rect& r, const Color& c);
  void StrokeRect(const Rect& r, const LineStyle& style);
  void Polyline(const std::vector<Point>& points, const LineStyle& style, bool closed = false);
  void Disc(Point centre, double radius, const Color& fill);
  void Ring(Point centre, double radius, const LineStyle& style);
  /// A square standing on a corner, corners `radius` from the centre, filled and outlined.
  void Diamond(Point centre, double radius, const Color& fill, const LineStyle& outline);
  /// An x of two strokes from corner to corner of the square of half side `radius`.
  void Cross(Point centre, double radius, const LineStyle& style);
  /// An RGB image (3 bytes per pixel, rows top first) scaled into dst, pixels kept sharp (no smoothing).
  void Image(const Rect& dst, int width, int height, const std::vector<std::uint8_t>& rgb);
  /// The same from Cairo's RGB24 pixels (0x00RRGGBB, rows top first), kept by the figure until it is destroyed
  /// (an SVG or PDF embeds them only when it is written), so without a copy.
  void ImageXrgb(const Rect& dst, int width, int height, std::vector<std::uint32_t> xrgb);
  /// The same image given row by row: fill_row(r, out) writes row r (0 at the top) as `width` RGB24 pixels;
  /// the rows are asked for from the bottom up (a map's rows lie bottom row first in memory).
  /// A PNG figure takes the rows straight into its own pixels where the image lands on them one to one (dst
  /// as large as the image, its left edge on a whole pixel, inside the figure, no transformation or clip set),
  /// with the pixels ImageXrgb would give; otherwise the rows go through ImageXrgb. Drawn first on a PNG
  /// figure, the paper is laid only around the pixels the image covers.
  void ImageXrgbRows(const Rect& dst, int width, int height,
                     const std::function<void(int row, std::uint32_t* out)>& fill_row);

  /// Frame, ticks, tick labels, grid lines and axis labels of a plot (labels carry their unit: "time [s]").
  /// x_ticks / y_ticks: nullopt for NiceTicks of the range, an empty list for none.
  void DrawAxes(const PlotAxes& axes, const std::string& x_label, const std::string& y_label,
                std::optional<std::vector<double>> x_ticks = std::nullopt,
                std::optional<std::vector<double>> y_ticks = std::nullopt, bool grid = true);
  /// Legend box with its top-left at (x, y), entries in rows of up to `columns`; returns its box.
  Rect Legend(double x, double y, const std::vector<LegendItem>& items, int columns = 1, double text_size = 10);
  /// Size the legend would take.
  Point MeasureLegend(const std::vector<LegendItem>& items, int columns = 1, double text_size = 10) const;
  /// Horizontal colour bar of the definer colours (DefinerColor) from 0 (left) to 1, ticks 0, 0.5, 1 below,
  /// `label` to the left-hand side's top; returns its box including the labels.
  Rect ColorBar(const Rect& bar, const std::string& label, const std::string& low, const std::string& high,
                double text_size = 10);

  /// Writes the figure to its path and closes it (later drawing is ignored). "PATH: cannot write the PNG: ..."
  /// on failure. Call once.
  std::optional<std::string> Finish();

 private:
  Figure() = default;
  std::string path_;
  FigureFormat format_ = FigureFormat::kPng;
  double width_ = 0, height_ = 0;
  struct Impl;
  std::unique_ptr<Impl> impl_;
  // Lays a PNG's paper if it is not laid yet, all but the whole pixels of `keep` (which the caller covers).
  void LayPaper(const Rect* keep = nullptr);
  cairo_t* cr_ = nullptr;
};

}  // namespace kinhaptics::figures
