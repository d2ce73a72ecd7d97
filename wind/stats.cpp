#include "wind/stats.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "wind/profile.hpp"

namespace windlog::wind {

std::vector<double> remove_trend(std::span<const double> x, Detrend detrend) {
  std::vector<double> out(x.begin(), x.end());
  const std::size_t n = x.size();
  if (n == 0) return out;
  double mean = 0;
  for (double v : x) mean += v;
  mean /= static_cast<double>(n);
  if (detrend == Detrend::kMean || n < 2) {
    for (double& v : out) v -= mean;
    return out;
  }
  // Least squares against the centred index t_i = i - (n-1)/2, so slope and mean decouple.
  const double centre = 0.5 * static_cast<double>(n - 1);
  double stt = 0, sty = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) - centre;
    stt += t * t;
    sty += t * (x[i] - mean);
  }
  const double slope = sty / stt;
  for (std::size_t i = 0; i < n; ++i)
    out[i] = x[i] - mean - slope * (static_cast<double>(i) - centre);
  return out;
}

WindowStats window_stats(std::span<const double> speed_ms, double height_m, double roughness_m,
                         Detrend detrend) {
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  WindowStats s;
  s.count = speed_ms.size();
  if (speed_ms.empty()) {
    s.mean_speed_ms = s.max_speed_ms = s.sigma_ms = s.ustar_ms = s.turbulence_intensity = kNaN;
    return s;
  }
  double sum = 0;
  for (double v : speed_ms) sum += v;
  s.mean_speed_ms = sum / static_cast<double>(s.count);
  s.max_speed_ms = *std::max_element(speed_ms.begin(), speed_ms.end());
  double ss = 0;
  for (double u : remove_trend(speed_ms, detrend)) ss += u * u;
  s.sigma_ms = std::sqrt(ss / static_cast<double>(s.count));
  s.ustar_ms = friction_velocity(s.mean_speed_ms, height_m, roughness_m);
  s.turbulence_intensity = s.mean_speed_ms > 0 ? s.sigma_ms / s.mean_speed_ms : kNaN;
  return s;
}

}  // namespace windlog::wind
