// Statistics of a results log: tables per case and device, mouse against stylus, and a PNG of the times.
#include "kinhaptics/scenes/report.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdint>
#include <filesystem>
#include <map>
#include <numeric>
#include <sstream>
#include <tuple>

namespace kinhaptics::scenes {
namespace {

// Average ranks (1-based) of values, ties sharing their mean rank; also sum over tie groups of t^3 - t.
std::vector<double> Ranks(const std::vector<double>& v, double* tie_term) {
  std::vector<std::size_t> order(v.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return v[a] < v[b]; });
  std::vector<double> rank(v.size());
  double ties = 0;
  for (std::size_t i = 0; i < order.size();) {
    std::size_t j = i;
    while (j + 1 < order.size() && v[order[j + 1]] == v[order[i]]) ++j;
    const double r = 0.5 * static_cast<double>(i + j) + 1.0;
    for (std::size_t k = i; k <= j; ++k) rank[order[k]] = r;
    const double t = static_cast<double>(j - i + 1);
    ties += t * t * t - t;
    i = j + 1;
  }
  if (tie_term != nullptr) *tie_term = ties;
  return rank;
}

double TwoSidedP(double z) { return std::erfc(std::abs(z) / std::sqrt(2.0)); }

// z with a continuity correction of 0.5 toward the mean.
double ContinuityZ(double stat, double mu, double sigma) {
  if (!(sigma > 0)) return 0.0;
  const double diff = stat - mu;
  const double corrected = diff > 0.5 ? diff - 0.5 : (diff < -0.5 ? diff + 0.5 : 0.0);
  return corrected / sigma;
}

using GroupKey = std::tuple<std::string, std::string, std::string, std::string, bool>;
using CaseKey = std::tuple<std::string, std::string, std::string>;

// Trials name their scene by path, spelled as the runner or the GUI was given it: group by the file name.
std::string SceneLabel(const std::string& path) { return std::filesystem::path(path).filename().string(); }

std::string Fixed(double v, int decimals) {
  char buf[48];
  std::snprintf(buf, sizeof(buf), "%.*f", decimals, v);
  return buf;
}

std::string Pad(const std::string& s, std::size_t w) { return s.size() >= w ? s : s + std::string(w - s.size(), ' '); }
std::string PadLeft(const std::string& s, std::size_t w) {
  return s.size() >= w ? s : std::string(w - s.size(), ' ') + s;
}

}  // namespace

double Median(std::vector<double> values) {
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  const std::size_t n = values.size();
  return n % 2 == 1 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

std::optional<RankTest> MannWhitney(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.empty() || b.empty()) return std::nullopt;
  std::vector<double> all(a);
  all.insert(all.end(), b.begin(), b.end());
  double ties = 0;
  const std::vector<double> rank = Ranks(all, &ties);
  double r1 = 0;
  for (std::size_t i = 0; i < a.size(); ++i) r1 += rank[i];
  const double n1 = static_cast<double>(a.size()), n2 = static_cast<double>(b.size()), n = n1 + n2;
  RankTest t;
  t.name = "mann-whitney";
  t.n1 = static_cast<int>(a.size());
  t.n2 = static_cast<int>(b.size());
  t.statistic = r1 - n1 * (n1 + 1) / 2;
  const double mu = n1 * n2 / 2;
  const double var = n1 * n2 / 12.0 * ((n + 1) - ties / (n * (n - 1)));
  t.z = ContinuityZ(t.statistic, mu, std::sqrt(std::max(0.0, var)));
  t.p = TwoSidedP(t.z);
  return t;
}

std::optional<RankTest> WilcoxonSignedRank(const std::vector<double>& d) {
  std::vector<double> nz, mag;
  for (double x : d) {
    if (x != 0.0) {
      nz.push_back(x);
      mag.push_back(std::abs(x));
    }
  }
  if (nz.empty()) return std::nullopt;
  double ties = 0;
  const std::vector<double> rank = Ranks(mag, &ties);
  double w_plus = 0;
  for (std::size_t i = 0; i < nz.size(); ++i) {
    if (nz[i] > 0) w_plus += rank[i];
  }
  const double n = static_cast<double>(nz.size());
  RankTest t;
  t.name = "wilcoxon";
  t.n1 = static_cast<int>(nz.size());
  t.statistic = w_plus;
  const double mu = n * (n + 1) / 4;
  const double var = n * (n + 1) * (2 * n + 1) / 24.0 - ties / 48.0;
  t.z = ContinuityZ(w_plus, mu, std::sqrt(std::max(0.0, var)));
  t.p = TwoSidedP(t.z);
  return t;
}

Report ComputeReport(const std::vector<TrialResult>& rows) {
  Report rep;
  std::map<GroupKey, std::vector<const TrialResult*>> groups;
  for (const auto& r : rows) {
    groups[{SceneLabel(r.scene), r.mechanism, r.case_name, r.device, r.force_feedback}].push_back(&r);
  }
  for (const auto& [key, trials] : groups) {
    ReportGroup g;
    std::tie(g.scene, g.mechanism, g.case_name, g.device, g.force_feedback) = key;
    g.trials = static_cast<int>(trials.size());
    std::vector<double> times;
    g.index_min = 1.0;
    g.index_max = 0.0;
    for (const TrialResult* t : trials) {
      if (!t->reached) continue;
      times.push_back(t->time_s);
      g.index_min = std::min(g.index_min, t->index_min);
      g.index_max = std::max(g.index_max, t->index_max);
    }
    g.n = static_cast<int>(times.size());
    if (g.n > 0) {
      g.mean = std::accumulate(times.begin(), times.end(), 0.0) / g.n;
      g.median = Median(times);
      g.min = *std::min_element(times.begin(), times.end());
      g.max = *std::max_element(times.begin(), times.end());
      if (g.n > 1) {
        double ss = 0;
        for (double x : times) ss += (x - g.mean) * (x - g.mean);
        g.stddev = std::sqrt(ss / (g.n - 1));
      }
    } else {
      g.index_min = g.index_max = 0.0;
    }
    rep.groups.push_back(g);
  }

  // Mouse against stylus, per case.
  std::map<CaseKey, std::pair<std::vector<const TrialResult*>, std::vector<const TrialResult*>>> cases;
  for (const auto& r : rows) {
    if (!r.reached) continue;
    auto& c = cases[{SceneLabel(r.scene), r.mechanism, r.case_name}];
    if (r.device == "mouse") c.first.push_back(&r);
    if (r.device == "stylus") c.second.push_back(&r);
  }
  for (const auto& [key, pair] : cases) {
    const auto& [mouse, stylus] = pair;
    if (mouse.empty() || stylus.empty()) continue;
    DeviceComparison c;
    std::tie(c.scene, c.mechanism, c.case_name) = key;
    std::vector<double> tm, ts;
    for (auto* r : mouse) tm.push_back(r->time_s);
    for (auto* r : stylus) ts.push_back(r->time_s);
    c.n_mouse = static_cast<int>(tm.size());
    c.n_stylus = static_cast<int>(ts.size());
    c.median_mouse = Median(tm);
    c.median_stylus = Median(ts);
    c.ratio = c.median_stylus > 0 ? c.median_mouse / c.median_stylus : 0.0;
    // Paired by participant: each labelled participant's median time per device.
    std::map<std::string, std::pair<std::vector<double>, std::vector<double>>> by_participant;
    for (auto* r : mouse) {
      if (!r->participant.empty()) by_participant[r->participant].first.push_back(r->time_s);
    }
    for (auto* r : stylus) {
      if (!r->participant.empty()) by_participant[r->participant].second.push_back(r->time_s);
    }
    std::vector<double> diffs;
    for (const auto& [who, t] : by_participant) {
      if (!t.first.empty() && !t.second.empty()) diffs.push_back(Median(t.first) - Median(t.second));
    }
    if (static_cast<int>(diffs.size()) >= kMinPairs) {
      c.test = WilcoxonSignedRank(diffs);
      if (!c.test) c.note = "every participant's mouse and stylus medians are equal";
    } else if (c.n_mouse >= kMinTrialsPerDevice && c.n_stylus >= kMinTrialsPerDevice) {
      c.test = MannWhitney(tm, ts);
    } else {
      c.note = "too few trials for a rank test (need " + std::to_string(kMinPairs) + " paired participants or " +
               std::to_string(kMinTrialsPerDevice) + " reached trials per device)";
    }
    rep.comparisons.push_back(c);
  }
  return rep;
}

std::string FormatReport(const Report& report) {
  std::ostringstream os;
  if (report.groups.empty()) {
    os << "no trials\n";
    return os.str();
  }
  std::string current;
  for (const auto& g : report.groups) {
    const std::string heading = g.scene + "  " + g.mechanism + " / " + g.case_name;
    if (heading != current) {
      if (!current.empty()) os << "\n";
      current = heading;
      os << "case " << heading << "\n";
      os << "  " << Pad("device", 9) << Pad("feedback", 9) << PadLeft("trials", 7) << PadLeft("n", 4)
         << PadLeft("mean_s", 9) << PadLeft("median_s", 9) << PadLeft("sd_s", 8) << PadLeft("min_s", 8)
         << PadLeft("max_s", 8) << PadLeft("index_min", 10) << PadLeft("index_max", 10) << "\n";
    }
    os << "  " << Pad(g.device, 9) << Pad(g.force_feedback ? "on" : "off", 9)
       << PadLeft(std::to_string(g.trials), 7) << PadLeft(std::to_string(g.n), 4);
    if (g.n > 0) {
      os << PadLeft(Fixed(g.mean, 3), 9) << PadLeft(Fixed(g.median, 3), 9) << PadLeft(Fixed(g.stddev, 3), 8)
         << PadLeft(Fixed(g.min, 3), 8) << PadLeft(Fixed(g.max, 3), 8) << PadLeft(Fixed(g.index_min, 3), 10)
         << PadLeft(Fixed(g.index_max, 3), 10);
    } else {
      os << "  (none reached the target)";
    }
    os << "\n";
  }
  os << "\nmouse against stylus\n";
  if (report.comparisons.empty()) os << "  no case has reached trials with both the mouse and the stylus\n";
  for (const auto& c : report.comparisons) {
    os << "  " << c.scene << "  " << c.mechanism << " / " << c.case_name << ": median mouse "
       << Fixed(c.median_mouse, 3) << " s (n " << c.n_mouse << "), stylus " << Fixed(c.median_stylus, 3)
       << " s (n " << c.n_stylus << "), ratio mouse/stylus " << Fixed(c.ratio, 3);
    if (c.test) {
      os << "; " << c.test->name << (c.test->name == "wilcoxon" ? " W+ " : " U ") << Fixed(c.test->statistic, 1)
         << ", z " << Fixed(c.test->z, 3) << ", p " << Fixed(c.test->p, 4);
    } else {
      os << "; " << c.note;
    }
    os << "\n";
  }
  return os.str();
}

}  // namespace kinhaptics::scenes
