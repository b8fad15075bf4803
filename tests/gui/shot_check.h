#pragma once
// The screenshot checks' reading of a shot (tests/gui/screenshot_test.cpp, device_screenshot_test.cpp,
// class_screenshot_test.cpp): the PNG and the status JSON written beside it, colours, rectangles and pixel counts.

#include <gtest/gtest.h>
#include <stb_image.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

namespace shot_check {

using json = nlohmann::json;

struct Rgb {
  int r, g, b;
};

struct Shot {
  std::string name;  // as given to Load, for the failure messages
  int width = 0, height = 0;
  std::vector<unsigned char> pixels;  // RGB, top row first
  json status;

  Rgb At(int x, int y) const {
    const std::size_t k = (static_cast<std::size_t>(y) * width + x) * 3;
    return {pixels[k], pixels[k + 1], pixels[k + 2]};
  }
  bool Inside(int x, int y) const { return x >= 0 && y >= 0 && x < width && y < height; }
};

inline Shot Load(const std::string& name) {
  const char* dir = std::getenv("KINHAPTICS_GUI_SHOTS");
  const std::string base = std::string(dir != nullptr ? dir : ".") + "/" + name + ".png";
  Shot s;
  s.name = name;
  int n = 0;
  unsigned char* data = stbi_load(base.c_str(), &s.width, &s.height, &n, 3);
  if (data == nullptr) {
    ADD_FAILURE() << "cannot read " << base;
    return s;
  }
  s.pixels.assign(data, data + static_cast<std::size_t>(s.width) * s.height * 3);
  stbi_image_free(data);
  std::ifstream f(base + ".json");
  if (!f) {
    ADD_FAILURE() << "cannot read " << base << ".json";
    return s;
  }
  f >> s.status;
  return s;
}

// Colour match per channel: the renderer writes exact 8-bit colours for flat faces; 10 covers rounding and
// the blending at polygon edges that Mesa's rasterizer leaves on a few pixels.
inline constexpr int kExactTolerance = 10;
inline bool Near(const Rgb& a, const Rgb& b, int tol) {
  return std::abs(a.r - b.r) <= tol && std::abs(a.g - b.g) <= tol && std::abs(a.b - b.b) <= tol;
}
inline Rgb FromJson(const json& j) { return {j[0].get<int>(), j[1].get<int>(), j[2].get<int>()}; }

inline bool Greenish(const Rgb& c) { return c.g > 140 && c.g > c.r + 60 && c.g > c.b + 60; }
inline bool Reddish(const Rgb& c) { return c.r > 160 && c.r > c.g + 90 && c.r > c.b + 90; }

struct Rect {
  int x0, y0, x1, y1;
};
inline Rect View(const Shot& s) {
  const json& v = s.status["view"];
  return {static_cast<int>(v["x"].get<double>()), static_cast<int>(v["y"].get<double>()),
          static_cast<int>(v["x"].get<double>() + v["width"].get<double>()),
          static_cast<int>(v["y"].get<double>() + v["height"].get<double>())};
}

template <typename Pred>
int Count(const Shot& s, const Rect& r, Pred pred) {
  int n = 0;
  for (int y = r.y0; y < r.y1; ++y) {
    for (int x = r.x0; x < r.x1; ++x) n += pred(s.At(x, y)) ? 1 : 0;
  }
  return n;
}

// Radius of the cursor disc: from its centre, walk along 16 rays while the pixels keep the centre's colour;
// the median length ignores the few rays that run along a trajectory of the same colour. The dark rim stops
// the walk at the disc's edge.
inline double MeasuredCursorRadius(const Shot& s, double cx, double cy, Rgb* centre) {
  *centre = s.At(static_cast<int>(std::lround(cx)), static_cast<int>(std::lround(cy)));
  constexpr int kRays = 16;
  constexpr int kColourTolerance = 40;  // the disc is anti-aliased only at its edge
  std::vector<double> lengths;
  for (int k = 0; k < kRays; ++k) {
    const double a = 2 * 3.14159265358979 * k / kRays;
    double len = 0;
    for (double t = 0; t < 80; t += 0.5) {
      const int x = static_cast<int>(std::lround(cx + t * std::cos(a)));
      const int y = static_cast<int>(std::lround(cy + t * std::sin(a)));
      if (!s.Inside(x, y) || !Near(s.At(x, y), *centre, kColourTolerance)) break;
      len = t;
    }
    lengths.push_back(len);
  }
  std::sort(lengths.begin(), lengths.end());
  return lengths[kRays / 2];
}

inline void ExpectBothMechanismsDrawn(const Shot& s) {
  const Rect v = View(s);
  const int mid = (v.x0 + v.x1) / 2;
  const Rgb serial = FromJson(s.status["link_top_colour"]["serial"]);
  const Rgb fivebar = FromJson(s.status["link_top_colour"]["fivebar"]);
  // A link's top face at the default zoom covers a few hundred pixels; 150 means "a link is there".
  constexpr int kMinLinkPixels = 150;
  EXPECT_GE(Count(s, {v.x0, v.y0, mid, v.y1}, [&](Rgb c) { return Near(c, serial, kExactTolerance); }), kMinLinkPixels)
      << "no serial-arm link colour in the left half";
  EXPECT_GE(Count(s, {mid, v.y0, v.x1, v.y1}, [&](Rgb c) { return Near(c, fivebar, kExactTolerance); }), kMinLinkPixels)
      << "no five-bar link colour in the right half";
  EXPECT_LT(Count(s, {mid, v.y0, v.x1, v.y1}, [&](Rgb c) { return Near(c, serial, 4); }), kMinLinkPixels)
      << "serial-arm colour on the five-bar's side: the two linkages are not side by side";
}

}  // namespace shot_check
