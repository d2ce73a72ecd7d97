#pragma once
// Test-only helpers for the synthesis tests: octave-band power of a periodogram and of a model,
// so "the PSD is within X % of the target in every octave band" is one comparison per band.

#include <cmath>
#include <cstddef>
#include <functional>
#include <span>
#include <vector>

#include "wind/psd.hpp"

namespace windlog::wind::testing {

// Pearson correlation coefficient of two equally long series.
inline double correlation(std::span<const double> a, std::span<const double> b) {
  const double n = static_cast<double>(a.size());
  double ma = 0, mb = 0;
  for (std::size_t i = 0; i < a.size(); ++i) ma += a[i], mb += b[i];
  ma /= n;
  mb /= n;
  double sab = 0, saa = 0, sbb = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    sab += (a[i] - ma) * (b[i] - mb);
    saa += (a[i] - ma) * (a[i] - ma);
    sbb += (b[i] - mb) * (b[i] - mb);
  }
  return sab / std::sqrt(saa * sbb);
}

struct OctaveBand {
  double low_hz = 0, high_hz = 0;  // [low, high)
  double measured = 0;             // sum of psd * df over the band's bins
  double expected = 0;             // sum of target(n_k) * df over the same bins
  std::size_t bins = 0;
};

// Octaves [f0 2^j, f0 2^(j+1)) from f0 = first_hz up to last_hz, over the bins of `freq_hz`.
// `target` gives the expected PSD at a bin frequency.
inline std::vector<OctaveBand> octave_bands(std::span<const double> freq_hz,
                                            std::span<const double> psd, double df_hz,
                                            double first_hz, double last_hz,
                                            const std::function<double(double)>& target) {
  std::vector<OctaveBand> bands;
  for (double lo = first_hz; lo * 2.0 <= last_hz * (1 + 1e-12); lo *= 2.0) {
    OctaveBand b{lo, 2.0 * lo, 0, 0, 0};
    for (std::size_t k = 0; k < freq_hz.size(); ++k) {
      if (freq_hz[k] >= b.low_hz && freq_hz[k] < b.high_hz) {
        b.measured += psd[k] * df_hz;
        b.expected += target(freq_hz[k]) * df_hz;
        ++b.bins;
      }
    }
    if (b.bins > 0) bands.push_back(b);
  }
  return bands;
}

// Running mean of periodograms (same length and dt).
struct PsdAverage {
  std::vector<double> freq_hz, psd;
  double df_hz = 0;
  std::size_t count = 0;

  void add(const SpectrumEstimate& e) {
    if (count == 0) {
      freq_hz = e.freq_hz;
      psd.assign(e.psd.size(), 0.0);
      df_hz = e.df_hz;
    }
    for (std::size_t k = 0; k < psd.size(); ++k) psd[k] += e.psd[k];
    ++count;
  }
  std::vector<double> mean() const {
    std::vector<double> m(psd);
    for (double& x : m) x /= static_cast<double>(count);
    return m;
  }
};

}  // namespace windlog::wind::testing
