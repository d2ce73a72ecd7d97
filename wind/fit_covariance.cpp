#include "wind/fit_covariance.hpp"

#include <ceres/jet.h>

#include <Eigen/Dense>

#include <limits>
#include <optional>
#include <utility>
#include <vector>

#include "wind/fit_solver.hpp"

namespace windlog::wind::fit_detail {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// Below this reciprocal condition number of J^T J the parameters are not identifiable.
constexpr double kMinReciprocalCondition = 1e-12;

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

// The Jacobian of the residuals with respect to theta itself (the unmapped variables, so that
// the errors refer to the model's parameters, not to the saturating internal ones), at theta.
template <int kParams>
Eigen::MatrixXd theta_jacobian(const SpectrumResidual& spectrum, const IntegralResidual* integral,
                               const std::array<double, 4>& theta) {
  FitProblem<kParams> problem{&spectrum, integral, {theta[0], theta[1]}};
  const FitFunction<kParams> function(problem);
  const int rows = problem.NumResiduals();
  std::array<double, kParams> x{};
  for (int i = 0; i < kParams; ++i) x[i] = theta[4 - kParams + i];
  Eigen::VectorXd r(rows);
  Eigen::MatrixXd J(rows, kParams);  // column-major, as TinySolverAutoDiffFunction writes it
  if (!function(x.data(), r.data(), J.data()) || !J.allFinite()) return {};
  return J;
}

}  // namespace

OlesenParams fit_standard_errors(const SpectrumResidual& spectrum, const IntegralResidual* integral,
                                 const std::array<double, 4>& theta, bool paper, double cost) {
  const OlesenParams none{kNaN, kNaN, kNaN, kNaN, kNaN};
  SpectrumResidual s = spectrum;
  s.tr.mapped = false;
  std::optional<IntegralResidual> g;
  if (integral) {
    g = *integral;
    g->tr.mapped = false;
  }
  const IntegralResidual* g_ptr = g ? &*g : nullptr;
  const Eigen::MatrixXd J =
      paper ? theta_jacobian<2>(s, g_ptr, theta) : theta_jacobian<4>(s, g_ptr, theta);
  if (J.size() == 0) return none;
  const int free_params = static_cast<int>(J.cols());
  const int dof = static_cast<int>(J.rows()) - free_params;
  if (dof <= 0) return none;

  // (J^T J)^-1 through its eigen-decomposition. A reciprocal condition number below 1e-12 means
  // "not identifiable" (e.g. a peak outside the band, where f_m and G_m trade off): NaN errors.
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(J.transpose() * J);
  const Eigen::VectorXd& ev = eig.eigenvalues();  // ascending
  if (eig.info() != Eigen::Success || !(ev.maxCoeff() > 0) ||
      !(ev.minCoeff() / ev.maxCoeff() > kMinReciprocalCondition))
    return none;
  // Scaled by the reduced chi-square, so that the errors stay honest when the periodogram's
  // noise is not exactly the exponential the weights assume (Hann, real data).
  const double s2 = 2.0 * cost / dof;
  const Eigen::MatrixXd c =
      s2 * eig.eigenvectors() * ev.cwiseInverse().asDiagonal() * eig.eigenvectors().transpose();
  double cov[4][4] = {};
  const int off = 4 - free_params;  // paper mode: only (alpha, gamma), at theta[2], theta[3]
  for (int i = 0; i < free_params; ++i)
    for (int k = 0; k < free_params; ++k) cov[off + i][off + k] = c(i, k);
  return propagate(theta, cov);
}

}  // namespace windlog::wind::fit_detail
