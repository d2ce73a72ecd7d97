#include <algorithm>
#include <cmath>
#include <complex>
#include <vector>

#include "wind/box_detail.hpp"
#include "wind/lowband.hpp"

namespace windlog::wind::detail {

namespace {

// Points between indices i and h on an axis of n points; on a periodic axis the shorter way round,
// as the field's own coherence is.
double axis_distance(std::size_t i, std::size_t h, std::size_t n, bool periodic) {
  const std::size_t d = i > h ? i - h : h - i;
  return static_cast<double>(periodic ? std::min(d, n - d) : d);
}

}  // namespace

void impose_low_band(const BoxSpec& spec, const BoxLowBand& low, Box& box) {
  const std::size_t nt = spec.nt, half = nt / 2, n1 = spec.n1, n2 = spec.n2;
  const bool periodic2 = spec.plane == BoxPlane::kHorizontal;
  const bool periodic1 = periodic2 || spec.periodic_y;
  FftwBuffer<double> series(nt);
  FftwBuffer<std::complex<double>> coeff(half + 1);
  const auto plan = FftwPlan<double>::r2c(nt, series.data(), coeff.data(), FFTW_ESTIMATE);
  for (std::size_t t = 0; t < nt; ++t) series[t] = t < low.series.size() ? low.series[t] : 0.0;
  plan.execute();
  const double df = 1.0 / (static_cast<double>(nt) * spec.dt_s);
  auto spectrum = [&](std::size_t i1, std::size_t i2) {
    return reinterpret_cast<std::complex<float>*>(box.series(0, i1, i2));
  };
  for (std::size_t k = 1; k <= half; ++k) {
    const double n_hz = df * static_cast<double>(k);
    const double w_high = crossover_high_weight(n_hz, low.cutoff_hz, Crossover::kCosineHalfOctave);
    if (w_high >= 1.0) continue;
    const std::complex<double> measured = coeff[k] / static_cast<double>(nt);
    const std::complex<double> hub = spectrum(low.index1, low.index2)[k];
    const std::complex<double> change = measured - (1.0 - w_high) * hub;
    for (std::size_t i2 = 0; i2 < n2; ++i2)
      for (std::size_t i1 = 0; i1 < n1; ++i1) {
        const double dy = spec.d1_m * axis_distance(i1, low.index1, n1, periodic1);
        const double dz = spec.d2_m * axis_distance(i2, low.index2, n2, periodic2);
        const double coh = coherence(spec.coherence[0], 0, std::sqrt(dy * dy + dz * dz), n_hz,
                                     spec.hub_speed_ms, spec.hub_height_m);
        if (coh == 0.0) continue;
        std::complex<float>& x = spectrum(i1, i2)[k];
        x += std::complex<float>(coh * change);
      }
  }
}

}  // namespace windlog::wind::detail
