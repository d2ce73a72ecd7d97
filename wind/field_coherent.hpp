#pragma once
// The coherent path of FieldGenerator (wind/field.hpp): one 2-D spectral synthesis per component
// by circulant embedding (wind/coherence.hpp). Internal to wind/; docs/synthesis.md describes it.
//
// For time bins k = 1 .. N/2 and torus points q = 0 .. P-1: complex normals Z[k][q] (draws
// 2 (k-1) P + 2q and +1 of FloatNormalGenerator::for_stream(seed, kCoherentStreamBase + c)),
// times t[k][q] = a_k sqrt(lambda_k(q) / P) (a_k the bin amplitude of wind/synthesis.hpp), a
// backward lateral FFT of length P per bin, the first M points transposed into per-point
// spectra (the Nyquist bin's imaginary part dropped), then one c2r of N per point. Cost:
// N P normals, N/2 complex FFTs of P and M real FFTs of N per component.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>

#include "wind/coherence.hpp"
#include "wind/models.hpp"

namespace windlog::wind::detail {

inline constexpr std::uint64_t kCoherentStreamBase = std::uint64_t{1} << 40;

class CoherentFieldPath {
 public:
  // points M >= 2, samples N even >= 2; plans with FFTW_MEASURE when `measure`, else ESTIMATE.
  CoherentFieldPath(std::size_t points, std::size_t samples, LateralDomain domain, bool measure);
  ~CoherentFieldPath();
  CoherentFieldPath(const CoherentFieldPath&) = delete;
  CoherentFieldPath& operator=(const CoherentFieldPath&) = delete;

  bool ok() const;  // every plan and buffer was made
  std::size_t torus_points() const;
  LateralDomain domain() const;

  // The scale table of one component for bin amplitudes `amp` (N/2 + 1 entries); recomputed
  // only when an input changed. Adds its clipping to `stats` when it recomputes.
  void prepare(int component, std::span<const double> amp, const CoherenceModel& model,
               double spacing_m, double dt_s, double mean_speed_ms, double height_m);
  const EmbeddingStats& stats(int component) const;

  // Component c's M series, point-major rows of N floats, plus `dc` in every sample.
  void synthesize(int component, std::uint64_t seed, float dc, float* out);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace windlog::wind::detail
