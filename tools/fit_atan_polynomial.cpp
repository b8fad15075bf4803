// Derives the coefficients of P in mechanisms/fast_atan2.h: atan(u) = u + u^3 P(u^2) for |u| <= tan(pi/8).
// P interpolates g(z) = (atan(sqrt z) - sqrt z) / z^(3/2) at n Chebyshev nodes of [0, tan^2(pi/8)], computed in
// long double (64-bit mantissa) and converted to monomial coefficients, then rounded to double. Prints the
// coefficients and the worst error of the double Horner evaluation against atanl over 2e6 points.
//
//   g++ -O2 -std=c++20 -o /tmp/fit_atan tools/fit_atan_polynomial.cpp && /tmp/fit_atan 11
//
// n = 11 gives 0.68 ulp (n = 10: 1.5 ulp; n = 12: no better than 11).
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numbers>
#include <vector>

using Real = long double;

static Real G(Real z) {
  if (z < 1e-6L) return -1.0L / 3 + z / 5 - z * z / 7 + z * z * z / 9;  // series, avoids cancellation
  const Real u = sqrtl(z);
  return (atanl(u) - u) / (z * u);
}

int main(int argc, char** argv) {
  const int n = argc > 1 ? std::atoi(argv[1]) : 11;
  if (n < 2 || n > 30) {
    std::fprintf(stderr, "fit_atan_polynomial: n must be in [2, 30], got %s\n", argv[1]);
    return 2;
  }
  const Real pi = std::numbers::pi_v<Real>;
  const Real t = tanl(pi / 8), zmax = t * t;
  std::vector<Real> zs(n), c(n);
  for (int k = 0; k < n; ++k) {
    zs[k] = zmax * (cosl(pi * (k + 0.5L) / n) + 1) / 2;
    c[k] = G(zs[k]);
  }
  for (int j = 1; j < n; ++j)  // Newton divided differences
    for (int i = n - 1; i >= j; --i) c[i] = (c[i] - c[i - 1]) / (zs[i] - zs[i - j]);
  std::vector<Real> mono(n, 0.0L);  // Newton form -> monomials, innermost first
  for (int i = n - 1; i >= 0; --i) {
    std::vector<Real> next(n, 0.0L);
    for (int k = 0; k + 1 < n; ++k) {
      next[k + 1] += mono[k];
      next[k] -= mono[k] * zs[i];
    }
    next[0] += c[i];
    mono = next;
  }
  std::vector<double> coef(mono.begin(), mono.end());
  for (int k = 0; k < n; ++k) std::printf("c%d = %.17g\n", k, coef[k]);
  double worst_ulp = 0.0;
  for (int i = 1; i <= 2000000; ++i) {
    const double u = static_cast<double>(t * i / 2000000), z = u * u;
    double p = coef[n - 1];
    for (int k = n - 2; k >= 0; --k) p = p * z + coef[k];
    const double r = u + u * z * p;
    const Real ref = atanl(static_cast<Real>(u));
    const double ulp = std::nextafter(static_cast<double>(ref), 10.0) - static_cast<double>(ref);
    worst_ulp = std::fmax(worst_ulp, static_cast<double>(fabsl(r - ref)) / ulp);
  }
  std::printf("n = %d: worst error %.3f ulp on [0, tan(pi/8)]\n", n, worst_ulp);
  return 0;
}
