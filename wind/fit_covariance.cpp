#include "wind/fit_covariance.hpp"

#include <ceres/ceres.h>

#include <Eigen/Dense>

#include <limits>
#include <utility>
#include <vector>

namespace windlog::wind::fit_detail {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// Ceres' Covariance gives up below 1e-14; stay clear of that edge.
constexpr double kMinReciprocalCondition = 1e-12;

// Whether J^T J at the solution is safely invertible. Ceres' Covariance would refuse a rank-
// deficient problem too, but it logs an error through glog when it does; checking first, with a
// stricter threshold, keeps a data-driven outcome (e.g. a peak outside the band, where f_m and
// G_m trade off) out of the log. The NaN standard errors then say "not identifiable".
bool well_conditioned(ceres::Problem& problem, const std::vector<double*>& blocks) {
  ceres::Problem::EvaluateOptions eo;
  eo.parameter_blocks = blocks;
  ceres::CRSMatrix jac;
  if (!problem.Evaluate(eo, nullptr, nullptr, nullptr, &jac)) return false;
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(jac.num_rows, jac.num_cols);
  for (int r = 0; r < jac.num_rows; ++r)
    for (int i = jac.rows[r]; i < jac.rows[r + 1]; ++i) J(r, jac.cols[i]) = jac.values[i];
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(J.transpose() * J);
  const auto& ev = eig.eigenvalues();  // ascending
  if (eig.info() != Eigen::Success || !(ev.maxCoeff() > 0)) return false;
  return ev.minCoeff() / ev.maxCoeff() > kMinReciprocalCondition;
}

// Standard errors of (A, B, alpha, beta, gamma) from the 4x4 covariance of theta, by the delta
// method: Jets carry the derivatives through fit_model::to_olesen.
OlesenParams propagate(const std::array<double, 4>& theta, const double cov[4][4]) {
  using J = ceres::Jet<double, 4>;
  const auto o =
      fit_model::to_olesen(J(theta[0], 0), J(theta[1], 1), J(theta[2], 2), J(theta[3], 3));
  auto se = [&](const J& y) {
    double var = 0;
    for (int i = 0; i < 4; ++i)
      for (int k = 0; k < 4; ++k) var += y.v[i] * cov[i][k] * y.v[k];
    return var >= 0 ? std::sqrt(var) : kNaN;
  };
  return {se(o.A), se(o.B), se(o.alpha), se(o.beta), se(o.gamma)};
}

}  // namespace

OlesenParams fit_standard_errors(const SpectrumResidual& spectrum, const IntegralResidual* integral,
                                 const std::array<double, 4>& theta, bool paper, double cost) {
  const OlesenParams none{kNaN, kNaN, kNaN, kNaN, kNaN};
  // The same residuals, re-posed in theta itself, evaluated at the solution.
  std::array<double, 2> peak{theta[0], theta[1]}, shape{theta[2], theta[3]};
  ceres::Problem problem;
  auto* s = new SpectrumResidual(spectrum);
  s->tr.mapped = false;
  const int m = static_cast<int>(s->log_f.size());
  problem.AddResidualBlock(
      new ceres::AutoDiffCostFunction<SpectrumResidual, ceres::DYNAMIC, 2, 2>(s, m), nullptr,
      peak.data(), shape.data());
  if (integral) {
    auto* g = new IntegralResidual(*integral);
    g->tr.mapped = false;
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<IntegralResidual, 1, 2, 2>(g), nullptr,
                             peak.data(), shape.data());
  }
  if (paper) problem.SetParameterBlockConstant(peak.data());

  const int dof = problem.NumResiduals() - (paper ? 2 : 4);
  std::vector<double*> free_blocks{shape.data()};
  if (!paper) free_blocks.insert(free_blocks.begin(), peak.data());
  if (dof <= 0 || !well_conditioned(problem, free_blocks)) return none;

  ceres::Covariance::Options copt;
  copt.algorithm_type = ceres::DENSE_SVD;
  copt.num_threads = 1;
  ceres::Covariance covariance(copt);
  std::vector<std::pair<const double*, const double*>> blocks{{shape.data(), shape.data()}};
  if (!paper) {
    blocks.emplace_back(peak.data(), peak.data());
    blocks.emplace_back(peak.data(), shape.data());
  }
  if (!covariance.Compute(blocks, &problem)) return none;

  // Scaled by the reduced chi-square, so that the errors stay honest when the periodogram's
  // noise is not exactly the exponential the weights assume (Hann, real data).
  const double s2 = 2.0 * cost / dof;
  double cov[4][4] = {};
  double ss[4], pp[4], ps[4];
  covariance.GetCovarianceBlock(shape.data(), shape.data(), ss);
  if (!paper) {
    covariance.GetCovarianceBlock(peak.data(), peak.data(), pp);
    covariance.GetCovarianceBlock(peak.data(), shape.data(), ps);
  }
  for (int i = 0; i < 2; ++i)
    for (int k = 0; k < 2; ++k) {
      cov[2 + i][2 + k] = s2 * ss[2 * i + k];
      if (!paper) {
        cov[i][k] = s2 * pp[2 * i + k];
        cov[i][2 + k] = cov[2 + k][i] = s2 * ps[2 * i + k];
      }
    }
  return propagate(theta, cov);
}

}  // namespace windlog::wind::fit_detail
