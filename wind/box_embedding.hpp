#pragma once
// The 2-D circulant embedding of an isotropic exponential coherence coh(r) = exp(-k r) on a
// regular n1 x n2 grid (spacings d1, d2), for wind/box.hpp. Internal to wind/.
//
// The covariance between grid points depends only on (|i1 - j1| d1, |i2 - j2| d2), so it is
// block-Toeplitz. On a torus of P1 x P2 points with circular distances min(j, P - j) d, the
// block-circulant whose first row is coh(r_jl) has eigenvalues
//   lambda(q1, q2) = sum_j sum_l coh(r_jl) e^{-2 pi i (q1 j / P1 + q2 l / P2)},
// which are real and even in both q (the row is even in both j and l), so they come from the
// 2-D DCT-I of the (P1/2 + 1) x (P2/2 + 1) quarter of the row, and a field made by one inverse
// 2-D FFT of sqrt(lambda / (P1 P2)) times complex white noise has exactly the covariance coh on
// the grid when every lambda >= 0. An open axis uses the smallest even 2-3-5-smooth
// P >= 2 (n - 1); a periodic axis uses P = n (even, or 1). Unlike the 1-D exponential row, the
// 2-D one has negative eigenvalues when its range 1/k is not small beside the grid (they are
// set to 0 and their mass returned, so the caller can switch to the exact factorisation).

#include <cstddef>
#include <span>
#include <vector>

#include "wind/fftw.hpp"

namespace windlog::wind::detail {

class BoxEmbedding {
 public:
  BoxEmbedding(std::size_t n1, std::size_t n2, double d1_m, double d2_m, bool periodic1,
               bool periodic2);

  bool ok() const { return single_ || static_cast<bool>(plan_); }
  std::size_t torus1() const { return p1_; }
  std::size_t torus2() const { return p2_; }
  std::size_t quarter1() const { return p1_ / 2 + 1; }
  std::size_t quarter2() const { return p2_ / 2 + 1; }

  // The eigenvalues over the quarter, q1 fastest (quarter1() x quarter2() values), for the decay
  // k >= 0 (per metre); negative ones set to 0. Returns the negative mass over the total,
  // sum |lambda < 0| / sum lambda over the whole torus (0 when none was negative).
  double eigenvalues(double decay_per_m, std::span<double> quarter);

  // The torus size an axis of n points gets (the rule above).
  static std::size_t torus_size(std::size_t n, bool periodic);

 private:
  std::size_t p1_ = 1, p2_ = 1;
  bool single_ = false;           // a 1 x 1 torus: lambda = 1
  std::vector<double> distance_;  // r over the quarter
  std::vector<double> weight_;    // each quarter entry's multiplicity on the torus
  FftwBuffer<double> row_;
  FftwPlan<double> plan_;  // DCT-I in place on row_
};

}  // namespace windlog::wind::detail
