// The report's statistics: median and quantiles, and the two rank tests, exact for small untied samples
// (permutation distributions as generating polynomials), normal with tie and continuity correction otherwise.
#include <algorithm>
#include <cmath>
#include <numeric>
#include <vector>

#include "kinhaptics/evaluation/report.h"

namespace kinhaptics::evaluation {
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

double TwoSidedNormalP(double z) { return std::erfc(std::abs(z) / std::sqrt(2.0)); }

// z with a continuity correction of 0.5 toward the mean.
double ContinuityZ(double stat, double mu, double sigma) {
  if (!(sigma > 0)) return 0.0;
  const double diff = stat - mu;
  const double corrected = diff > 0.5 ? diff - 0.5 : (diff < -0.5 ? diff + 0.5 : 0.0);
  return corrected / sigma;
}

// Two-sided p from a discrete null distribution given as counts c[s] of an integer statistic s:
// 2 min(P(S <= s), P(S >= s)), at most 1.
double TwoSidedExactP(const std::vector<double>& counts, int s) {
  double total = 0, le = 0, ge = 0;
  for (std::size_t k = 0; k < counts.size(); ++k) {
    total += counts[k];
    if (static_cast<int>(k) <= s) le += counts[k];
    if (static_cast<int>(k) >= s) ge += counts[k];
  }
  return std::min(1.0, 2.0 * std::min(le, ge) / total);
}

// Counts of U = 0 .. m k for samples of m and k untied values: the coefficients of the Gaussian binomial
// [m + k choose m]_q = prod_{i=1..m} (1 - q^(k+i)) / (1 - q^i).
std::vector<double> MannWhitneyCounts(int m, int k) {
  std::vector<double> c(static_cast<std::size_t>(m) * k + 1, 0.0);
  c[0] = 1.0;
  int degree = 0;
  for (int i = 1; i <= m; ++i) {
    // times (1 - q^(k+i)): from the top down
    const int shift = k + i;
    for (int d = degree + shift; d >= shift; --d) {
      if (d < static_cast<int>(c.size())) c[static_cast<std::size_t>(d)] -= c[static_cast<std::size_t>(d - shift)];
    }
    degree += k;  // the quotient below has degree k more than before
    // divided by (1 - q^i): c[d] += c[d - i], from the bottom up (exact: the product is a polynomial)
    for (int d = i; d <= degree && d < static_cast<int>(c.size()); ++d) {
      c[static_cast<std::size_t>(d)] += c[static_cast<std::size_t>(d - i)];
    }
    // The product's top i coefficients are gone after the division.
    for (int d = degree + 1; d <= degree + i && d < static_cast<int>(c.size()); ++d) c[static_cast<std::size_t>(d)] = 0;
  }
  return c;
}

// Counts of W+ = 0 .. n(n+1)/2 over the 2^n sign patterns of ranks 1..n: prod_{i=1..n} (1 + q^i).
std::vector<double> SignedRankCounts(int n) {
  std::vector<double> c(static_cast<std::size_t>(n) * (n + 1) / 2 + 1, 0.0);
  c[0] = 1.0;
  int degree = 0;
  for (int i = 1; i <= n; ++i) {
    degree += i;
    for (int d = degree; d >= i; --d) c[static_cast<std::size_t>(d)] += c[static_cast<std::size_t>(d - i)];
  }
  return c;
}

}  // namespace

double Median(std::vector<double> values) {
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  const std::size_t n = values.size();
  return n % 2 == 1 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

double Quantile(std::vector<double> values, double q) {
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  const double pos = (static_cast<double>(values.size()) - 1.0) * std::clamp(q, 0.0, 1.0);
  const std::size_t lo = static_cast<std::size_t>(std::floor(pos));
  const std::size_t hi = std::min(lo + 1, values.size() - 1);
  const double f = pos - static_cast<double>(lo);
  return values[lo] + f * (values[hi] - values[lo]);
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
  if (ties == 0 && std::min(t.n1, t.n2) <= kExactMannWhitneyMaxN) {
    t.method = "exact";
    // The distribution of U is symmetric in the samples' roles: counts for (min, max) sizes serve U of a.
    const auto counts = MannWhitneyCounts(std::min(t.n1, t.n2), std::max(t.n1, t.n2));
    t.p = TwoSidedExactP(counts, static_cast<int>(std::lround(t.statistic)));
  } else {
    t.method = "normal";
    t.p = TwoSidedNormalP(t.z);
  }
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
  const bool had_zeros = nz.size() != d.size();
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
  if (ties == 0 && !had_zeros && t.n1 <= kExactWilcoxonMaxN) {
    t.method = "exact";
    t.p = TwoSidedExactP(SignedRankCounts(t.n1), static_cast<int>(std::lround(w_plus)));
  } else {
    t.method = "normal";
    t.p = TwoSidedNormalP(t.z);
  }
  return t;
}

}  // namespace kinhaptics::evaluation
