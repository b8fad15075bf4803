// Checks the screenshots of the GUI a class relies on (made by ctest under xvfb-run, tests/gui/CMakeLists.txt):
// trials that do not depend on the graphics rate, every five-bar mode reachable from the panel, the trials
// table, the error banner, labels that never overlap, no tooltip in a screenshot. The PNG is the evidence
// where pixels can say it; the status JSON says where things were drawn (rectangles) and what ran.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include "shot_check.h"

namespace {

using namespace shot_check;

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

const char* kSizes[] = {"1280x720", "1920x1080"};

// A rectangle of the status JSON, [x0, y0, x1, y1] in window pixels (fractional: ImGui's layout).
using Box = std::array<double, 4>;
Box BoxOf(const json& j) { return {j[0].get<double>(), j[1].get<double>(), j[2].get<double>(), j[3].get<double>()}; }
bool Overlaps(const Box& a, const Box& b) { return a[0] < b[2] && b[0] < a[2] && a[1] < b[3] && b[1] < a[3]; }

// Each of the five-bar's four working modes, chosen by its panel radio at the default scene's start: taken
// (the live mode is the one chosen, with the assembly mode it has there), nothing refused.
TEST(WorkingModes, EachOfTheFourChosenFromThePanelAtTheStart) {
  for (const char* size : kSizes) {
    for (const auto& [name, s1, s2] :
         {std::tuple{"1_1", 1, 1}, std::tuple{"1_m1", 1, -1}, std::tuple{"m1_1", -1, 1}, std::tuple{"m1_m1", -1, -1}}) {
      const Shot s = Load(std::string("working_mode_") + name + "_" + size);
      const json& fb = s.status["mechanisms"]["fivebar"];
      EXPECT_EQ(fb["mode_live"]["working"][0].get<int>(), s1) << s.name << " " << fb.dump();
      EXPECT_EQ(fb["mode_live"]["working"][1].get<int>(), s2) << s.name;
      EXPECT_EQ(fb["mode_selected"], fb["mode_live"]) << s.name;
      EXPECT_EQ(fb["mode_refusal"].get<std::string>(), "") << s.name;
      EXPECT_TRUE(s.status["errors"].empty()) << s.name << " " << s.status["errors"].dump();
      EXPECT_EQ(s.status["panel_tab"].get<int>(), 1) << s.name << ": the five-bar's tab is shown";
    }
  }
}

// The compare trial: two rows, the user's in the dynamic behaviour and the ghost's, marked, in the
// kinematic one; the ghost's row is drawn in the ghost's cyan in the Evaluation panel.
TEST(GhostTrials, GhostRowsMarkedWithTheirBehaviour) {
  for (const char* size : kSizes) {
    const Shot s = Load(std::string("class_compare_") + size);
    const json& t = s.status["trials"];
    ASSERT_EQ(t.size(), 2u) << s.name << " " << t.dump();
    EXPECT_FALSE(t[0]["ghost"].get<bool>()) << s.name;
    EXPECT_EQ(t[0]["behaviour"].get<std::string>(), "dynamic") << s.name;
    EXPECT_TRUE(t[1]["ghost"].get<bool>()) << s.name;
    EXPECT_EQ(t[1]["behaviour"].get<std::string>(), "kinematic") << s.name;
    EXPECT_EQ(s.status["panel_tab"].get<int>(), 3) << s.name << ": the Evaluation tab is shown";
    // The ghost's cyan text (115, 230, 255) in the panel, right of the view.
    const double x0 = s.status["view"]["width"].get<double>();
    int cyan = 0;
    for (int y = 0; y < s.height; ++y) {
      for (int x = static_cast<int>(x0); x < s.width; ++x) {
        const Rgb c = s.At(x, y);
        cyan += c.b > 200 && c.g > 170 && c.r < 150;
      }
    }
    EXPECT_GT(cyan, 40) << s.name << ": no ghost-coloured row in the panel";
  }
}

// A broken scene's banner: inside the window, in the view, clear of every legend and of the panel; and its
// pixels are the banner's red (nothing drawn over it but its own text).
TEST(ErrorBanner, BrokenSceneBannerInsideAndUncovered) {
  for (const char* size : kSizes) {
    const Shot s = Load(std::string("class_broken_") + size);
    const json& banners = s.status["banners"];
    ASSERT_EQ(banners.size(), 1u) << s.name << " " << banners.dump();
    const Box b = BoxOf(banners[0]["rect"]);
    EXPECT_GE(b[0], 0) << s.name;
    EXPECT_GE(b[1], 0) << s.name;
    EXPECT_LE(b[2], s.width) << s.name;
    EXPECT_LE(b[3], s.height) << s.name;
    const double view_x1 = s.status["view"]["x"].get<double>() + s.status["view"]["width"].get<double>();
    EXPECT_LE(b[2], view_x1) << s.name << ": the banner runs under the panel";
    for (const auto& [key, box] : s.status["legend_boxes"].items()) {
      EXPECT_FALSE(Overlaps(b, BoxOf(box["rect"]))) << s.name << ": the " << key << " legend covers the banner";
    }
    int red = 0, total = 0;
    for (int y = static_cast<int>(b[1]) + 2; y < static_cast<int>(b[3]) - 2; ++y) {
      for (int x = static_cast<int>(b[0]) + 2; x < static_cast<int>(b[2]) - 2; ++x) {
        const Rgb c = s.At(x, y);
        ++total;
        red += c.r > 120 && c.r < 180 && c.g < 50 && c.b < 50;
      }
    }
    // White text covers a part of it; anything else drawn over it would take the red away.
    EXPECT_GT(red, total * 6 / 10) << s.name << ": " << red << " of " << total << " banner pixels red";
    EXPECT_EQ(s.status["errors"].size(), 1u) << s.name << " " << s.status["errors"].dump();
  }
}

// The `close` cases with names and every case's points: no two of the view's text rectangles (labels,
// names, the mode labels, the legends, the banners, the grid's scale) overlap, and every label found a free
// place.
TEST(LabelsApart, NoTwoLabelsOverlapInTheCloseCases) {
  for (const char* size : kSizes) {
    for (const char* m : {"serial", "fivebar"}) {
      const Shot s = Load(std::string("class_close_") + m + "_" + size);
      const json& t = s.status["view_text"];
      EXPECT_GT(t.size(), 20u) << s.name << ": names and case points should be on";
      for (std::size_t i = 0; i < t.size(); ++i) {
        for (std::size_t k = i + 1; k < t.size(); ++k) {
          EXPECT_FALSE(Overlaps(BoxOf(t[i]["rect"]), BoxOf(t[k]["rect"])))
              << s.name << ": '" << t[i]["text"].get<std::string>() << "' on '" << t[k]["text"].get<std::string>()
              << "'";
        }
      }
      EXPECT_EQ(s.status["view_text_crowded"].get<int>(), 0) << s.name;
    }
  }
}

// No screenshot shows a tooltip or the system pointer (screenshot mode ignores the X pointer).
TEST(NoTooltip, NoneInAnyScreenshot) {
  std::vector<std::string> names{"frame_rate_8", "frame_rate_60"};
  for (const char* size : kSizes) {
    for (const char* n : {"working_mode_1_1_", "working_mode_m1_m1_", "class_compare_", "class_broken_",
                          "class_close_serial_", "class_close_fivebar_"}) {
      names.push_back(std::string(n) + size);
    }
  }
  for (const std::string& n : names) {
    const Shot s = Load(n);
    EXPECT_FALSE(s.status["tooltip_shown"].get<bool>()) << n;
    EXPECT_EQ(s.status["system_pointer"].get<std::string>(), "hidden") << n;
  }
}

}  // namespace
