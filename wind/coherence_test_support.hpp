#pragma once
// Test-only: the sample co-coherence of a line of series in a frequency band, and its spread
// over seeds, for the coherence tests of the field and the stream.
//
// Estimator: every point's series is cut into segments (Hann-windowed, unless the series is
// periodic like an IFFT block and the segment is all of it), transformed, and for the pairs (p, p +
// s) (wrapping on a periodic domain) summed over segments, pairs and the band's bins:
//   coh_hat = sum Re(X_p conj X_{p+s}) / sqrt(sum |X_p|^2 sum |X_{p+s}|^2).
// Its expectation is the band's PSD-weighted model coherence, sum S_k coh_k / sum S_k, up to a
// bias of order 1 / (independent terms), far below its spread here; the tests measure that
// spread over seeds and allow 4 standard errors of the seed mean.

#include <cmath>
#include <complex>
#include <cstddef>
#include <functional>
#include <vector>

#include "wind/fftw.hpp"

namespace windlog::wind::testing {

struct Band {
  double low_hz = 0, high_hz = 0;
};

// Octaves [first, 2 first), ... below last_hz.
inline std::vector<Band> octaves(double first_hz, double last_hz) {
  std::vector<Band> bands;
  for (double lo = first_hz; lo * 2.0 <= last_hz * (1 + 1e-12); lo *= 2.0)
    bands.push_back({lo, 2.0 * lo});
  return bands;
}

// Spectra of every point's segments: spectra[p][segment][k].
class LineSpectra {
 public:
  LineSpectra(const std::vector<std::vector<double>>& series, double dt_s, std::size_t segment,
              bool hann)
      : dt_s_(dt_s), segment_(segment) {
    const std::size_t bins = segment / 2 + 1;
    FftwBuffer<double> in(segment);
    FftwBuffer<std::complex<double>> out(bins);
    auto plan = FftwPlan<double>::r2c(segment, in.data(), out.data(), FFTW_ESTIMATE);
    spectra_.resize(series.size());
    for (std::size_t p = 0; p < series.size(); ++p) {
      for (std::size_t at = 0; at + segment <= series[p].size(); at += segment) {
        double mean = 0;
        for (std::size_t j = 0; j < segment; ++j) mean += series[p][at + j];
        mean /= static_cast<double>(segment);
        for (std::size_t j = 0; j < segment; ++j) {
          const double w = !hann ? 1.0
                                 : 0.5 - 0.5 * std::cos(2.0 * M_PI * static_cast<double>(j) /
                                                        static_cast<double>(segment));
          in[j] = w * (series[p][at + j] - mean);
        }
        plan.execute();
        spectra_[p].emplace_back(out.data(), out.data() + bins);
      }
    }
  }

  double bin_hz(std::size_t k) const {
    return static_cast<double>(k) / (static_cast<double>(segment_) * dt_s_);
  }

  // The co-coherence at a separation of `s` points over `band`.
  double coherence(std::size_t s, Band band, bool periodic) const {
    const std::size_t m = spectra_.size();
    double cross = 0, aa = 0, bb = 0;
    for (std::size_t p = 0; p < m; ++p) {
      if (!periodic && p + s >= m) break;
      const auto& a = spectra_[p];
      const auto& b = spectra_[(p + s) % m];
      for (std::size_t g = 0; g < a.size(); ++g) {
        for (std::size_t k = 1; k < a[g].size(); ++k) {
          const double n = bin_hz(k);
          if (n < band.low_hz || n >= band.high_hz) continue;
          cross += (a[g][k] * std::conj(b[g][k])).real();
          aa += std::norm(a[g][k]);
          bb += std::norm(b[g][k]);
        }
      }
    }
    return cross / std::sqrt(aa * bb);
  }

  // sum over points, segments and the band's bins of |X_k|^2 (unnormalised r2c).
  double power(Band band) const {
    double s = 0;
    for (const auto& point : spectra_)
      for (const auto& seg : point)
        for (std::size_t k = 1; k < seg.size(); ++k) {
          const double n = bin_hz(k);
          if (n >= band.low_hz && n < band.high_hz) s += std::norm(seg[k]);
        }
    return s;
  }

  // The model's PSD-weighted coherence over the same bins: weight(n) is the PSD, coh(n) the
  // model coherence at the separation.
  double expected(Band band, const std::function<double(double)>& weight,
                  const std::function<double(double)>& coh) const {
    double num = 0, den = 0;
    for (std::size_t k = 1; k <= segment_ / 2; ++k) {
      const double n = bin_hz(k);
      if (n < band.low_hz || n >= band.high_hz) continue;
      num += weight(n) * coh(n);
      den += weight(n);
    }
    return num / den;
  }

 private:
  double dt_s_;
  std::size_t segment_;
  std::vector<std::vector<std::vector<std::complex<double>>>> spectra_;
};

// Mean and standard error of the mean of per-seed values.
struct SeedSpread {
  std::vector<double> values;
  double mean() const {
    double s = 0;
    for (double v : values) s += v;
    return s / static_cast<double>(values.size());
  }
  double standard_error() const {
    const double m = mean();
    double s = 0;
    for (double v : values) s += (v - m) * (v - m);
    const auto n = static_cast<double>(values.size());
    return std::sqrt(s / (n - 1) / n);
  }
};

}  // namespace windlog::wind::testing
