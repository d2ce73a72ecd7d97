// The closed-form Jacobian of the Olesen fit (wind/fit_solver.hpp) against Ceres' automatic
// differentiation of the same residuals, at random points of the solver's variables.
#include "wind/fit_solver.hpp"

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <random>
#include <vector>

namespace windlog::wind::fit_detail {
namespace {

// Both are exact derivatives evaluated in double precision; they differ only by rounding.
constexpr double kJacobianRelTol = 1e-9;
constexpr double kResidualAbsTol = 1e-12;

SpectrumResidual make_spectrum(std::mt19937_64& rng, bool mapped) {
  SpectrumResidual s;
  s.tr.mapped = mapped;
  s.tr.log_fm = {-6.0, 1.5};
  std::normal_distribution<double> noise(0.0, 0.3);
  for (int j = 0; j < 28; ++j) {
    const double lf = -5.5 + 0.23 * j;
    s.log_f.push_back(lf);
    s.log10_G.push_back(-0.5 + 0.2 * lf + noise(rng));
    s.inv_sd.push_back(1.0 / (0.56 / std::sqrt(1.0 + j)));
  }
  return s;
}

template <int kParams>
void expect_matches_autodiff(bool mapped, bool with_integral, unsigned seed) {
  std::mt19937_64 rng(seed);
  const SpectrumResidual spectrum = make_spectrum(rng, mapped);
  const IntegralResidual integral{spectrum.tr, -5.5, 0.7, 0.6, 1.0 / 0.02};
  FitProblem<kParams> problem{&spectrum, with_integral ? &integral : nullptr, {-2.0, 0.3}};
  const FitFunction<kParams> closed(problem);
  const FitFunctionAutoDiff<kParams> autodiff(problem);
  const int rows = problem.NumResiduals();
  ASSERT_EQ(closed.NumResiduals(), rows);
  // Mapped variables are unconstrained; unmapped ones are theta and must stay in the model's
  // domain (alpha, gamma > 0).
  std::uniform_real_distribution<double> any(-3.0, 3.0), positive(0.3, 4.0);
  for (int trial = 0; trial < 50; ++trial) {
    std::vector<double> x(kParams);
    for (int k = 0; k < kParams; ++k) {
      const bool shape = k >= kParams - 2;
      x[k] = (!mapped && shape) ? positive(rng) : any(rng);
    }
    Eigen::VectorXd r1(rows), r2(rows), r0(rows);
    Eigen::MatrixXd j1(rows, kParams), j2(rows, kParams);
    ASSERT_TRUE(closed(x.data(), r0.data(), nullptr));  // fills the cache the next call reuses
    ASSERT_TRUE(closed(x.data(), r1.data(), j1.data()));
    ASSERT_TRUE(autodiff(x.data(), r2.data(), j2.data()));
    for (int i = 0; i < rows; ++i) {
      EXPECT_NEAR(r0[i], r2[i], kResidualAbsTol) << "trial " << trial << " row " << i;
      EXPECT_NEAR(r1[i], r2[i], kResidualAbsTol) << "trial " << trial << " row " << i;
      for (int k = 0; k < kParams; ++k)
        EXPECT_NEAR(j1(i, k), j2(i, k), kJacobianRelTol * (1.0 + std::abs(j2(i, k))))
            << "trial " << trial << " row " << i << " column " << k;
    }
  }
}

TEST(FitSolverJacobian, FreeModeMatchesAutoDiff) {
  expect_matches_autodiff<4>(true, false, 11);
}
TEST(FitSolverJacobian, PaperModeMatchesAutoDiff) {
  expect_matches_autodiff<2>(true, false, 12);
}
TEST(FitSolverJacobian, IntegralResidualMatchesAutoDiff) {
  expect_matches_autodiff<4>(true, true, 13);
  expect_matches_autodiff<2>(true, true, 14);
}
TEST(FitSolverJacobian, UnmappedThetaMatchesAutoDiff) {
  expect_matches_autodiff<4>(false, false, 15);
}

TEST(FitSolverJacobian, CacheIsNotReusedAtAnotherPoint) {
  std::mt19937_64 rng(16);
  const SpectrumResidual spectrum = make_spectrum(rng, true);
  FitProblem<4> problem{&spectrum, nullptr, {}};
  const FitFunction<4> closed(problem);
  const FitFunctionAutoDiff<4> autodiff(problem);
  const int rows = problem.NumResiduals();
  std::vector<double> a{0.1, 0.2, 0.3, 0.4}, b{-1.0, 0.5, 1.2, -0.7};
  Eigen::VectorXd r(rows), ref(rows);
  ASSERT_TRUE(closed(a.data(), r.data(), nullptr));
  ASSERT_TRUE(closed(b.data(), r.data(), nullptr));
  ASSERT_TRUE(autodiff(b.data(), ref.data(), nullptr));
  for (int i = 0; i < rows; ++i) EXPECT_NEAR(r[i], ref[i], kResidualAbsTol);
}

}  // namespace
}  // namespace windlog::wind::fit_detail
