#pragma once
// The exact (dense) factorisation of a box's coherence at one frequency, for the few lowest
// frequencies where the 2-D circulant embedding would clip (wind/box_embedding.hpp): the
// Cholesky factor L of C_ij = exp(-k r_ij) over all N grid points, as Veers (1988) and TurbSim
// factor every frequency. O(N^3 / 3) per factor and N^2 doubles, so it is used only below a
// point limit (kMaxExactPoints) and only where the embedding is not exact. Internal to wind/.

#include <complex>
#include <cstddef>
#include <memory>
#include <span>

namespace windlog::wind::detail {

// 2048 points: a 32 MiB factor, about 3 GFLOP per factorisation.
inline constexpr std::size_t kMaxExactPoints = 2048;

class ExactCoherence {
 public:
  // Grid points (i1, i2) at (i1 d1, i2 d2), axis 1 fastest: N = n1 n2 <= kMaxExactPoints.
  ExactCoherence(std::size_t n1, std::size_t n2, double d1_m, double d2_m);
  ~ExactCoherence();
  ExactCoherence(const ExactCoherence&) = delete;
  ExactCoherence& operator=(const ExactCoherence&) = delete;

  std::size_t points() const { return n_; }
  // Factors C for decay k (per metre). False if C is not positive definite in double precision.
  bool factor(double decay_per_m);
  // out = scale * L z for the complex white noise z (N values, unit variance per part).
  void colour(std::span<const float> z_re_im, double scale,
              std::span<std::complex<float>> out) const;

 private:
  struct Impl;
  std::size_t n_ = 0;
  std::unique_ptr<Impl> impl_;
};

}  // namespace windlog::wind::detail
