#include "wind/fit_data.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace windlog::wind {

double log_bias_dex(int m) {
  m = std::max(m, 1);
  double harmonic = 0;  // digamma(m) = -gamma_E + sum_{k<m} 1/k
  for (int k = 1; k < m; ++k) harmonic += 1.0 / k;
  const double digamma = -std::numbers::egamma + harmonic;
  return (digamma - std::log(static_cast<double>(m))) / std::numbers::ln10;
}

double log_sd_dex(int m) {
  m = std::max(m, 1);
  double s = 0;  // trigamma(m) = pi^2/6 - sum_{k<m} 1/k^2
  for (int k = 1; k < m; ++k) s += 1.0 / (static_cast<double>(k) * k);
  const double trigamma = std::numbers::pi * std::numbers::pi / 6.0 - s;
  return std::sqrt(trigamma) / std::numbers::ln10;
}

FitData make_fit_data(const NormalisedSpectrum& s, const BinnedSpectrum& b, bool correct_log_bias) {
  FitData d;
  for (std::size_t j = 0; j < s.f.size(); ++j) {
    const double g = s.nS_over_ustar2[j];
    if (!(g > 0) || !std::isfinite(g) || !(s.f[j] > 0)) continue;
    d.log_f.push_back(std::log(s.f[j]));
    d.log10_G.push_back(std::log10(g) - (correct_log_bias ? log_bias_dex(b.count[j]) : 0.0));
    d.sd_dex.push_back(log_sd_dex(b.count[j]));
    d.count.push_back(b.count[j]);
  }
  return d;
}

namespace {
// Weighted least-squares quadratic y = c0 + c1 x + c2 x^2 through points [lo, hi]; false when the
// normal equations are singular.
bool fit_quadratic(const FitData& d, std::size_t lo, std::size_t hi, double x0, double c[3]) {
  double s[5] = {0, 0, 0, 0, 0}, t[3] = {0, 0, 0};
  for (std::size_t i = lo; i <= hi; ++i) {
    const double x = d.log_f[i] - x0, w = 1.0 / (d.sd_dex[i] * d.sd_dex[i]);
    double xp = w;
    for (int k = 0; k < 5; ++k) {
      s[k] += xp;
      if (k < 3) t[k] += xp * d.log10_G[i];
      xp *= x;
    }
  }
  // Cramer's rule on the 3x3 normal equations [s0 s1 s2; s1 s2 s3; s2 s3 s4] c = t.
  auto det3 = [](double a, double b, double cc, double e, double f, double g, double h, double i,
                 double j) {
    return a * (f * j - g * i) - b * (e * j - g * h) + cc * (e * i - f * h);
  };
  const double det = det3(s[0], s[1], s[2], s[1], s[2], s[3], s[2], s[3], s[4]);
  if (!(std::abs(det) > 1e-300)) return false;
  c[0] = det3(t[0], s[1], s[2], t[1], s[2], s[3], t[2], s[3], s[4]) / det;
  c[1] = det3(s[0], t[0], s[2], s[1], t[1], s[3], s[2], t[2], s[4]) / det;
  c[2] = det3(s[0], s[1], t[0], s[1], s[2], t[1], s[2], s[3], t[2]) / det;
  return true;
}
}  // namespace

ObservedPeak observed_peak(const FitData& d) {
  const std::size_t n = d.log_f.size();
  std::size_t best = 0;
  double best_v = -std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < n; ++i) {
    double sum = 2 * d.log10_G[i], w = 2;
    if (i > 0) {
      sum += d.log10_G[i - 1];
      w += 1;
    }
    if (i + 1 < n) {
      sum += d.log10_G[i + 1];
      w += 1;
    }
    const double v = sum / w;
    if (v > best_v) {
      best_v = v;
      best = i;
    }
  }
  ObservedPeak peak{d.log_f[best], best_v};
  const std::size_t lo = best >= 2 ? best - 2 : 0, hi = std::min(n - 1, best + 2);
  if (hi < lo + 2) return peak;  // fewer than three points
  const double x0 = d.log_f[best];
  double c[3];
  if (!fit_quadratic(d, lo, hi, x0, c) || !(c[2] < 0)) return peak;
  const double xv = -c[1] / (2 * c[2]);
  if (xv < d.log_f[lo] - x0 || xv > d.log_f[hi] - x0) return peak;
  peak.log_f = x0 + xv;
  peak.log10_G = c[0] + c[1] * xv + c[2] * xv * xv;
  return peak;
}

}  // namespace windlog::wind
