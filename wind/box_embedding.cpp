#include "wind/box_embedding.hpp"

#include <cmath>

#include "wind/coherence.hpp"

namespace windlog::wind::detail {
namespace {

double multiplicity(std::size_t q, std::size_t p) {
  return q == 0 || 2 * q == p ? 1.0 : 2.0;
}

}  // namespace

std::size_t BoxEmbedding::torus_size(std::size_t n, bool periodic) {
  if (n <= 1) return 1;
  if (periodic) return n;
  return smooth_size_at_least(2 * (n - 1), true);
}

BoxEmbedding::BoxEmbedding(std::size_t n1, std::size_t n2, double d1_m, double d2_m, bool periodic1,
                           bool periodic2)
    : p1_(torus_size(n1, periodic1)), p2_(torus_size(n2, periodic2)) {
  const std::size_t q1 = quarter1(), q2 = quarter2();
  distance_.resize(q1 * q2);
  weight_.resize(q1 * q2);
  for (std::size_t l = 0; l < q2; ++l)
    for (std::size_t j = 0; j < q1; ++j) {
      const double y = d1_m * static_cast<double>(j), z = d2_m * static_cast<double>(l);
      distance_[l * q1 + j] = std::sqrt(y * y + z * z);
      weight_[l * q1 + j] = multiplicity(j, p1_) * multiplicity(l, p2_);
    }
  if (q1 * q2 == 1) {
    single_ = true;
    return;
  }
  row_ = FftwBuffer<double>(q1 * q2);
  if (row_.data() == nullptr) return;
  plan_ = FftwPlan<double>::redft00_2d(q1, q2, row_.data(), row_.data(), FFTW_ESTIMATE);
}

double BoxEmbedding::eigenvalues(double decay_per_m, std::span<double> quarter) {
  const std::size_t n = distance_.size();
  if (single_) {
    quarter[0] = 1.0;
    return 0.0;
  }
  for (std::size_t i = 0; i < n; ++i) row_[i] = std::exp(-decay_per_m * distance_[i]);
  plan_.execute();
  double negative = 0.0, total = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double lambda = row_[i];
    total += weight_[i] * lambda;
    if (lambda < 0.0) {
      negative -= weight_[i] * lambda;
      quarter[i] = 0.0;
    } else {
      quarter[i] = lambda;
    }
  }
  return total > 0.0 ? negative / total : 0.0;
}

}  // namespace windlog::wind::detail
