#pragma once
/// `kinhaptics report`: statistics of a results log (paper section 4.4). A table per study case and device
/// (with and without force feedback): n, mean, median and spread of the times of the reached trials, and
/// the smallest / largest index along their trajectories; then mouse against stylus per case: the ratio of
/// the median times and a rank test when there are enough trials (Wilcoxon signed-rank on per-participant
/// medians when kMinPairs participants did both, else Mann-Whitney U; both with the normal approximation,
/// tie correction and continuity correction; p two-sided).

#include <optional>
#include <string>
#include <vector>

#include "kinhaptics/scenes/results.h"

namespace kinhaptics::scenes {

/// Fewest trials per device for the Mann-Whitney test, and fewest paired participants for Wilcoxon [-].
inline constexpr int kMinTrialsPerDevice = 5;
inline constexpr int kMinPairs = 6;

/// One row of the table: one scene, mechanism, case, device and force-feedback setting. Scenes are told
/// apart by file name (a path's last component), however the path was spelled.
struct ReportGroup {
  std::string scene, mechanism, case_name, device;
  bool force_feedback = true;
  int trials = 0;          ///< all trials
  int n = 0;               ///< reached trials (the times below are theirs)
  double mean = 0;         ///< mean time [s]
  double median = 0;       ///< median time [s]
  double stddev = 0;       ///< sample standard deviation of the times [s] (0 for n < 2)
  double min = 0, max = 0; ///< fastest and slowest time [s]
  double index_min = 0;    ///< smallest index_min over the reached trials [-]
  double index_max = 0;    ///< largest index_max over the reached trials [-]
};

/// Result of a two-sided rank test.
struct RankTest {
  std::string name;     ///< "mann-whitney" or "wilcoxon"
  double statistic = 0; ///< U of the mouse sample, or W+ of (mouse - stylus)
  double z = 0;         ///< normal approximation
  double p = 1;         ///< two-sided p-value
  int n1 = 0, n2 = 0;   ///< sample sizes (Wilcoxon: pairs with a non-zero difference, and 0)
};

/// Mouse against stylus for one case (reached trials, every force-feedback setting of the device).
struct DeviceComparison {
  std::string scene, mechanism, case_name;
  int n_mouse = 0, n_stylus = 0;
  double median_mouse = 0, median_stylus = 0;  ///< [s]
  double ratio = 0;                            ///< median_mouse / median_stylus [-]
  std::optional<RankTest> test;                ///< nullopt when there are too few trials
  std::string note;                            ///< why there is no test, if there is none
};

struct Report {
  std::vector<ReportGroup> groups;             ///< sorted by scene, mechanism, case, device, feedback
  std::vector<DeviceComparison> comparisons;   ///< cases that have both mouse and stylus trials
};

/// Groups and compares the rows.
Report ComputeReport(const std::vector<TrialResult>& rows);
/// The report as text tables.
std::string FormatReport(const Report& report);
/// Median of values (the mean of the two middle ones for an even count); 0 for none.
double Median(std::vector<double> values);
/// Mann-Whitney U test of a against b (U of a), normal approximation; nullopt when a or b is empty.
std::optional<RankTest> MannWhitney(const std::vector<double>& a, const std::vector<double>& b);
/// Wilcoxon signed-rank test of the paired differences d (zeros dropped); nullopt when none is non-zero.
std::optional<RankTest> WilcoxonSignedRank(const std::vector<double>& d);
/// Draws the reached trials' times per case and device as dots with a median bar, one column per
/// (case, device, feedback), to a PNG; an error text on failure.
std::optional<std::string> WriteReportPlot(const std::vector<TrialResult>& rows, const std::string& path);

}  // namespace kinhaptics::scenes
