#pragma once
// Window statistics of a longitudinal speed record (paper Section 2.2, Table 1): the mean U, the
// maximum U-hat, sigma_u of the fluctuation (Eq. 4), the friction velocity u* from the log law
// (Eq. 2) and the turbulence intensity I_u = sigma_u / U (Eq. 5). Pure functions.

#include <cstddef>
#include <span>
#include <vector>

namespace windlog::wind {

// How the slowly varying part is removed before sigma_u and the spectrum are computed.
enum class Detrend {
  kMean,    // u = speed - mean (the paper's definition)
  kLinear,  // u = speed - least-squares straight line over the window index
};

struct WindowStats {
  std::size_t count = 0;            // samples in the window
  double mean_speed_ms = 0;         // U
  double max_speed_ms = 0;          // U-hat
  double sigma_ms = 0;              // sigma_u of the detrended series, population form (1/N)
  double ustar_ms = 0;              // u* = k U / ln(z / z0) (Eq. 2)
  double turbulence_intensity = 0;  // I_u = sigma_u / U
};

// Statistics of one window. sigma uses 1/N (Eq. 4 is a time average), so sigma^2 equals the
// Parseval sum of the periodogram (wind/psd.hpp) of the same detrended series. Requires
// height_m > roughness_m > 0. An empty window gives count 0 and NaN for every other field;
// U <= 0 gives a NaN I_u (u* then follows Eq. 2 as written, so it is <= 0).
WindowStats window_stats(std::span<const double> speed_ms, double height_m, double roughness_m,
                         Detrend detrend = Detrend::kMean);

// x with its mean (kMean) or its least-squares line against the sample index (kLinear) removed.
// The result always has zero mean; an empty input gives an empty output.
std::vector<double> remove_trend(std::span<const double> x, Detrend detrend);

}  // namespace windlog::wind
