#pragma once
// Test-only: the boxes (wind/box.hpp) the box tests generate, and the Fourier coefficients of
// their series, for the per-point spectra, the coherence and the low band of box_*_test.cpp.

#include <gtest/gtest.h>

#include <complex>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "wind/box.hpp"
#include "wind/box_spectra.hpp"
#include "wind/fftw.hpp"

namespace windlog::wind::testing {

inline constexpr double kBoxHubHeightM = 90.0;
inline constexpr double kBoxHubSpeedMs = 15.0;

// A vertical n1 x n2 box of IEC class B Kaimal spectra at U_hub 15 m/s and z_hub 90 m, the hub at
// the middle row, every component with the coherence `kind` (default decays).
inline BoxSpec iec_box_spec(std::size_t n1, std::size_t n2, double d1_m, double d2_m,
                            std::size_t nt, double dt_s, CoherenceKind kind) {
  BoxSpec s;
  s.n1 = n1;
  s.n2 = n2;
  s.d1_m = d1_m;
  s.d2_m = d2_m;
  s.nt = nt;
  s.dt_s = dt_s;
  s.hub_height_m = kBoxHubHeightM;
  s.hub_speed_ms = kBoxHubSpeedMs;
  s.z_bottom_m = kBoxHubHeightM - d2_m * static_cast<double>(n2 - 1) / 2.0;
  set_iec_kaimal_spectra(iec_kaimal(IecClass::kB, kBoxHubSpeedMs, kBoxHubHeightM), s);
  for (auto& c : s.coherence) c.kind = kind;
  return s;
}

inline Box make_box(const BoxSpec& spec, std::uint64_t seed) {
  auto box = generate_box(spec, seed);
  EXPECT_TRUE(box) << box.error().message;
  return box ? std::move(*box) : Box{};
}

// The Fourier coefficients of every point's series of one component in the generator's
// convention, x_t = sum_k X_k e^{2 pi i k t / nt} over k = -nt/2 .. nt/2 (X_k = r2c(x)_k / nt),
// so that E|X_k|^2 = S(n_k) df / 2 below Nyquist: the periodogram is 2 |X_k|^2 / df.
class BoxSpectra {
 public:
  BoxSpectra(const Box& box, int component)
      : n1_(box.n1), bins_(box.nt / 2 + 1), df_(1.0 / (static_cast<double>(box.nt) * box.dt_s)) {
    FftwBuffer<double> in(box.nt);
    FftwBuffer<std::complex<double>> out(bins_);
    const auto plan = FftwPlan<double>::r2c(box.nt, in.data(), out.data(), FFTW_ESTIMATE);
    x_.resize(box.n1 * box.n2 * bins_);
    for (std::size_t i2 = 0; i2 < box.n2; ++i2)
      for (std::size_t i1 = 0; i1 < box.n1; ++i1) {
        const float* s = box.series(component, i1, i2);
        for (std::size_t t = 0; t < box.nt; ++t) in[t] = static_cast<double>(s[t]);
        plan.execute();
        std::complex<double>* dst = x_.data() + (i2 * n1_ + i1) * bins_;
        for (std::size_t k = 0; k < bins_; ++k) dst[k] = out[k] / static_cast<double>(box.nt);
      }
  }

  std::size_t bins() const { return bins_; }  // nt/2 + 1, k = 0 .. nt/2
  double df_hz() const { return df_; }
  double bin_hz(std::size_t k) const { return df_ * static_cast<double>(k); }
  const std::complex<double>* at(std::size_t i1, std::size_t i2) const {
    return x_.data() + (i2 * n1_ + i1) * bins_;
  }

 private:
  std::size_t n1_, bins_;
  double df_;
  std::vector<std::complex<double>> x_;
};

}  // namespace windlog::wind::testing
