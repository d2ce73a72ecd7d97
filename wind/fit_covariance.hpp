#pragma once
// Standard errors of a finished Olesen fit (wind/fit.cpp) from the covariance of its solution.

#include <array>

#include "wind/fit_residuals.hpp"
#include "wind/models.hpp"

namespace windlog::wind::fit_detail {

// 1-sigma errors of (A, B, alpha, beta, gamma) at theta = (ln f_m, ln G_m, alpha, gamma), the
// solution of `spectrum` (+ `integral` when not null) with final cost `cost`. The
// covariance of theta (only alpha, gamma in paper mode) is (J^T J)^-1 at the solution,
// scaled by the reduced chi-square 2 cost / (residuals - free parameters), and carried to A, B
// and beta by the delta method. All NaN when J^T J is rank deficient (reciprocal condition number
// below 1e-12) or there are no degrees of freedom left.
OlesenParams fit_standard_errors(const SpectrumResidual& spectrum, const IntegralResidual* integral,
                                 const std::array<double, 4>& theta, bool paper, double cost);

}  // namespace windlog::wind::fit_detail
