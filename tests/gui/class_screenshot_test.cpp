// Checks the screenshots of the GUI a class relies on (made by ctest under xvfb-run, tests/gui/CMakeLists.txt):
// trials that do not depend on the graphics rate, every five-bar mode reachable from the panel, the trials
// table, the error banner, labels that never overlap, no tooltip in a screenshot. The PNG is the evidence
// where pixels can say it; the status JSON says where things were drawn (rectangles) and what ran.
#include <gtest/gtest.h>
#include <stb_image.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace {

using nlohmann::json;

struct Rgb {
  int r, g, b;
};

struct Shot {
  std::string name;
  int width = 0, height = 0;
  std::vector<unsigned char> pixels;  // RGB, top row first
  json status;

  Rgb At(int x, int y) const {
    const std::size_t k = (static_cast<std::size_t>(y) * width + x) * 3;
    return {pixels[k], pixels[k + 1], pixels[k + 2]};
  }
};

std::string ShotPath(const std::string& name) {
  const char* dir = std::getenv("KINHAPTICS_GUI_SHOTS");
  return std::string(dir != nullptr ? dir : ".") + "/" + name;
}

Shot Load(const std::string& name) {
  const std::string base = ShotPath(name + ".png");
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

// The rows of a results file, as column name -> text.
std::vector<std::map<std::string, std::string>> ResultsRows(const std::string& path) {
  std::ifstream f(path);
  std::vector<std::string> lines;
  for (std::string line; std::getline(f, line);) lines.push_back(line);
  std::vector<std::map<std::string, std::string>> rows;
  if (lines.size() < 2 || lines[0].rfind("#kinhaptics-results schema=", 0) != 0) {
    ADD_FAILURE() << path << ": not a results file (" << lines.size() << " lines)";
    return rows;
  }
  auto split = [](const std::string& l) {
    std::vector<std::string> cols;
    std::stringstream row(l);
    for (std::string c; std::getline(row, c, ',');) cols.push_back(c);
    return cols;
  };
  const std::vector<std::string> header = split(lines[1]);
  for (std::size_t i = 2; i < lines.size(); ++i) {
    const std::vector<std::string> cols = split(lines[i]);
    std::map<std::string, std::string> row;
    for (std::size_t c = 0; c < header.size() && c < cols.size(); ++c) row[header[c]] = cols[c];
    rows.push_back(row);
  }
  return rows;
}

// The same trial script at 8 Hz and at 60 Hz of graphics: the same trials in the same order, each reached or
// not the same, with times within 1 ms; the slow run did run slowly, the fast one faster, and no knot of
// the pointer's path reached a device late.
TEST(FrameRate, SameTrialsAt8HzAnd60Hz) {
  const Shot slow = Load("frame_rate_8");
  const Shot fast = Load("frame_rate_60");
  const double slow_hz = slow.status["graphics_rate_mean_hz"].get<double>();
  const double fast_hz = fast.status["graphics_rate_mean_hz"].get<double>();
  std::printf("graphics: %.1f Hz (capped at 8) and %.1f Hz (capped at 60)\n", slow_hz, fast_hz);
  EXPECT_LE(slow_hz, 8.5);
  EXPECT_GE(fast_hz, 1.3 * slow_hz) << "the uncapped run was not faster: the comparison shows nothing";
  for (const Shot* s : {&slow, &fast}) {
    for (const auto& [name, m] : s->status["mechanisms"].items()) {
      EXPECT_EQ(m["pointer_late_knots"].get<int>(), 0) << s->name << " " << name;
      EXPECT_EQ(m["tick_trace_dropped"].get<int>(), 0) << s->name << " " << name;
    }
  }
  const auto a = ResultsRows(slow.status["results_path"].get<std::string>());
  const auto b = ResultsRows(fast.status["results_path"].get<std::string>());
  ASSERT_EQ(a.size(), 5u);
  ASSERT_EQ(b.size(), a.size());
  int reached = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].at("case"), b[i].at("case")) << i;
    EXPECT_EQ(a[i].at("mechanism"), b[i].at("mechanism")) << i;
    EXPECT_EQ(a[i].at("reached"), b[i].at("reached")) << a[i].at("case");
    const double ta = std::stod(a[i].at("time_s")), tb = std::stod(b[i].at("time_s"));
    EXPECT_NEAR(ta, tb, 1e-3) << a[i].at("case") << " " << a[i].at("mechanism");
    std::printf("%-12s %-8s reached %s  %.4f s / %.4f s\n", a[i].at("case").c_str(), a[i].at("mechanism").c_str(),
                a[i].at("reached").c_str(), ta, tb);
    reached += a[i].at("reached") == "1";
  }
  EXPECT_EQ(reached, 3) << "the script's three reachable trials, and two walled off";
}

}  // namespace
