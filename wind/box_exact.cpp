#include "wind/box_exact.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <vector>

namespace windlog::wind::detail {

struct ExactCoherence::Impl {
  std::vector<double> y, z;
  Eigen::MatrixXd c;
  Eigen::LLT<Eigen::MatrixXd> llt;
  mutable Eigen::VectorXd re, im;
};

ExactCoherence::ExactCoherence(std::size_t n1, std::size_t n2, double d1_m, double d2_m)
    : n_(n1 * n2), impl_(std::make_unique<Impl>()) {
  impl_->y.resize(n_);
  impl_->z.resize(n_);
  for (std::size_t i2 = 0; i2 < n2; ++i2)
    for (std::size_t i1 = 0; i1 < n1; ++i1) {
      impl_->y[i2 * n1 + i1] = d1_m * static_cast<double>(i1);
      impl_->z[i2 * n1 + i1] = d2_m * static_cast<double>(i2);
    }
  impl_->re.resize(static_cast<Eigen::Index>(n_));
  impl_->im.resize(static_cast<Eigen::Index>(n_));
}

ExactCoherence::~ExactCoherence() = default;

bool ExactCoherence::factor(double decay_per_m) {
  Impl& s = *impl_;
  const auto n = static_cast<Eigen::Index>(n_);
  s.c.resize(n, n);
  for (Eigen::Index j = 0; j < n; ++j)
    for (Eigen::Index i = j; i < n; ++i) {
      const double dy = s.y[static_cast<std::size_t>(i)] - s.y[static_cast<std::size_t>(j)];
      const double dz = s.z[static_cast<std::size_t>(i)] - s.z[static_cast<std::size_t>(j)];
      s.c(i, j) = std::exp(-decay_per_m * std::sqrt(dy * dy + dz * dz));
    }
  s.llt.compute(s.c);  // reads the lower triangle only
  return s.llt.info() == Eigen::Success;
}

void ExactCoherence::colour(std::span<const float> z_re_im, double scale,
                            std::span<std::complex<float>> out) const {
  Impl& s = *impl_;
  for (std::size_t i = 0; i < n_; ++i) {
    s.re[static_cast<Eigen::Index>(i)] = static_cast<double>(z_re_im[2 * i]);
    s.im[static_cast<Eigen::Index>(i)] = static_cast<double>(z_re_im[2 * i + 1]);
  }
  const auto l = s.llt.matrixL();
  s.re = l * s.re;
  s.im = l * s.im;
  for (std::size_t i = 0; i < n_; ++i)
    out[i] = {static_cast<float>(scale * s.re[static_cast<Eigen::Index>(i)]),
              static_cast<float>(scale * s.im[static_cast<Eigen::Index>(i)])};
}

}  // namespace windlog::wind::detail
