// Figures through Cairo (image, SVG or PDF surface by extension) with Pango text; see figure.h.
#include "kinhaptics/figures/figure.h"

#include <cairo-pdf.h>
#include <cairo-svg.h>
#include <cairo.h>
#include <pango/pangocairo.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <new>

#include "kinhaptics/figures/png_file.h"
#include "kinhaptics/mechanisms/cell_buffer.h"

namespace kinhaptics::figures {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kMaxFigureSide = 32768;  // Cairo's image surfaces stop at 32767 px per side
constexpr const char* kFontFamily = "DejaVu Sans";

cairo_status_t AppendToString(void* closure, const unsigned char* data, unsigned int length) {
  static_cast<std::string*>(closure)->append(reinterpret_cast<const char*>(data), length);
  return CAIRO_STATUS_SUCCESS;
}

void SetColor(cairo_t* cr, const Color& c) { cairo_set_source_rgba(cr, c.r, c.g, c.b, c.a); }

void ApplyLine(cairo_t* cr, const LineStyle& st, double width, const Color& color) {
  SetColor(cr, color);
  cairo_set_line_width(cr, width);
  if (st.dash > 0) {
    const double dashes[2] = {st.dash, st.gap > 0 ? st.gap : 0.6 * st.dash};
    cairo_set_dash(cr, dashes, 2, 0);
  } else {
    cairo_set_dash(cr, nullptr, 0, 0);
  }
}

// Strokes the current path with the style (casing first), keeping the path for neither.
void StrokeStyled(cairo_t* cr, const LineStyle& st) {
  cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
  if (st.casing.a > 0) {
    LineStyle solid = st;
    solid.dash = 0;
    ApplyLine(cr, solid, st.width + 2.0, st.casing);
    cairo_stroke_preserve(cr);
  }
  ApplyLine(cr, st, st.width, st.color);
  cairo_stroke(cr);
  cairo_set_dash(cr, nullptr, 0, 0);
}

}  // namespace

struct Figure::Impl {
  cairo_surface_t* surface = nullptr;
  std::string vector_bytes;  // what the SVG / PDF surface has written so far
  PangoContext* pango = nullptr;
  bool finished = false;
  std::vector<std::vector<std::uint32_t>> images;  // ImageXrgb's pixels, which the surface may still read
  mechanisms::CellBuffer<std::uint32_t> pixels;    // a PNG's own pixels, under its image surface
  bool paper_pending = false;                      // pixels not filled with the paper yet (LayPaper)

  PangoLayout* Layout(const std::string& text, const TextStyle& st) const {
    PangoLayout* layout = pango_layout_new(pango);
    PangoFontDescription* fd = pango_font_description_new();
    pango_font_description_set_family(fd, kFontFamily);
    pango_font_description_set_weight(fd, st.bold ? PANGO_WEIGHT_BOLD : PANGO_WEIGHT_NORMAL);
    pango_font_description_set_absolute_size(fd, st.size * PANGO_SCALE);
    pango_layout_set_font_description(layout, fd);
    pango_font_description_free(fd);
    if (st.max_width > 0) {
      pango_layout_set_width(layout, static_cast<int>(st.max_width * PANGO_SCALE));
      pango_layout_set_wrap(layout, PANGO_WRAP_WORD);
    }
    pango_layout_set_alignment(layout, st.h == Align::kCenter ? PANGO_ALIGN_CENTER
                                       : st.h == Align::kEnd  ? PANGO_ALIGN_RIGHT
                                                              : PANGO_ALIGN_LEFT);
    pango_layout_set_text(layout, text.c_str(), static_cast<int>(text.size()));
    return layout;
  }
};

std::optional<FigureFormat> FigureFormatOf(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& ch : ext) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  if (ext == ".png") return FigureFormat::kPng;
  if (ext == ".svg") return FigureFormat::kSvg;
  if (ext == ".pdf") return FigureFormat::kPdf;
  return std::nullopt;
}

const char* FigureFormatName(FigureFormat format) {
  switch (format) {
    case FigureFormat::kPng:
      return "png";
    case FigureFormat::kSvg:
      return "svg";
    case FigureFormat::kPdf:
      return "pdf";
  }
  return "";
}

std::vector<double> NiceTicks(double lo, double hi, int max_ticks) {
  if (!std::isfinite(lo) || !std::isfinite(hi)) return {};
  if (hi < lo) std::swap(lo, hi);
  max_ticks = std::max(1, max_ticks);
  double range = hi - lo;
  // A range too small for doubles to step through (or none): one tick at lo.
  if (!(range > std::max(std::abs(lo), std::abs(hi)) * 1e-12) || !(range > 1e-300)) return {lo};
  const double raw = range / max_ticks;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  double step = 10 * mag;
  for (double m : {1.0, 2.0, 5.0, 10.0}) {
    if (m * mag >= raw * (1 - 1e-9)) {
      step = m * mag;
      break;
    }
  }
  if (!(step > 0) || !std::isfinite(step)) return {lo};
  std::vector<double> ticks;
  const double first = std::ceil(lo / step - 1e-9);
  for (int k = 0; k <= max_ticks + 1; ++k) {  // bounded however the arithmetic rounds
    const double t = (first + k) * step;
    if (t > hi + step * 1e-9) break;
    ticks.push_back(std::abs(t) < step * 1e-9 ? 0.0 : t);
  }
  return ticks;
}

std::string TickLabel(double v, double step) {
  if (std::abs(v) < std::abs(step) * 1e-9) return "0";
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.4g", v);
  return buf;
}

std::string ToString(const PlotArgFault& fault) { return fault.field + ": " + fault.what; }

std::string CaptionNumber(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.3g", v);
  return buf;
}

std::vector<Point> SimplifyPolyline(const std::vector<Point>& points, double tolerance) {
  const std::size_t n = points.size();
  if (n < 3 || !(tolerance > 0)) return points;
  std::vector<char> keep(n, 0);
  keep[0] = keep[n - 1] = 1;
  std::vector<std::pair<std::size_t, std::size_t>> spans{{0, n - 1}};
  const double tol2 = tolerance * tolerance;
  while (!spans.empty()) {
    const auto [a, b] = spans.back();
    spans.pop_back();
    if (b <= a + 1) continue;
    const double dx = points[b].x - points[a].x, dy = points[b].y - points[a].y;
    const double len2 = dx * dx + dy * dy;
    double worst = -1;
    std::size_t at = a;
    for (std::size_t i = a + 1; i < b; ++i) {
      const double px = points[i].x - points[a].x, py = points[i].y - points[a].y;
      double d2;  // squared distance to the segment a-b (to a when a and b coincide, as on a closed curve)
      if (len2 > 0) {
        const double t = std::clamp((px * dx + py * dy) / len2, 0.0, 1.0);
        const double ex = px - t * dx, ey = py - t * dy;
        d2 = ex * ex + ey * ey;
      } else {
        d2 = px * px + py * py;
      }
      if (d2 > worst) {
        worst = d2;
        at = i;
      }
    }
    if (!(worst <= tol2)) {  // a NaN vertex is kept, as drawn before
      keep[at] = 1;
      spans.push_back({a, at});
      spans.push_back({at, b});
    }
  }
  std::vector<Point> out;
  for (std::size_t i = 0; i < n; ++i) {
    if (keep[i] != 0) out.push_back(points[i]);
  }
  return out;
}

std::optional<std::string> CheckFigurePath(const std::string& path) {
  if (FigureFormatOf(path)) return std::nullopt;
  return "expected a file name ending in .png, .svg or .pdf, got '" + path + "'";
}

std::optional<std::string> Figure::Create(const std::string& path, double width, double height,
                                          std::unique_ptr<Figure>* out) {
  const auto format = FigureFormatOf(path);
  if (!format) {
    return path + ": expected a figure file ending in .png, .svg or .pdf, got '" +
           std::filesystem::path(path).extension().string() + "'";
  }
  if (!(width >= 1 && height >= 1 && width <= kMaxFigureSide && height <= kMaxFigureSide)) {
    char buf[96];
    std::snprintf(buf, sizeof(buf), "figure size %.0f x %.0f is outside 1..%.0f per side", width, height,
                  kMaxFigureSide - 1);
    return path + ": " + buf;
  }
  std::unique_ptr<Figure> fig(new Figure());
  fig->path_ = path;
  fig->format_ = *format;
  fig->width_ = width;
  fig->height_ = height;
  fig->impl_ = std::make_unique<Impl>();
  Impl& im = *fig->impl_;
  switch (*format) {
    case FigureFormat::kPng: {
      // The surface over pixels that LayPaper fills with the paper before the first drawing: one pass over
      // them, where Cairo's own surface would be zeroed and then painted, and none over the pixels that an
      // image drawn first covers.
      const int w = static_cast<int>(std::ceil(width)), h = static_cast<int>(std::ceil(height));
      const int stride = cairo_format_stride_for_width(CAIRO_FORMAT_RGB24, w);
      const std::size_t count = static_cast<std::size_t>(stride) / 4 * static_cast<std::size_t>(h);
      try {
        im.pixels = mechanisms::CellBuffer<std::uint32_t>(count);  // not initialized: LayPaper fills them
      } catch (const std::bad_alloc&) {
        return path + ": cannot create the png surface: out of memory";
      }
      im.paper_pending = true;
      im.surface = cairo_image_surface_create_for_data(reinterpret_cast<unsigned char*>(im.pixels.data()),
                                                       CAIRO_FORMAT_RGB24, w, h, stride);
      break;
    }
    case FigureFormat::kSvg:
      im.surface = cairo_svg_surface_create_for_stream(&AppendToString, &im.vector_bytes, width, height);
      break;
    case FigureFormat::kPdf:
      im.surface = cairo_pdf_surface_create_for_stream(&AppendToString, &im.vector_bytes, width, height);
      break;
  }
  if (cairo_surface_status(im.surface) != CAIRO_STATUS_SUCCESS) {
    const std::string why = cairo_status_to_string(cairo_surface_status(im.surface));
    cairo_surface_destroy(im.surface);
    im.surface = nullptr;
    return path + ": cannot create the " + FigureFormatName(*format) + " surface: " + why;
  }
  fig->cr_ = cairo_create(im.surface);
  // Pango sizes in figure units: a resolution of 72 makes one point one unit.
  // The thread's shared font map: fontconfig's font list is read once, not once per figure.
  im.pango = pango_font_map_create_context(pango_cairo_font_map_get_default());
  pango_cairo_context_set_resolution(im.pango, 72.0);
  cairo_font_options_t* fo = cairo_font_options_create();
  cairo_font_options_set_antialias(fo, CAIRO_ANTIALIAS_GRAY);
  cairo_font_options_set_hint_metrics(fo, CAIRO_HINT_METRICS_OFF);  // the same layout in every format
  pango_cairo_context_set_font_options(im.pango, fo);
  cairo_font_options_destroy(fo);
  if (*format != FigureFormat::kPng) {  // a PNG's pixels hold the paper already
    SetColor(fig->cr_, kPaper);
    cairo_paint(fig->cr_);
  }
  *out = std::move(fig);
  return std::nullopt;
}

Figure::~Figure() {
  if (cr_ != nullptr) cairo_destroy(cr_);
  if (impl_) {
    if (impl_->pango != nullptr) g_object_unref(impl_->pango);
    if (impl_->surface != nullptr) cairo_surface_destroy(impl_->surface);
  }
}

cairo_t* Figure::cairo() {
  LayPaper();
  return cr_;
}

void Figure::LayPaper(const Rect* keep) {
  Impl& im = *impl_;
  if (!im.paper_pending) return;
  im.paper_pending = false;
  // Cairo paints the paper itself (its own rounding of the colour), around the kept pixels if any: the frame
  // of the whole surface and the kept rectangle, filled even-odd, is the clip.
  const int w = cairo_image_surface_get_width(im.surface), h = cairo_image_surface_get_height(im.surface);
  cairo_save(cr_);
  cairo_identity_matrix(cr_);
  cairo_reset_clip(cr_);
  cairo_new_path(cr_);
  cairo_rectangle(cr_, 0, 0, w, h);
  if (keep != nullptr) {
    const int x0 = std::clamp(static_cast<int>(keep->x), 0, w);
    const int x1 = std::clamp(static_cast<int>(keep->x + keep->w), x0, w);
    const int y0 = std::clamp(static_cast<int>(keep->y), 0, h);
    const int y1 = std::clamp(static_cast<int>(keep->y + keep->h), y0, h);
    cairo_rectangle(cr_, x0, y0, x1 - x0, y1 - y0);
  }
  cairo_set_fill_rule(cr_, CAIRO_FILL_RULE_EVEN_ODD);
  cairo_clip(cr_);
  cairo_set_operator(cr_, CAIRO_OPERATOR_SOURCE);
  SetColor(cr_, kPaper);
  cairo_paint(cr_);
  cairo_restore(cr_);
}

Point Figure::MeasureText(const std::string& text, const TextStyle& style) const {
  PangoLayout* layout = impl_->Layout(text, style);
  int w = 0, h = 0;
  pango_layout_get_size(layout, &w, &h);
  g_object_unref(layout);
  return {static_cast<double>(w) / PANGO_SCALE, static_cast<double>(h) / PANGO_SCALE};
}

Rect Figure::Text(double x, double y, const std::string& text, const TextStyle& style) {
  LayPaper();
  PangoLayout* layout = impl_->Layout(text, style);
  int wi = 0, hi = 0;
  pango_layout_get_size(layout, &wi, &hi);
  const double w = static_cast<double>(wi) / PANGO_SCALE, h = static_cast<double>(hi) / PANGO_SCALE;
  const double ox = style.h == Align::kStart ? 0 : style.h == Align::kCenter ? -w / 2 : -w;
  const double oy = style.v == Align::kStart ? 0 : style.v == Align::kCenter ? -h / 2 : -h;
  cairo_save(cr_);
  cairo_translate(cr_, x, y);
  cairo_rotate(cr_, -style.rotate_deg * kPi / 180.0);
  cairo_move_to(cr_, ox, oy);
  SetColor(cr_, style.color);
  pango_cairo_update_context(cr_, impl_->pango);
  pango_layout_context_changed(layout);
  pango_cairo_show_layout(cr_, layout);
  cairo_restore(cr_);
  g_object_unref(layout);
  if (style.rotate_deg == 90) return {x + oy, y - ox - w, h, w};
  return {x + ox, y + oy, w, h};
}

void Figure::FillRect(const Rect& r, const Color& c) {
  LayPaper();
  cairo_rectangle(cr_, r.x, r.y, r.w, r.h);
  SetColor(cr_, c);
  cairo_fill(cr_);
}

void Figure::StrokeRect(const Rect& r, const LineStyle& style) {
  LayPaper();
  cairo_rectangle(cr_, r.x, r.y, r.w, r.h);
  StrokeStyled(cr_, style);
}

void Figure::Polyline(const std::vector<Point>& points, const LineStyle& style, bool closed) {
  LayPaper();
  if (points.size() < 2) return;
  cairo_move_to(cr_, points[0].x, points[0].y);
  for (std::size_t i = 1; i < points.size(); ++i) cairo_line_to(cr_, points[i].x, points[i].y);
  if (closed) cairo_close_path(cr_);
  StrokeStyled(cr_, style);
}

void Figure::Disc(Point c, double radius, const Color& fill) {
  LayPaper();
  cairo_new_sub_path(cr_);
  cairo_arc(cr_, c.x, c.y, radius, 0, 2 * kPi);
  SetColor(cr_, fill);
  cairo_fill(cr_);
}

void Figure::Ring(Point c, double radius, const LineStyle& style) {
  LayPaper();
  cairo_new_sub_path(cr_);
  cairo_arc(cr_, c.x, c.y, radius, 0, 2 * kPi);
  StrokeStyled(cr_, style);
}

void Figure::Diamond(Point c, double radius, const Color& fill, const LineStyle& outline) {
  LayPaper();
  cairo_move_to(cr_, c.x, c.y - radius);
  cairo_line_to(cr_, c.x + radius, c.y);
  cairo_line_to(cr_, c.x, c.y + radius);
  cairo_line_to(cr_, c.x - radius, c.y);
  cairo_close_path(cr_);
  SetColor(cr_, fill);
  cairo_fill_preserve(cr_);
  StrokeStyled(cr_, outline);
}

void Figure::Cross(Point c, double radius, const LineStyle& style) {
  LayPaper();
  cairo_move_to(cr_, c.x - radius, c.y - radius);
  cairo_line_to(cr_, c.x + radius, c.y + radius);
  cairo_move_to(cr_, c.x + radius, c.y - radius);
  cairo_line_to(cr_, c.x - radius, c.y + radius);
  StrokeStyled(cr_, style);
}

void Figure::Image(const Rect& dst, int width, int height, const std::vector<std::uint8_t>& rgb) {
  if (width <= 0 || height <= 0 || rgb.size() < static_cast<std::size_t>(width) * height * 3) return;
  std::vector<std::uint32_t> xrgb(static_cast<std::size_t>(width) * height);
  for (std::size_t k = 0; k < xrgb.size(); ++k) {
    const std::uint8_t* src = rgb.data() + 3 * k;
    xrgb[k] = (std::uint32_t{src[0]} << 16) | (std::uint32_t{src[1]} << 8) | std::uint32_t{src[2]};
  }
  ImageXrgb(dst, width, height, std::move(xrgb));
}

void Figure::ImageXrgb(const Rect& dst, int width, int height, std::vector<std::uint32_t> xrgb) {
  LayPaper();
  if (width <= 0 || height <= 0 || xrgb.size() < static_cast<std::size_t>(width) * height) return;
  const int stride = width * 4;  // what cairo_format_stride_for_width gives RGB24: whole 32-bit pixels
  if (cairo_format_stride_for_width(CAIRO_FORMAT_RGB24, width) != stride) return;
  impl_->images.push_back(std::move(xrgb));
  cairo_surface_t* img = cairo_image_surface_create_for_data(
      reinterpret_cast<unsigned char*>(impl_->images.back().data()), CAIRO_FORMAT_RGB24, width, height, stride);
  cairo_save(cr_);
  cairo_rectangle(cr_, dst.x, dst.y, dst.w, dst.h);
  cairo_clip(cr_);
  cairo_translate(cr_, dst.x, dst.y);
  cairo_scale(cr_, dst.w / width, dst.h / height);
  cairo_set_source_surface(cr_, img, 0, 0);
  cairo_pattern_set_filter(cairo_get_source(cr_), CAIRO_FILTER_NEAREST);
  cairo_paint(cr_);
  cairo_restore(cr_);
  cairo_surface_destroy(img);
}

void Figure::ImageXrgbRows(const Rect& dst, int width, int height,
                           const std::function<void(int row, std::uint32_t* out)>& fill_row) {
  if (width <= 0 || height <= 0) return;
  Impl& im = *impl_;
  auto through_buffer = [&] {
    std::vector<std::uint32_t> xrgb(static_cast<std::size_t>(width) * height);
    for (int r = height; r-- > 0;) fill_row(r, xrgb.data() + static_cast<std::size_t>(r) * width);
    ImageXrgb(dst, width, height, std::move(xrgb));
  };
  if (format_ != FigureFormat::kPng || im.finished || cairo_status(cr_) != CAIRO_STATUS_SUCCESS) {
    through_buffer();
    return;
  }
  const int surface_w = cairo_image_surface_get_width(im.surface);
  const int surface_h = cairo_image_surface_get_height(im.surface);
  cairo_matrix_t m;
  cairo_get_matrix(cr_, &m);
  cairo_rectangle_list_t* clip = cairo_copy_clip_rectangle_list(cr_);
  const bool unclipped = clip->status == CAIRO_STATUS_SUCCESS && clip->num_rectangles == 1 &&
                         clip->rectangles[0].x == 0 && clip->rectangles[0].y == 0 &&
                         clip->rectangles[0].width == surface_w && clip->rectangles[0].height == surface_h;
  cairo_rectangle_list_destroy(clip);
  const bool one_to_one = dst.w == width && dst.h == height && dst.x == std::floor(dst.x) && dst.x >= 0 &&
                          dst.x + width <= surface_w && dst.y >= 0 && dst.y + height <= surface_h;
  if (!one_to_one || !unclipped || m.xx != 1 || m.yx != 0 || m.xy != 0 || m.yy != 1 || m.x0 != 0 || m.y0 != 0 ||
      cairo_get_operator(cr_) != CAIRO_OPERATOR_OVER) {
    through_buffer();
    return;
  }
  // What ImageXrgb's paint does here: Cairo samples a nearest-filtered image under a translation at a whole
  // pixel offset (_pixman_nearest_sample: surface row y shows image row y + ceil(-dst.y - 0.5)) and copies
  // the opaque pixels onto the rows wholly inside dst; a row that dst's top or bottom edge cuts it blends
  // with what lies beneath, by the part covered. The whole rows are written here, each cut row is left to
  // Cairo, painted from a one-row image of the row it shows and clipped to its part of dst.
  const int x0 = static_cast<int>(dst.x);
  const int shift = static_cast<int>(std::ceil(-dst.y - 0.5));
  const int first = static_cast<int>(std::ceil(dst.y)), end = static_cast<int>(std::floor(dst.y + height));
  // Drawn first, the image keeps the paper off the pixels it covers whole.
  const Rect covered{dst.x, static_cast<double>(first), static_cast<double>(width), static_cast<double>(end - first)};
  LayPaper(end > first ? &covered : nullptr);
  cairo_surface_flush(im.surface);
  unsigned char* data = cairo_image_surface_get_data(im.surface);
  const auto stride = static_cast<std::size_t>(cairo_image_surface_get_stride(im.surface));
  for (int y = end; y-- > first;) {  // bottom row first, in the order a map's rows lie in memory
    fill_row(y + shift, reinterpret_cast<std::uint32_t*>(data + static_cast<std::size_t>(y) * stride) + x0);
  }
  if (end > first) cairo_surface_mark_dirty_rectangle(im.surface, x0, first, width, end - first);
  auto cut_row = [&](int y, double top, double bottom) {
    const int r = y + shift;
    if (r < 0 || r >= height || !(bottom > top)) return;  // outside the image: Cairo leaves the row as it is
    std::vector<std::uint32_t> row(static_cast<std::size_t>(width));
    fill_row(r, row.data());
    cairo_save(cr_);
    cairo_rectangle(cr_, dst.x, top, dst.w, bottom - top);
    cairo_clip(cr_);
    // The one-row image placed where image row r lies: the same nearest sample (r is whole).
    ImageXrgb({dst.x, dst.y + r, dst.w, 1}, width, 1, std::move(row));
    cairo_restore(cr_);
  };
  if (first > dst.y) cut_row(first - 1, dst.y, first);
  if (end < dst.y + height && end >= first) cut_row(end, end, dst.y + height);
}

void Figure::DrawAxes(const PlotAxes& ax, const std::string& x_label, const std::string& y_label,
                      std::optional<std::vector<double>> x_ticks, std::optional<std::vector<double>> y_ticks,
                      bool grid) {
  const std::vector<double> xt = x_ticks ? *x_ticks : NiceTicks(ax.x0, ax.x1);
  const std::vector<double> yt = y_ticks ? *y_ticks : NiceTicks(ax.y0, ax.y1);
  const double xstep = xt.size() > 1 ? xt[1] - xt[0] : 1, ystep = yt.size() > 1 ? yt[1] - yt[0] : 1;
  const Rect& a = ax.area;
  const LineStyle grid_line{kGridColor, 1};
  const LineStyle tick_line{kInk, 1};
  TextStyle tick_text;
  tick_text.size = 10;
  double y_label_left = a.x;
  for (double t : yt) {
    const double y = ax.Y(t);
    if (y < a.y - 0.5 || y > a.y + a.h + 0.5) continue;
    if (grid) Polyline({{a.x, y}, {a.x + a.w, y}}, grid_line);
    Polyline({{a.x - 4, y}, {a.x, y}}, tick_line);
    tick_text.h = Align::kEnd;
    tick_text.v = Align::kCenter;
    const Rect r = Text(a.x - 6, y, TickLabel(t, ystep), tick_text);
    y_label_left = std::min(y_label_left, r.x);
  }
  for (double t : xt) {
    const double x = ax.X(t);
    if (x < a.x - 0.5 || x > a.x + a.w + 0.5) continue;
    if (grid) Polyline({{x, a.y}, {x, a.y + a.h}}, grid_line);
    Polyline({{x, a.y + a.h}, {x, a.y + a.h + 4}}, tick_line);
    tick_text.h = Align::kCenter;
    tick_text.v = Align::kStart;
    Text(x, a.y + a.h + 6, TickLabel(t, xstep), tick_text);
  }
  // The frame's 1-unit line on whole pixels in a PNG (centred on a pixel's middle, just outside the area, so
  // that it neither blurs over two pixels nor covers the area's edge); where it lies in SVG / PDF hardly matters.
  if (format_ == FigureFormat::kPng) {
    const double x0 = std::round(a.x) - 0.5, y0 = std::round(a.y) - 0.5;
    const double x1 = std::round(a.x + a.w) + 0.5, y1 = std::round(a.y + a.h) + 0.5;
    StrokeRect({x0, y0, x1 - x0, y1 - y0}, LineStyle{kInk, 1});
  } else {
    StrokeRect(a, LineStyle{kInk, 1});
  }
  TextStyle label;
  label.size = 11;
  if (!x_label.empty()) {
    label.h = Align::kCenter;
    label.v = Align::kStart;
    Text(a.x + a.w / 2, a.y + a.h + (xt.empty() ? 6 : 22), x_label, label);
  }
  if (!y_label.empty()) {
    label.h = Align::kCenter;
    label.v = Align::kEnd;
    label.rotate_deg = 90;
    Text(y_label_left - 4, a.y + a.h / 2, y_label, label);
  }
}

namespace {
constexpr double kSampleW = 28;  // legend sample width [units]

// The legend's box for entries in cells of col_w x row_h.
Point LegendBox(std::size_t items, int columns, double col_w, double row_h) {
  const int rows = (static_cast<int>(items) + columns - 1) / columns;
  return {8 + columns * (col_w + 12) - 4, 8 + rows * (row_h + 3) + 2};
}
}  // namespace

Point Figure::MeasureLegend(const std::vector<LegendItem>& items, int columns, double text_size) const {
  if (items.empty()) return {0, 0};
  columns = std::max(1, std::min<int>(columns, static_cast<int>(items.size())));
  TextStyle st;
  st.size = text_size;
  double col_w = 0, row_h = 0;
  for (const auto& it : items) {
    const Point s = MeasureText(it.label, st);
    col_w = std::max(col_w, kSampleW + 6 + s.x);
    row_h = std::max(row_h, s.y);
  }
  return LegendBox(items.size(), columns, col_w, row_h);
}

Rect Figure::Legend(double x, double y, const std::vector<LegendItem>& items, int columns, double text_size) {
  if (items.empty()) return {x, y, 0, 0};
  columns = std::max(1, std::min<int>(columns, static_cast<int>(items.size())));
  TextStyle st;
  st.size = text_size;
  st.v = Align::kCenter;
  // Each label measured once here (the vertical anchor does not change a size), then drawn.
  double col_w = 0, row_h = 0;
  for (const auto& it : items) {
    const Point s = MeasureText(it.label, st);
    col_w = std::max(col_w, kSampleW + 6 + s.x);
    row_h = std::max(row_h, s.y);
  }
  const Point size = LegendBox(items.size(), columns, col_w, row_h);
  FillRect({x, y, size.x, size.y}, Color{1, 1, 1, 0.9});
  StrokeRect({x, y, size.x, size.y}, LineStyle{Color{0.6, 0.6, 0.6}, 0.8});
  for (std::size_t i = 0; i < items.size(); ++i) {
    const LegendItem& it = items[i];
    const int c = static_cast<int>(i) % columns, r = static_cast<int>(i) / columns;
    const double x0 = x + 6 + c * (col_w + 12);
    const double yc = y + 5 + r * (row_h + 3) + row_h / 2;
    switch (it.kind) {
      case LegendItem::Kind::kLine:
        Polyline({{x0, yc}, {x0 + kSampleW, yc}}, it.line);
        break;
      case LegendItem::Kind::kSwatch:
        FillRect({x0, yc - row_h * 0.35, kSampleW, row_h * 0.7}, it.fill);
        StrokeRect({x0, yc - row_h * 0.35, kSampleW, row_h * 0.7}, LineStyle{Color{0.5, 0.5, 0.5}, 0.5});
        break;
      case LegendItem::Kind::kDot:
        Disc({x0 + kSampleW / 2, yc}, 3.5, it.fill);
        break;
      case LegendItem::Kind::kRing:
        Ring({x0 + kSampleW / 2, yc}, 3.5, LineStyle{it.fill, 1.5});
        break;
      case LegendItem::Kind::kDiamond:
        Diamond({x0 + kSampleW / 2, yc}, 5, it.fill, LineStyle{kInk, 1});
        break;
      case LegendItem::Kind::kCross:
        Cross({x0 + kSampleW / 2, yc}, 4, it.line);
        break;
    }
    Text(x0 + kSampleW + 6, yc, it.label, st);
  }
  return {x, y, size.x, size.y};
}

Rect Figure::ColorBar(const Rect& bar, const std::string& label, const std::string& low, const std::string& high,
                      double text_size) {
  LayPaper();
  cairo_pattern_t* grad = cairo_pattern_create_linear(bar.x, 0, bar.x + bar.w, 0);
  for (int k = 0; k <= 20; ++k) {
    const double d = k / 20.0;
    const Color c = DefinerColor(d);
    cairo_pattern_add_color_stop_rgb(grad, d, c.r, c.g, c.b);
  }
  cairo_rectangle(cr_, bar.x, bar.y, bar.w, bar.h);
  cairo_set_source(cr_, grad);
  cairo_fill(cr_);
  cairo_pattern_destroy(grad);
  StrokeRect(bar, LineStyle{kInk, 0.8});
  TextStyle st;
  st.size = text_size;
  double bottom = bar.y + bar.h;
  for (double t : {0.0, 0.5, 1.0}) {
    const double x = bar.x + t * bar.w;
    Polyline({{x, bar.y + bar.h}, {x, bar.y + bar.h + 3}}, LineStyle{kInk, 1});
    st.h = Align::kCenter;
    const std::string tick = t == 0.0 ? "0 " + low : t == 1.0 ? "1 " + high : "0.5";
    st.h = t == 0.0 ? Align::kStart : t == 1.0 ? Align::kEnd : Align::kCenter;
    const Rect r = Text(x, bar.y + bar.h + 4, tick, st);
    bottom = std::max(bottom, r.y + r.h);
  }
  double top = bar.y;
  if (!label.empty()) {
    st.h = Align::kStart;
    st.v = Align::kEnd;
    top = Text(bar.x, bar.y - 2, label, st).y;
  }
  return {bar.x, top, bar.w, bottom - top};
}

std::optional<std::string> Figure::Finish() {
  Impl& im = *impl_;
  LayPaper();  // a figure with nothing drawn is blank paper
  if (im.finished) return path_ + ": figure already written";
  im.finished = true;  // cr_ stays valid until the destructor: drawing on a finished surface is a no-op
  const char* name = FigureFormatName(format_);
  std::string upper = name;
  for (char& ch : upper) ch = static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));
  if (format_ == FigureFormat::kPng) {
    cairo_surface_flush(im.surface);
    if (cairo_surface_status(im.surface) != CAIRO_STATUS_SUCCESS) {
      return path_ + ": cannot write the PNG: " + cairo_status_to_string(cairo_surface_status(im.surface));
    }
    const int w = cairo_image_surface_get_width(im.surface), h = cairo_image_surface_get_height(im.surface);
    const auto stride = static_cast<std::size_t>(cairo_image_surface_get_stride(im.surface));
    std::string png;
    if (auto e = EncodePngXrgb(w, h, cairo_image_surface_get_data(im.surface), stride, &png)) {
      return path_ + ": cannot write the PNG: " + *e;
    }
    return WriteFileChecked(path_, png, "PNG");
  }
  cairo_surface_finish(im.surface);  // flushes the rest of the document into vector_bytes
  if (cairo_surface_status(im.surface) != CAIRO_STATUS_SUCCESS) {
    return path_ + ": cannot write the " + upper + ": " + cairo_status_to_string(cairo_surface_status(im.surface));
  }
  return WriteFileChecked(path_, im.vector_bytes, upper);
}

}  // namespace kinhaptics::figures
