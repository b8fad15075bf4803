// The report's picture: times of the reached trials per (case, device, feedback) as dots with a median bar,
// drawn into an RGB buffer and written with stb_image_write; labels with stb_easy_font's quads.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <tuple>
#include <vector>

#include "kinhaptics/scenes/report.h"
#include "kinhaptics/scenes/png_file.h"

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wconversion"
#pragma GCC diagnostic ignored "-Wold-style-cast"
#pragma GCC diagnostic ignored "-Wsign-compare"
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#pragma GCC diagnostic ignored "-Wunused-function"
#pragma GCC diagnostic ignored "-Wshadow"
#pragma GCC diagnostic ignored "-Wimplicit-fallthrough"
#include <stb_easy_font.h>
#pragma GCC diagnostic pop

namespace kinhaptics::scenes {
namespace {

struct Rgb {
  std::uint8_t r, g, b;
};

class Canvas {
 public:
  Canvas(int w, int h) : w_(w), h_(h), px_(static_cast<std::size_t>(w * h * 3), 255) {}
  void Fill(int x0, int y0, int x1, int y1, Rgb c) {
    x0 = std::max(x0, 0);
    y0 = std::max(y0, 0);
    x1 = std::min(x1, w_);
    y1 = std::min(y1, h_);
    for (int y = y0; y < y1; ++y) {
      for (int x = x0; x < x1; ++x) {
        std::uint8_t* p = &px_[static_cast<std::size_t>((y * w_ + x) * 3)];
        p[0] = c.r;
        p[1] = c.g;
        p[2] = c.b;
      }
    }
  }
  void Disc(double cx, double cy, double r, Rgb c, bool hollow) {
    for (int y = static_cast<int>(cy - r - 1); y <= static_cast<int>(cy + r + 1); ++y) {
      for (int x = static_cast<int>(cx - r - 1); x <= static_cast<int>(cx + r + 1); ++x) {
        const double d = std::hypot(x + 0.5 - cx, y + 0.5 - cy);
        if (d <= r && (!hollow || d >= r - 1.6)) Fill(x, y, x + 1, y + 1, c);
      }
    }
  }
  // Text with its top-left at (x, y), scaled by an integer factor.
  void Text(int x, int y, const std::string& s, Rgb c, int scale = 1) {
    static char buf[60000];
    const int quads = stb_easy_font_print(0, 0, const_cast<char*>(s.c_str()), nullptr, buf, sizeof(buf));
    const float* v = reinterpret_cast<const float*>(buf);
    for (int q = 0; q < quads; ++q) {
      // Four vertices of 16 bytes (x, y, z, rgba) each; axis-aligned rectangles.
      const float* a = v + q * 16;
      const float qx0 = a[0], qy0 = a[1], qx1 = a[8], qy1 = a[9];
      Fill(x + static_cast<int>(qx0) * scale, y + static_cast<int>(qy0) * scale, x + static_cast<int>(qx1) * scale,
           y + static_cast<int>(qy1) * scale, c);
    }
  }
  static int TextWidth(const std::string& s, int scale = 1) {
    return stb_easy_font_width(const_cast<char*>(s.c_str())) * scale;
  }
  std::optional<std::string> Write(const std::string& path) const { return WritePngFile(path, w_, h_, px_.data()); }
  int width() const { return w_; }
  int height() const { return h_; }

 private:
  int w_, h_;
  std::vector<std::uint8_t> px_;
};

double NiceStep(double range) {
  const double raw = range / 5.0;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0, 10.0}) {
    if (m * mag >= raw) return m * mag;
  }
  return 10 * mag;
}

std::string Short(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%g", v);
  return buf;
}

}  // namespace

std::optional<std::string> WriteReportPlot(const std::vector<TrialResult>& rows, const std::string& path) {
  using Key = std::tuple<std::string, std::string, std::string, std::string, bool>;
  std::map<Key, std::vector<double>> columns;
  double tmax = 0;
  for (const auto& r : rows) {
    if (!r.reached) continue;
    // Scenes by file name, as in the report's tables.
    columns[{r.mechanism, r.case_name, std::filesystem::path(r.scene).filename().string(), r.device,
             !r.force_feedback}]
        .push_back(r.time_s);
    tmax = std::max(tmax, r.time_s);
  }
  const int n_cols = std::max<int>(1, static_cast<int>(columns.size()));
  const int col_w = 90, left = 70, right = 20, top = 40, bottom = 80, plot_h = 360;
  Canvas img(left + right + n_cols * col_w, top + plot_h + bottom);
  const Rgb black{0, 0, 0}, grid{225, 225, 225}, sep{170, 170, 170};
  img.Text(left, 12, "time from catching the origin to reaching the target [s], reached trials; bar: median",
           black, 1);
  if (columns.empty()) {
    img.Text(left, top + plot_h / 2, "no reached trials", black, 2);
  } else {
    const double step = NiceStep(tmax > 0 ? tmax : 1.0);
    const double ymax = std::ceil((tmax > 0 ? tmax : 1.0) * 1.05 / step) * step;
    auto ypix = [&](double t) { return top + plot_h - t / ymax * plot_h; };
    for (double t = 0; t <= ymax + 1e-9; t += step) {
      const int y = static_cast<int>(std::lround(ypix(t)));
      img.Fill(left, y, left + n_cols * col_w, y + 1, grid);
      const std::string label = Short(t);
      img.Text(left - 8 - Canvas::TextWidth(label), y - 4, label, black);
    }
    img.Fill(left - 1, top, left, top + plot_h + 1, black);
    img.Fill(left - 1, top + plot_h, left + n_cols * col_w, top + plot_h + 1, black);
    int col = 0;
    std::string prev_case;
    for (const auto& [key, times] : columns) {
      const auto& [mech, case_name, scene, device, ff_off] = key;
      const int x0 = left + col * col_w;
      const std::string this_case = mech + "/" + case_name + "@" + scene;
      if (this_case != prev_case) {
        if (col > 0) img.Fill(x0, top, x0 + 1, top + plot_h + 60, sep);
        img.Text(x0 + 4, top + plot_h + 40, mech, black);
        img.Text(x0 + 4, top + plot_h + 52, case_name, black);
        prev_case = this_case;
      }
      const Rgb colour = device == "mouse"    ? Rgb{40, 90, 200}
                         : device == "stylus" ? Rgb{220, 110, 20}
                                              : Rgb{90, 90, 90};
      for (std::size_t i = 0; i < times.size(); ++i) {
        // Deterministic spread across the column so that equal times stay visible.
        const double jitter = times.size() > 1 ? (static_cast<double>(i % 7) / 6.0 - 0.5) * (col_w * 0.5) : 0.0;
        img.Disc(x0 + col_w / 2.0 + jitter, ypix(times[i]), 4.0, colour, ff_off);
      }
      const int ym = static_cast<int>(std::lround(ypix(Median(times))));
      img.Fill(x0 + col_w / 6, ym - 1, x0 + col_w * 5 / 6, ym + 2, black);
      img.Text(x0 + 4, top + plot_h + 8, device, colour);
      img.Text(x0 + 4, top + plot_h + 20, ff_off ? "feedback off" : "feedback on", colour);
      ++col;
    }
  }
  if (auto e = img.Write(path)) return e;
  return std::nullopt;
}

}  // namespace kinhaptics::scenes
