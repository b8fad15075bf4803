#pragma once
/// `kinhaptics report`: the evaluation of a results data set (paper section 4.4, "does haptic feedback
/// help?"). Trials are grouped by scene, mechanism, study case and behaviour (kinematic / dynamic); within a
/// group each condition, what the student got (ConditionLabel: the mouse, the pseudo-haptic mouse, a force
/// device with or without force), gets a row side by side: trials, reached n, median and interquartile range
/// of the times, mean, sd, min, max, the lowest and highest index along the trajectories and the force
/// columns. Then, per group, the comparisons (Comparison: the paper's first, mouse against stylus with
/// force), each with the ratio of the median times and a two-sided rank test when there are enough trials:
/// Wilcoxon signed-rank on per-participant medians when kMinPairs participants did both conditions, else
/// Mann-Whitney U.
///
/// The p values. Mann-Whitney: exact (the permutation distribution of U) when no time is tied and the
/// smaller sample has at most kExactMannWhitneyMaxN trials, else the normal approximation of U with the tie
/// correction of its variance and a continuity correction of 0.5 (scipy.stats.mannwhitneyu's default,
/// method='auto', use_continuity=True, gives the same p in both cases). Wilcoxon: zero differences dropped
/// first (Wilcoxon's own treatment, zero_method='wilcox'); exact (the distribution of W+ over the 2^n sign
/// patterns) when no difference was zero, none of |d| is tied and n <= kExactWilcoxonMaxN, else the normal
/// approximation of W+ with the tie correction of its variance (sum of t^3 - t over tie groups / 48) and a
/// continuity correction of 0.5: scipy.stats.wilcoxon(d, zero_method='wilcox', correction=True,
/// method='approx'). scipy's default differs there: it takes no continuity correction (correction=False), so
/// with a zero or a tie its p is smaller: -4, -4, -2.5, 0, -2, -5 give p 0.0579 here, 0.0422 from
/// scipy.stats.wilcoxon(d) (scipy 1.10). Without zeros and ties both are exact. No correction for the number
/// of comparisons (Bonferroni, Holm) is applied: each
/// p is that of its own test. The method is named beside each p.

#include <optional>
#include <string>
#include <vector>

#include "kinhaptics/evaluation/results.h"

namespace kinhaptics::evaluation {

/// Fewest reached trials per condition for the Mann-Whitney test, and fewest paired participants for
/// Wilcoxon [-].
inline constexpr int kMinTrialsPerDevice = 5;
inline constexpr int kMinPairs = 6;
/// Largest sizes for the exact distributions (scipy.stats' 'auto' limits) [-].
inline constexpr int kExactMannWhitneyMaxN = 8;
inline constexpr int kExactWilcoxonMaxN = 50;

/// The name a scene goes by in reports: its file name, however the path was spelled, and "default.toml"
/// for the built-in default scene (the GUI's "<default>"), which is scenes/default.toml compiled in.
std::string SceneLabel(const std::string& scene_path);

/// What the student got, by device and force-feedback flag: "mouse" (flag off: the index shown by colour and
/// cursor size only, the paper's mouse), "mouse (pseudo-haptic)" (flag on: the mouse renders no force, the
/// displayed proxy lags where the friction is high, haptics/mouse_device.h), "stylus with force", "stylus
/// without force", and likewise for the haply, the scripted hand and any other device.
std::string ConditionLabel(const std::string& device, bool force_feedback);

/// One condition of one group: device and force-feedback setting.
struct ReportGroup {
  std::string scene, mechanism, case_name, behaviour, device;
  std::string condition;  ///< ConditionLabel(device, force_feedback)
  /// The friction law felt, when it was not the scene's as set ("felt c = 0.66 N (fitted x0.44)"): trials
  /// that felt different laws are grouped apart. Empty: the scene's law (or not recorded).
  std::string law;
  bool force_feedback = true;
  int trials = 0;                ///< all trials
  int n = 0;                     ///< reached trials (the times below are theirs)
  int participants = 0;          ///< distinct non-empty participant labels among the trials
  double median = 0;             ///< median time [s]
  double q1 = 0, q3 = 0;         ///< first and third quartiles of the times [s] (linear interpolation, Quantile)
  double mean = 0;               ///< mean time [s]
  double stddev = 0;             ///< sample standard deviation of the times [s] (0 for n < 2)
  double min = 0, max = 0;       ///< fastest and slowest time [s]
  double index_min = 0;          ///< smallest index_min over the reached trials [-]
  double index_max = 0;          ///< largest index_max over the reached trials [-]
  double force_max_n = 0;        ///< largest force sent to the device over all trials [N]
  double force_clipped_s = 0;    ///< force fidelity: largest force_clipped_s of one trial [s]
  double force_error_max_n = 0;  ///< force fidelity: largest |sent - intended| force over all trials [N]
  double iqr() const { return q3 - q1; }
};

/// Result of a two-sided rank test.
struct RankTest {
  std::string name;      ///< "mann-whitney" or "wilcoxon"
  std::string method;    ///< "exact" or "normal" (tie- and continuity-corrected approximation)
  double statistic = 0;  ///< U of the first sample, or W+ of the differences (first - second)
  double z = 0;          ///< the normal approximation's z (also given for exact tests)
  double p = 1;          ///< two-sided p-value by `method`
  int n1 = 0, n2 = 0;    ///< sample sizes (Wilcoxon: pairs with a non-zero difference, and 0)
};

/// Two conditions of one group compared. Per group, in this order: each mouse (plain, then pseudo-haptic)
/// against each force device with force (the first of them, the plain mouse against the stylus with force
/// when both are there, is the paper's comparison), then against each without force; each force device with
/// against without force; the mouse against the pseudo-haptic mouse; the force devices against one another
/// with the same setting. Conditions with no reached trial are left out.
struct Comparison {
  std::string scene, mechanism, case_name, behaviour, law;
  std::string a, b;                   ///< the conditions' names (ConditionLabel)
  bool paper = false;                 ///< the paper's comparison: a mouse against a force device with force
  int n_a = 0, n_b = 0;               ///< reached trials
  double median_a = 0, median_b = 0;  ///< [s]
  double ratio = 0;                   ///< median_a / median_b [-] (0 when median_b is 0)
  std::optional<RankTest> test;       ///< nullopt when there are too few trials
  std::string note;                   ///< why there is no test, if there is none
};

struct Report {
  std::vector<ReportGroup> groups;      ///< sorted by scene, mechanism, case, behaviour, device, feedback
  std::vector<Comparison> comparisons;  ///< in the groups' order
};

/// Groups and compares the rows.
Report ComputeReport(const std::vector<TrialResult>& rows);
/// The report as text tables (columns sized to their widest cell, so that numbers never run together).
std::string FormatReport(const Report& report);
/// The per-condition numbers as CSV (one header line, one row per condition; then a blank line and the
/// comparisons as a second CSV table).
std::string FormatReportCsv(const Report& report);
/// The whole report as JSON ({"groups": [...], "comparisons": [...]}).
std::string FormatReportJson(const Report& report);

/// Median of values (the mean of the two middle ones for an even count); 0 for none.
double Median(std::vector<double> values);
/// Quantile q in [0, 1] by linear interpolation between order statistics (numpy's default, R type 7):
/// position (n - 1) q. 0 for none.
double Quantile(std::vector<double> values, double q);
/// Mann-Whitney U test of a against b (U of a); exact when untied and min(n_a, n_b) <= kExactMannWhitneyMaxN,
/// else normal; nullopt when a or b is empty.
std::optional<RankTest> MannWhitney(const std::vector<double>& a, const std::vector<double>& b);
/// Wilcoxon signed-rank test of the paired differences d (zeros dropped); exact when there were no zeros,
/// no ties among |d| and at most kExactWilcoxonMaxN differences, else normal; nullopt when none is non-zero.
std::optional<RankTest> WilcoxonSignedRank(const std::vector<double>& d);

}  // namespace kinhaptics::evaluation
