// The evaluation report: conditions per group side by side, comparisons per group, as text, CSV or JSON.
#include "kinhaptics/evaluation/report.h"

#include "kinhaptics/text/number_text.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <numeric>
#include <set>
#include <sstream>
#include <tuple>

namespace kinhaptics::evaluation {
namespace {

// scene, mech, case, behaviour, felt law (FeltLaw)
using GroupKey = std::tuple<std::string, std::string, std::string, std::string, std::string>;

// The friction law a trial felt, for grouping: empty for the scene's law as set (or not recorded, schema 2
// and older), else "felt c = 0.66 N (fitted x0.44)": trials of one case that felt different laws are
// different groups.
std::string FeltLaw(const TrialResult& r) {
  if (!(r.felt_scale < 1.0)) return {};
  char text[96];
  std::snprintf(text, sizeof text, "felt c = %.3g N (fitted x%.3g)", r.felt_c_n, r.felt_scale);
  return text;
}
using ConditionKey = std::pair<std::string, bool>;  // device, feedback

std::string Fixed(double v, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*f", decimals, v);
  return buf;
}

// p to 4 decimals, or in scientific notation below 0.0001 so that a tiny p never reads as 0.
std::string PValue(double p) {
  if (p >= 1e-4) return Fixed(p, 4);
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.2e", p);
  return buf;
}

// A text table: every column as wide as its widest cell, two spaces apart; the first `left` columns
// left-aligned, the others right-aligned.
std::string Table(const std::vector<std::vector<std::string>>& rows, std::size_t left, const std::string& indent) {
  std::vector<std::size_t> w;
  for (const auto& r : rows) {
    if (w.size() < r.size()) w.resize(r.size(), 0);
    for (std::size_t c = 0; c < r.size(); ++c) w[c] = std::max(w[c], r[c].size());
  }
  std::ostringstream os;
  for (const auto& r : rows) {
    std::string line = indent;
    for (std::size_t c = 0; c < r.size(); ++c) {
      const std::string pad(w[c] - r[c].size(), ' ');
      if (c > 0) line += "  ";
      line += c < left ? r[c] + pad : pad + r[c];
    }
    while (!line.empty() && line.back() == ' ') line.pop_back();
    os << line << "\n";
  }
  return os.str();
}

// Devices in the report's order: the mouse, the stylus, the Haply, the scripted hand, then any other by name.
int DeviceRank(const std::string& device) {
  if (device == "mouse") return 0;
  if (device == "stylus") return 1;
  if (device == "haply") return 2;
  if (device == "scripted") return 3;
  return 4;
}

// Compares the reached trials of two conditions: Wilcoxon on per-participant medians when enough
// participants did both, else Mann-Whitney when both have enough trials.
Comparison Compare(const GroupKey& key, const std::string& a_name, const std::vector<const TrialResult*>& a,
                   const std::string& b_name, const std::vector<const TrialResult*>& b) {
  Comparison c;
  std::tie(c.scene, c.mechanism, c.case_name, c.behaviour, c.law) = key;
  c.a = a_name;
  c.b = b_name;
  std::vector<double> ta, tb;
  for (auto* r : a) ta.push_back(r->time_s);
  for (auto* r : b) tb.push_back(r->time_s);
  c.n_a = static_cast<int>(ta.size());
  c.n_b = static_cast<int>(tb.size());
  c.median_a = Median(ta);
  c.median_b = Median(tb);
  c.ratio = c.median_b > 0 ? c.median_a / c.median_b : 0.0;
  std::map<std::string, std::pair<std::vector<double>, std::vector<double>>> by_participant;
  for (auto* r : a) {
    if (!r->participant.empty()) by_participant[r->participant].first.push_back(r->time_s);
  }
  for (auto* r : b) {
    if (!r->participant.empty()) by_participant[r->participant].second.push_back(r->time_s);
  }
  std::vector<double> diffs;
  for (const auto& [who, t] : by_participant) {
    if (!t.first.empty() && !t.second.empty()) diffs.push_back(Median(t.first) - Median(t.second));
  }
  if (static_cast<int>(diffs.size()) >= kMinPairs) {
    c.test = WilcoxonSignedRank(diffs);
    if (!c.test) c.note = "every participant's medians are equal in both conditions";
  } else if (c.n_a >= kMinTrialsPerDevice && c.n_b >= kMinTrialsPerDevice) {
    c.test = MannWhitney(ta, tb);
  } else {
    c.note = "too few trials for a rank test (need " + std::to_string(kMinPairs) + " paired participants or " +
             std::to_string(kMinTrialsPerDevice) + " reached trials per condition)";
  }
  return c;
}

std::string TestText(const RankTest& t) {
  return t.name + (t.name == "wilcoxon" ? " W+ " : " U ") + Fixed(t.statistic, 1) + ", z " + Fixed(t.z, 3) + ", p " +
         PValue(t.p) + " (" + (t.method == "exact" ? "exact" : "normal approx., tie+continuity corrected") + ")";
}

}  // namespace

std::string ConditionLabel(const std::string& device, bool force_feedback) {
  if (device == "mouse") return force_feedback ? "mouse (pseudo-haptic)" : "mouse";
  return device + (force_feedback ? " with force" : " without force");
}

std::string SceneLabel(const std::string& path) {
  if (path == "<default>") return "default.toml";
  const std::string name = std::filesystem::path(path).filename().string();
  return name.empty() ? path : name;
}

Report ComputeReport(const std::vector<TrialResult>& rows) {
  Report rep;
  std::map<GroupKey, std::map<ConditionKey, std::vector<const TrialResult*>>> groups;
  for (const auto& r : rows) {
    groups[{SceneLabel(r.scene), r.mechanism, r.case_name, r.behaviour, FeltLaw(r)}][{r.device, r.force_feedback}]
        .push_back(&r);
  }
  for (const auto& [key, conditions] : groups) {
    // Conditions side by side; the std::map orders devices by name, feedback off before on: show on first.
    std::vector<std::pair<ConditionKey, const std::vector<const TrialResult*>*>> order;
    for (const auto& [ck, trials] : conditions) order.push_back({ck, &trials});
    std::stable_sort(order.begin(), order.end(), [](const auto& x, const auto& y) {
      if (x.first.first != y.first.first) {
        return std::pair{DeviceRank(x.first.first), x.first.first} <
               std::pair{DeviceRank(y.first.first), y.first.first};
      }
      // The mouse without the pseudo-haptic cue first (the paper's mouse), force devices with force first.
      return x.first.first == "mouse" ? (!x.first.second && y.first.second) : (x.first.second && !y.first.second);
    });
    std::map<std::string, std::vector<const TrialResult*>> reached_by_device;
    std::map<ConditionKey, std::vector<const TrialResult*>> reached_by_condition;
    for (const auto& [ck, trials_ptr] : order) {
      const auto& trials = *trials_ptr;
      ReportGroup g;
      std::tie(g.scene, g.mechanism, g.case_name, g.behaviour, g.law) = key;
      g.device = ck.first;
      g.force_feedback = ck.second;
      g.condition = ConditionLabel(ck.first, ck.second);
      g.trials = static_cast<int>(trials.size());
      std::vector<double> times;
      std::set<std::string> who;
      g.index_min = 1.0;
      g.index_max = 0.0;
      for (const TrialResult* t : trials) {
        if (!t->participant.empty()) who.insert(t->participant);
        g.force_max_n = std::max(g.force_max_n, t->force_max_n);
        g.force_clipped_s = std::max(g.force_clipped_s, t->force_clipped_s);
        g.force_error_max_n = std::max(g.force_error_max_n, t->force_error_max_n);
        if (!t->reached) continue;
        times.push_back(t->time_s);
        g.index_min = std::min(g.index_min, t->index_min);
        g.index_max = std::max(g.index_max, t->index_max);
        reached_by_device[g.device].push_back(t);
        reached_by_condition[ck].push_back(t);
      }
      g.participants = static_cast<int>(who.size());
      g.n = static_cast<int>(times.size());
      if (g.n > 0) {
        g.mean = std::accumulate(times.begin(), times.end(), 0.0) / g.n;
        g.median = Median(times);
        g.q1 = Quantile(times, 0.25);
        g.q3 = Quantile(times, 0.75);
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
    // The comparisons, by what the students got: the paper's first (the mouse, which shows the index by colour
    // and size only, against the stylus with force feedback), then each mouse against each force device with
    // and without force, each force device with against without, the mouse against the pseudo-haptic mouse,
    // and the force devices against one another with the same feedback. Every pair differs in something the
    // student saw or felt.
    std::vector<std::pair<ConditionKey, ConditionKey>> pairs;
    auto add = [&](const ConditionKey& x, const ConditionKey& y) {
      if (!reached_by_condition.count(x) || !reached_by_condition.count(y)) return;
      if (std::find(pairs.begin(), pairs.end(), std::pair{x, y}) == pairs.end()) pairs.push_back({x, y});
    };
    std::vector<std::string> force_devices;
    for (const char* d : {"stylus", "haply", "scripted"}) force_devices.push_back(d);
    for (const auto& [device, unused] : reached_by_device) {
      if (device != "mouse" && std::find(force_devices.begin(), force_devices.end(), device) == force_devices.end()) {
        force_devices.push_back(device);
      }
    }
    const ConditionKey mice[] = {{"mouse", false}, {"mouse", true}};
    for (const bool felt : {true, false}) {
      for (const ConditionKey& m : mice) {
        for (const std::string& d : force_devices) add(m, {d, felt});
      }
    }
    for (const std::string& d : force_devices) add({d, true}, {d, false});
    add(mice[0], mice[1]);
    for (std::size_t i = 0; i < force_devices.size(); ++i) {
      for (std::size_t j = i + 1; j < force_devices.size(); ++j) {
        for (const bool felt : {true, false}) add({force_devices[i], felt}, {force_devices[j], felt});
      }
    }
    for (std::size_t i = 0; i < pairs.size(); ++i) {
      const auto& [x, y] = pairs[i];
      Comparison c = Compare(key, ConditionLabel(x.first, x.second), reached_by_condition[x],
                             ConditionLabel(y.first, y.second), reached_by_condition[y]);
      c.paper = i == 0 && x.first == "mouse" && y.second && y.first != "scripted";
      rep.comparisons.push_back(std::move(c));
    }
  }
  return rep;
}

std::string FormatReport(const Report& report) {
  std::ostringstream os;
  if (report.groups.empty()) {
    os << "no trials\n";
    return os.str();
  }
  std::size_t gi = 0, ci = 0;
  bool first = true;
  while (gi < report.groups.size()) {
    const ReportGroup& head = report.groups[gi];
    const auto same = [&](const auto& x) {
      return x.scene == head.scene && x.mechanism == head.mechanism && x.case_name == head.case_name &&
             x.behaviour == head.behaviour && x.law == head.law;
    };
    if (!first) os << "\n";
    first = false;
    os << "case " << head.scene << "  " << head.mechanism << " / " << head.case_name << "  ("
       << (head.behaviour.empty() ? "behaviour not recorded" : head.behaviour) << (head.law.empty() ? "" : ", ")
       << head.law << ")\n";
    std::vector<std::vector<std::string>> rows{{"condition", "device", "feedback", "trials", "n", "median_s", "q1_s",
                                                "q3_s", "mean_s", "sd_s", "min_s", "max_s", "index_min", "index_max",
                                                "force_max_n", "clipped_s", "force_err_n"}};
    for (; gi < report.groups.size() && same(report.groups[gi]); ++gi) {
      const ReportGroup& g = report.groups[gi];
      std::vector<std::string> r{g.condition, g.device, g.force_feedback ? "on" : "off", std::to_string(g.trials),
                                 std::to_string(g.n)};
      if (g.n > 0) {
        for (double v : {g.median, g.q1, g.q3, g.mean, g.stddev, g.min, g.max, g.index_min, g.index_max}) {
          r.push_back(Fixed(v, 3));
        }
      } else {
        for (int k = 0; k < 9; ++k) r.push_back("-");
      }
      r.push_back(Fixed(g.force_max_n, 3));
      r.push_back(Fixed(g.force_clipped_s, 3));
      r.push_back(Fixed(g.force_error_max_n, 3));
      rows.push_back(r);
    }
    os << Table(rows, 3, "  ");
    for (; ci < report.comparisons.size() && same(report.comparisons[ci]); ++ci) {
      const Comparison& c = report.comparisons[ci];
      os << "  " << (c.paper ? "the paper's comparison: " : "") << c.a << " against " << c.b << ": median "
         << Fixed(c.median_a, 3) << " s (n " << c.n_a << ") vs " << Fixed(c.median_b, 3) << " s (n " << c.n_b
         << "), ratio " << Fixed(c.ratio, 3) << "; " << (c.test ? TestText(*c.test) : c.note) << "\n";
    }
  }
  return os.str();
}

std::string FormatReportCsv(const Report& report) {
  std::ostringstream os;
  auto q = [](const std::string& s) { return text::CsvField(s); };
  auto num = [](double v) {
    char buf[40];
    std::snprintf(buf, sizeof(buf), "%.10g", v);
    return std::string(buf);
  };
  os << "scene,mechanism,case,behaviour,condition,device,force_feedback,trials,n,participants,median_s,q1_s,q3_s,iqr_s,"
        "mean_s,sd_s,min_s,max_s,index_min,index_max,force_max_n,force_clipped_s,force_error_max_n\n";
  for (const auto& g : report.groups) {
    os << q(g.scene) << "," << q(g.mechanism) << "," << q(g.case_name) << "," << q(g.behaviour) << "," << q(g.condition)
       << "," << q(g.device) << "," << (g.force_feedback ? 1 : 0) << "," << g.trials << "," << g.n << ","
       << g.participants;
    for (double v : {g.median, g.q1, g.q3, g.iqr(), g.mean, g.stddev, g.min, g.max, g.index_min, g.index_max}) {
      os << "," << (g.n > 0 ? num(v) : "");
    }
    os << "," << num(g.force_max_n) << "," << num(g.force_clipped_s) << "," << num(g.force_error_max_n) << "\n";
  }
  os << "\nscene,mechanism,case,behaviour,paper,a,b,n_a,n_b,median_a_s,median_b_s,ratio,test,method,statistic,z,p,"
        "note\n";
  for (const auto& c : report.comparisons) {
    os << q(c.scene) << "," << q(c.mechanism) << "," << q(c.case_name) << "," << q(c.behaviour) << ","
       << (c.paper ? 1 : 0) << "," << q(c.a) << "," << q(c.b) << "," << c.n_a << "," << c.n_b << "," << num(c.median_a)
       << "," << num(c.median_b) << "," << num(c.ratio) << ",";
    if (c.test) {
      os << c.test->name << "," << c.test->method << "," << num(c.test->statistic) << "," << num(c.test->z) << ","
         << num(c.test->p) << ",";
    } else {
      os << ",,,,," << q(c.note);
    }
    os << "\n";
  }
  return os.str();
}

std::string FormatReportJson(const Report& report) {
  using nlohmann::json;
  json groups = json::array(), comparisons = json::array();
  for (const auto& g : report.groups) {
    json j{{"scene", g.scene},
           {"mechanism", g.mechanism},
           {"case", g.case_name},
           {"behaviour", g.behaviour},
           {"condition", g.condition},
           {"device", g.device},
           {"force_feedback", g.force_feedback},
           {"trials", g.trials},
           {"n", g.n},
           {"participants", g.participants},
           {"force_max_n", g.force_max_n},
           {"force_clipped_s", g.force_clipped_s},
           {"force_error_max_n", g.force_error_max_n}};
    if (!g.law.empty()) j["felt_law"] = g.law;
    if (g.n > 0) {
      j.update(json{{"median_s", g.median},
                    {"q1_s", g.q1},
                    {"q3_s", g.q3},
                    {"iqr_s", g.iqr()},
                    {"mean_s", g.mean},
                    {"sd_s", g.stddev},
                    {"min_s", g.min},
                    {"max_s", g.max},
                    {"index_min", g.index_min},
                    {"index_max", g.index_max}});
    }
    groups.push_back(j);
  }
  for (const auto& c : report.comparisons) {
    json j{{"scene", c.scene},
           {"mechanism", c.mechanism},
           {"case", c.case_name},
           {"behaviour", c.behaviour},
           {"paper", c.paper},
           {"a", c.a},
           {"b", c.b},
           {"n_a", c.n_a},
           {"n_b", c.n_b},
           {"median_a_s", c.median_a},
           {"median_b_s", c.median_b},
           {"ratio", c.ratio}};
    if (c.test) {
      j["test"] = json{{"name", c.test->name}, {"method", c.test->method}, {"statistic", c.test->statistic},
                       {"z", c.test->z},       {"p", c.test->p},           {"n1", c.test->n1},
                       {"n2", c.test->n2}};
    } else {
      j["note"] = c.note;
    }
    comparisons.push_back(j);
  }
  return json{{"groups", groups}, {"comparisons", comparisons}}.dump(2) + "\n";
}

}  // namespace kinhaptics::evaluation
