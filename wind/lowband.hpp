#pragma once
// Step 3 of the paper (Section 3.2): below a cut-off frequency every field point shares the
// MEASURED series' low band; above it each point carries independent model turbulence.
//
// The split is power-complementary so the combined spectrum has no notch or bump at the cut-off:
// with theta(n) rising from 0 to pi/2 over one half-octave centred (in log n) on the cut-off fc,
//   low weight  w_L(n) = cos(theta(n))   (amplitude on the measured spectrum)
//   high weight w_H(n) = sin(theta(n))   (amplitude on the model spectrum)
//   theta(n) = pi/2 * clamp(2 log2(n / fc) + 1/2, 0, 1),
// so w_L^2 + w_H^2 = 1 at every n, w_L = 1 below fc 2^-1/4 and w_H = 1 above fc 2^1/4.
//
// For the live daemon, a causal low-pass is needed instead (no future samples): CausalLowPass is
// a 2nd-order Butterworth, and crossover_high_weight(..., Crossover::kButterworth2) is its power
// complement |w_H|^2 = (n/fc)^4 / (1 + (n/fc)^4) for the stream generator's high band.

#include <cstddef>
#include <span>
#include <vector>

#include "common/expected.hpp"
#include "wind/synthesis_error.hpp"

namespace windlog::wind {

enum class Crossover {
  kCosineHalfOctave,  // zero-phase FFT split (offline field, windlog synth)
  kButterworth2,      // complement of CausalLowPass (live stream)
};

// Amplitude weights; 0 <= w <= 1 and low^2 + high^2 = 1. cutoff_hz <= 0 means no split:
// low = 0, high = 1 at every n.
double crossover_low_weight(double n_hz, double cutoff_hz, Crossover kind);
double crossover_high_weight(double n_hz, double cutoff_hz, Crossover kind);

// The measured series' low band, resampled onto a field's time grid:
//  1. remove the mean of `measured` (step measured_dt_s), rFFT it, weight bin k by
//     crossover_low_weight(n_k, cutoff_hz, kCosineHalfOctave), inverse FFT: a zero-phase
//     low-passed series L, periodic over the measured duration T = N_m measured_dt_s;
//  2. evaluate L at t_k = k out_dt_s, k < out_samples, by linear interpolation, wrapping at T
//     (L is periodic, so the wrap is seamless). Linear interpolation of a band-limited series
//     sampled >= 4x above its cut-off is accurate to < 1 % of its amplitude.
// Returns zero-mean fluctuations (m/s). Fails on fewer than 4 measured samples, non-positive
// steps, or a cut-off outside (0, Nyquist of the measured series).
Expected<std::vector<double>, SynthesisError> measured_low_band(std::span<const double> measured,
                                                                double measured_dt_s,
                                                                double cutoff_hz,
                                                                std::size_t out_samples,
                                                                double out_dt_s);

// Causal 2nd-order Butterworth low-pass (bilinear transform, pre-warped at the cut-off) for the
// live 1 Hz series. Latency: its group delay at DC is sqrt(2) / (2 pi fc) seconds (about 2.25 s
// at fc = 0.1 Hz); docs/synthesis.md tabulates it. Initialised on the first sample (no start-up
// transient for a series that starts away from zero).
class CausalLowPass {
 public:
  // Requires 0 < cutoff_hz < 0.5 / dt_s.
  static Expected<CausalLowPass, SynthesisError> create(double cutoff_hz, double dt_s);

  double step(double x);  // one sample in, the filtered sample out
  void reset();
  double group_delay_s() const;  // at DC

 private:
  CausalLowPass() = default;
  double b0_ = 0, b1_ = 0, b2_ = 0, a1_ = 0, a2_ = 0;
  double x1_ = 0, x2_ = 0, y1_ = 0, y2_ = 0;
  double cutoff_hz_ = 0;
  bool primed_ = false;
};

}  // namespace windlog::wind
