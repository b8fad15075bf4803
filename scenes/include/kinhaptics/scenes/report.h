#pragma once
/// `kinhaptics report`: the evaluation of a results data set (paper section 4.4, "does haptic feedback
/// help?"). Trials are grouped by scene, mechanism, study case and behaviour (kinematic / dynamic); within a
/// group each condition (device, force feedback on / off) gets a row side by side: trials, reached n, median
/// and interquartile range of the times, mean, sd, min, max, the lowest and highest index along the
/// trajectories and the force columns. Then, per group, the comparisons: mouse against stylus, and feedback on
/// against off for each device that has both, each with the ratio of the median times and a two-sided rank
/// test when there are enough trials: Wilcoxon signed-rank on per-participant medians when kMinPairs
/// participants did both conditions, else Mann-Whitney U. Both are exact (the permutation distribution) for
/// small untied samples, as scipy.stats' default method: Mann-Whitney when the smaller sample has at most
/// kExactMannWhitneyMaxN trials and no time is tied, Wilcoxon when there are at most kExactWilcoxonMaxN
/// non-zero differences, none tied and none zero; otherwise the normal approximation with tie correction
/// and continuity correction. The method is named beside each p.

#include <optional>
#include <string>
#include <vector>

#include "kinhaptics/scenes/results.h"

namespace kinhaptics::scenes {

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

/// One condition of one group: device and force-feedback setting.
struct ReportGroup {
  std::string scene, mechanism, case_name, behaviour, device;
  /// The friction law felt, when it was not the scene's as set ("felt c = 0.66 N (fitted x0.44)"): trials
  /// that felt different laws are grouped apart. Empty: the scene's law (or not recorded).
  std::string law;
  bool force_feedback = true;
  int trials = 0;          ///< all trials
  int n = 0;               ///< reached trials (the times below are theirs)
  int participants = 0;    ///< distinct non-empty participant labels among the trials
  double median = 0;       ///< median time [s]
  double q1 = 0, q3 = 0;   ///< first and third quartiles of the times [s] (linear interpolation, Quantile)
  double mean = 0;         ///< mean time [s]
  double stddev = 0;       ///< sample standard deviation of the times [s] (0 for n < 2)
  double min = 0, max = 0; ///< fastest and slowest time [s]
  double index_min = 0;    ///< smallest index_min over the reached trials [-]
  double index_max = 0;    ///< largest index_max over the reached trials [-]
  double force_max_n = 0;  ///< largest force sent to the device over all trials [N]
  double force_clipped_s = 0;    ///< force fidelity: largest force_clipped_s of one trial [s]
  double force_error_max_n = 0;  ///< force fidelity: largest |sent - intended| force over all trials [N]
  double iqr() const { return q3 - q1; }
};

/// Result of a two-sided rank test.
struct RankTest {
  std::string name;     ///< "mann-whitney" or "wilcoxon"
  std::string method;   ///< "exact" or "normal" (tie- and continuity-corrected approximation)
  double statistic = 0; ///< U of the first sample, or W+ of the differences (first - second)
  double z = 0;         ///< the normal approximation's z (also given for exact tests)
  double p = 1;         ///< two-sided p-value by `method`
  int n1 = 0, n2 = 0;   ///< sample sizes (Wilcoxon: pairs with a non-zero difference, and 0)
};

/// Two conditions of one group compared: mouse against stylus (every feedback setting of each device), or
/// one device with feedback on against off.
struct Comparison {
  std::string scene, mechanism, case_name, behaviour, law;
  std::string a, b;                   ///< the conditions' names: "mouse", "stylus", "stylus feedback on", ...
  int n_a = 0, n_b = 0;               ///< reached trials
  double median_a = 0, median_b = 0;  ///< [s]
  double ratio = 0;                   ///< median_a / median_b [-] (0 when median_b is 0)
  std::optional<RankTest> test;       ///< nullopt when there are too few trials
  std::string note;                   ///< why there is no test, if there is none
};

struct Report {
  std::vector<ReportGroup> groups;        ///< sorted by scene, mechanism, case, behaviour, device, feedback
  std::vector<Comparison> comparisons;    ///< in the groups' order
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

/// Draws the reached trials' times, one facet per group (scene, mechanism, case, behaviour) with the
/// conditions side by side: dots (filled: feedback on, ring: off) in the device's colour, the median as a bar
/// and the quartiles as a box, and the group's tests. At most kPlotFacetsPerPage facets per page, four
/// across: a PDF gets one page each, a PNG or SVG writes page k > 1 to STEM-pK.EXT. `pages` (optional)
/// receives the files written. An error text on failure.
inline constexpr int kPlotFacetsPerPage = 12;
std::optional<std::string> WriteReportPlot(const Report& report, const std::vector<TrialResult>& rows,
                                           const std::string& path, std::vector<std::string>* pages = nullptr);

}  // namespace kinhaptics::scenes
