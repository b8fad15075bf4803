// The report's figure: one facet per group (scene, mechanism, case, behaviour), the conditions side by side
// as dots with a median bar and a quartile box, beside them the range of the index along the trajectories
// (the paper's other measure), the group's tests underneath; pages of kPlotFacetsPerPage facets, four
// across, so that the width stays fixed for any number of cases.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <tuple>
#include <vector>

#include "kinhaptics/figures/figure.h"
#include "kinhaptics/figures/report_plot.h"

#include <cairo.h>

namespace kinhaptics::figures {
using evaluation::Comparison;
using evaluation::ConditionLabel;
using evaluation::RankTest;
using evaluation::Report;
using evaluation::ReportGroup;
using evaluation::SceneLabel;
using evaluation::TrialResult;
namespace {

constexpr int kFacetColumns = 4;
constexpr double kFacetW = 360, kFacetH = 370, kMargin = 16, kTitleH = 70;
constexpr double kPlotTop = 40, kPlotBottom = 144, kPlotLeft = 56;  // inside a facet
constexpr double kTimeW = 190;                                      // the times' plot
constexpr double kIndexLeft = 286, kIndexW = 64;                    // the index plot, right of the times
constexpr double kMinTimeRange = 1e-3;                              // [s] the servo tick: a y axis never spans less

using GroupKey = std::tuple<std::string, std::string, std::string, std::string>;
// The reached trials' numbers per condition: times, and each trial's lowest and highest index.
struct ConditionTrials {
  std::vector<double> times, index_min, index_max;
};
using TrialsByCondition = std::map<std::pair<GroupKey, std::pair<std::string, bool>>, ConditionTrials>;

// The second line of a condition's column label: what the student got besides the device.
std::string CueText(const ReportGroup& g) {
  if (g.device == "mouse") return g.force_feedback ? "pseudo-haptic" : "no cue";
  return g.force_feedback ? "force" : "no force";
}

Color DeviceColor(const std::string& device) {
  if (device == "mouse") return kMouseColor;
  if (device == "stylus") return kStylusColor;
  if (device == "haply") return kHaplyColor;
  return kScriptedColor;
}

std::string PShort(const RankTest& t) {
  char buf[96];
  if (t.p >= 1e-4) {
    std::snprintf(buf, sizeof(buf), "p = %.4f (%s %s)", t.p, t.method == "exact" ? "exact" : "normal",
                  t.name == "wilcoxon" ? "Wilcoxon" : "Mann-Whitney");
  } else {
    std::snprintf(buf, sizeof(buf), "p = %.1e (%s %s)", t.p, t.method == "exact" ? "exact" : "normal",
                  t.name == "wilcoxon" ? "Wilcoxon" : "Mann-Whitney");
  }
  return buf;
}

// Page k (1-based) of path: path itself for k = 1, else STEM-pK.EXT next to it.
std::string PagePath(const std::string& path, int k) {
  if (k == 1) return path;
  const std::filesystem::path p(path);
  return (p.parent_path() / (p.stem().string() + "-p" + std::to_string(k) + p.extension().string())).string();
}

struct Facet {
  GroupKey key;
  std::vector<const ReportGroup*> conditions;
  std::vector<const Comparison*> comparisons;
};

void DrawFacet(Figure& fig, const Facet& f, const TrialsByCondition& trials, double x0, double y0) {
  const auto& [scene, mech, case_name, behaviour] = f.key;
  TextStyle title;
  title.size = 13;
  title.bold = true;
  title.max_width = kFacetW - 8;
  fig.Text(x0 + 4, y0 + 2, mech + " / " + case_name, title);
  TextStyle sub;
  sub.size = 10;
  sub.color = Color{0.35, 0.35, 0.35};
  sub.max_width = kFacetW - 8;
  fig.Text(x0 + 4, y0 + 20, scene + ", " + (behaviour.empty() ? "behaviour not recorded" : behaviour), sub);

  double tmax = 0;
  for (const ReportGroup* g : f.conditions) {
    if (g->n > 0) tmax = std::max(tmax, g->max);
  }
  const double ymax = std::max(tmax * 1.08, kMinTimeRange);
  const std::vector<double> ticks = NiceTicks(0, ymax, 5);
  const double top_tick = ticks.empty() ? ymax : std::max(ymax, ticks.back());
  const int n_cols = std::max<int>(1, static_cast<int>(f.conditions.size()));
  const double plot_h = kFacetH - kPlotTop - kPlotBottom;
  PlotAxes ax{{x0 + kPlotLeft, y0 + kPlotTop, kTimeW, plot_h}, 0, static_cast<double>(n_cols), 0, top_tick};
  fig.DrawAxes(ax, "", "time [s]", std::vector<double>{}, ticks);
  PlotAxes ix{{x0 + kIndexLeft, y0 + kPlotTop, kIndexW, plot_h}, 0, static_cast<double>(n_cols), 0, 1};
  fig.DrawAxes(ix, "", "index, min to max", std::vector<double>{}, std::vector<double>{0, 0.5, 1});
  TextStyle col_label;
  col_label.size = 9;
  col_label.h = Align::kCenter;
  for (int c = 0; c < static_cast<int>(f.conditions.size()); ++c) {
    const ReportGroup& g = *f.conditions[static_cast<std::size_t>(c)];
    const double cx = ax.X(c + 0.5), half = std::min(0.32 * (ax.area.w / n_cols), 34.0);
    col_label.color = DeviceColor(g.device);
    fig.Text(cx, ax.area.y + ax.area.h + 4, g.device, col_label);
    fig.Text(cx, ax.area.y + ax.area.h + 16, CueText(g), col_label);
    TextStyle n_label = col_label;
    n_label.color = kInk;
    fig.Text(cx, ax.area.y + ax.area.h + 28, "n = " + std::to_string(g.n) + "/" + std::to_string(g.trials), n_label);
    const auto it = trials.find({f.key, {g.device, g.force_feedback}});
    if (it == trials.end() || g.n == 0) continue;
    const Color colour = DeviceColor(g.device);
    const bool filled = g.force_feedback;
    auto mark = [&](Point p, double r) {
      if (filled) {
        fig.Disc(p, r, colour);
      } else {
        fig.Ring(p, r - 0.2, LineStyle{colour, 1.4});
      }
    };
    // Quartile box and median bar, then the trials (a deterministic spread so that equal times stay visible).
    fig.FillRect({cx - half, ax.Y(g.q3), 2 * half, std::max(1.0, ax.Y(g.q1) - ax.Y(g.q3))},
                 Color{colour.r, colour.g, colour.b, 0.18});
    fig.StrokeRect({cx - half, ax.Y(g.q3), 2 * half, std::max(1.0, ax.Y(g.q1) - ax.Y(g.q3))}, LineStyle{colour, 1});
    const std::vector<double>& ts = it->second.times;
    const std::size_t shown = std::min<std::size_t>(ts.size(), 400);  // beyond that, dots are a smear: the box says it
    for (std::size_t i = 0; i < shown; ++i) {
      const double jitter = ts.size() > 1 ? (static_cast<double>(i % 9) / 8.0 - 0.5) * half * 1.4 : 0.0;
      mark({cx + jitter, ax.Y(ts[i])}, 3.2);
    }
    fig.Polyline({{cx - half, ax.Y(g.median)}, {cx + half, ax.Y(g.median)}}, LineStyle{kInk, 2.5});

    // The index: the condition's range (lowest index_min to highest index_max) as a bar with caps, each
    // trial's lowest and highest index as small marks beside it.
    const double ixc = ix.X(c + 0.5), cap = std::min(0.3 * (ix.area.w / n_cols), 6.0);
    fig.Polyline({{ixc, ix.Y(g.index_min)}, {ixc, ix.Y(g.index_max)}}, LineStyle{colour, 2.5});
    for (double v : {g.index_min, g.index_max}) {
      fig.Polyline({{ixc - cap, ix.Y(v)}, {ixc + cap, ix.Y(v)}}, LineStyle{colour, 1.5});
    }
    const ConditionTrials& ct = it->second;
    for (std::size_t i = 0; i < std::min<std::size_t>(ct.index_min.size(), 400); ++i) {
      mark({ixc + cap + 2.5, ix.Y(ct.index_min[i])}, 1.8);
      mark({ixc - cap - 2.5, ix.Y(ct.index_max[i])}, 1.8);
    }
  }
  TextStyle test_text;
  test_text.size = 9.5;
  test_text.max_width = kFacetW - 8;
  double ty = y0 + kFacetH - kPlotBottom + 44;
  for (const Comparison* c : f.comparisons) {
    const std::string line = (c->paper ? "paper: " : "") + c->a + " vs " + c->b + ": " +
                             (c->test ? PShort(*c->test) : std::string("too few trials"));
    TextStyle st = test_text;
    st.bold = c->paper;
    ty += fig.Text(x0 + 4, ty, line, st).h;
  }
}

}  // namespace

std::optional<std::string> WriteReportPlot(const Report& report, const std::vector<TrialResult>& rows,
                                           const std::string& path, std::vector<std::string>* pages) {
  const auto format = FigureFormatOf(path);
  if (!format) {
    return path + ": expected a figure file ending in .png, .svg or .pdf, got '" +
           std::filesystem::path(path).extension().string() + "'";
  }
  TrialsByCondition trials;
  for (const auto& r : rows) {
    if (!r.reached || !std::isfinite(r.time_s)) continue;
    ConditionTrials& ct =
        trials[{{SceneLabel(r.scene), r.mechanism, r.case_name, r.behaviour}, {r.device, r.force_feedback}}];
    ct.times.push_back(r.time_s);
    ct.index_min.push_back(std::clamp(r.index_min, 0.0, 1.0));
    ct.index_max.push_back(std::clamp(r.index_max, 0.0, 1.0));
  }
  std::vector<Facet> facets;
  for (const auto& g : report.groups) {
    const GroupKey key{g.scene, g.mechanism, g.case_name, g.behaviour};
    if (facets.empty() || facets.back().key != key) facets.push_back({key, {}, {}});
    facets.back().conditions.push_back(&g);
  }
  for (const auto& c : report.comparisons) {
    const GroupKey key{c.scene, c.mechanism, c.case_name, c.behaviour};
    for (auto& f : facets) {
      if (f.key == key) f.comparisons.push_back(&c);
    }
  }
  const int n_pages = std::max(1, static_cast<int>((facets.size() + kPlotFacetsPerPage - 1) / kPlotFacetsPerPage));
  const int cols = std::clamp(static_cast<int>(facets.size()), 1, kFacetColumns);
  const int rows_per_page =
      std::max(1, (std::min(static_cast<int>(facets.size()), kPlotFacetsPerPage) + cols - 1) / cols);
  const double width = 2 * kMargin + cols * kFacetW;
  const int legend_cols = cols >= 3 ? 5 : 2;
  // The Haply's two legend entries only when it has trials here: one more legend row.
  const bool haply =
      std::any_of(report.groups.begin(), report.groups.end(), [](const ReportGroup& g) { return g.device == "haply"; });
  const double kLegendH = (cols >= 3 ? 34 : 64) + (haply ? (cols >= 3 ? 20 : 32) : 0);
  const double height = kMargin + kTitleH + rows_per_page * kFacetH + kLegendH + kMargin;

  std::unique_ptr<Figure> fig;
  for (int page = 1; page <= n_pages; ++page) {
    if (page == 1 || *format != FigureFormat::kPdf) {
      if (fig) {
        if (auto e = fig->Finish()) return e;
      }
      if (auto e = Figure::Create(PagePath(path, page), width, height, &fig)) return e;
      if (pages != nullptr) pages->push_back(PagePath(path, page));
    } else {
      cairo_show_page(fig->cairo());  // the PDF's next page
    }
    TextStyle title;
    title.size = cols > 1 ? 16 : 13;
    title.bold = true;
    title.max_width = width - 2 * kMargin;
    const Rect title_box =
        fig->Text(kMargin, kMargin, "Time from catching the origin to reaching the target, per study case", title);
    TextStyle sub;
    sub.size = 11;
    sub.max_width = width - 2 * kMargin;
    std::string subtitle =
        "Reached trials; bar: median, box: quartiles; beside it the index along the trajectories (bar: the "
        "condition's lowest to highest, marks: each trial's lowest right, highest left); two-sided rank tests, "
        "the paper's comparison in bold";
    if (n_pages > 1) subtitle += "; page " + std::to_string(page) + " of " + std::to_string(n_pages);
    fig->Text(kMargin, title_box.y + title_box.h + 2, subtitle, sub);
    const std::size_t first = static_cast<std::size_t>(page - 1) * kPlotFacetsPerPage;
    if (facets.empty()) {
      TextStyle none;
      none.size = 14;
      fig->Text(kMargin, kMargin + kTitleH + 40, "no trials", none);
    }
    for (std::size_t i = first; i < std::min(facets.size(), first + kPlotFacetsPerPage); ++i) {
      const int k = static_cast<int>(i - first);
      DrawFacet(*fig, facets[i], trials, kMargin + (k % cols) * kFacetW, kMargin + kTitleH + (k / cols) * kFacetH);
    }
    const double ly = height - kMargin - kLegendH + 6;
    // The conditions of the report only: a legend entry without data reads as missing data.
    std::vector<LegendItem> legend;
    for (const char* device : {"mouse", "stylus", "haply"}) {
      const std::string name = device;
      for (const bool on : {name != "mouse", name == "mouse"}) {  // the report's order of the conditions
        if (std::none_of(report.groups.begin(), report.groups.end(),
                         [&](const ReportGroup& g) { return g.device == device && g.force_feedback == on; })) {
          continue;
        }
        legend.push_back({ConditionLabel(device, on),
                          on ? LegendItem::Kind::kDot : LegendItem::Kind::kRing,
                          {},
                          DeviceColor(device)});
      }
    }
    legend.push_back({"median", LegendItem::Kind::kLine, LineStyle{kInk, 2.5}});
    fig->Legend(kMargin, ly, legend, legend_cols);
  }
  return fig->Finish();
}

}  // namespace kinhaptics::figures
