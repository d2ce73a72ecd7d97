#pragma once
// The Olesen model (Eq. 9) in the fit's peak parametrisation, templated so Ceres can
// differentiate it (T = double or ceres::Jet), and the in-band variance integral used by the
// optional criterion-(IV) residual. Internal to wind/fit.cpp, public for its tests.
//
// theta = (ln f_m, ln G_m, alpha, gamma). Criterion (I) fixes beta = (gamma + 2/3) / alpha; then
// alpha beta - gamma = 2/3 exactly, so the peak sits at t = B f_m^alpha = 1.5 gamma (II), and
//   ln G(f) = ln G_m + gamma x + beta [ln(1 + t) - ln(1 + t e^(alpha x))],  x = ln f - ln f_m,
// which is Eq. 9 with A = G_m (1 + t)^beta / f_m^gamma and B = t / f_m^alpha (criterion III).
// Written this way it never forms A or B (1e4..1e5 in the paper), so it is well conditioned.

#include <algorithm>
#include <array>
#include <cmath>

#include "wind/models.hpp"

namespace windlog::wind::fit_model {

template <class T>
struct Olesen {
  T A, B, alpha, beta, gamma;
};

// ln(1 + e^y) without overflow for large y. log(1 + e^y) rather than log1p: it is about twice as
// fast in glibc, and the absolute error it adds to ln G for very negative y (~1e-16) is harmless.
template <class T>
T softplus(const T& y) {
  using std::exp;
  using std::log;
  using std::log1p;
  if (y > T(30.0)) return y + log1p(exp(-y));
  return log(T(1.0) + exp(y));
}

template <class T>
T beta_of(const T& alpha, const T& gamma) {
  return (gamma - T(kKolmogorovSlope)) / alpha;
}

// ln G(f) as a function of ln f for fixed theta = (log_fm, log_Gm, alpha, gamma). The terms that
// do not depend on f are formed once, so evaluating many bins costs one exp and one log1p each.
template <class T>
class LogModel {
 public:
  LogModel(const T& log_fm, const T& log_Gm, const T& alpha, const T& gamma)
      : log_fm_(log_fm), alpha_(alpha), gamma_(gamma), beta_(beta_of(alpha, gamma)) {
    using std::log;
    using std::log1p;
    const T t = T(1.5) * gamma;
    log_t_ = log(t);
    offset_ = log_Gm + beta_ * log1p(t);
  }
  // log_f may be double (data) or T.
  template <class L>
  T operator()(const L& log_f) const {
    const T x = log_f - log_fm_;
    return offset_ + gamma_ * x - beta_ * softplus(T(log_t_ + alpha_ * x));
  }

 private:
  T log_fm_, alpha_, gamma_, beta_, log_t_, offset_;
};

// ln G(f) at ln f = log_f for theta = (log_fm, log_Gm, alpha, gamma).
template <class T>
T log_model(const T& log_fm, const T& log_Gm, const T& alpha, const T& gamma, const T& log_f) {
  return LogModel<T>(log_fm, log_Gm, alpha, gamma)(log_f);
}

// theta -> (A, B, alpha, beta, gamma). Used for the result and, with Jets, for standard errors.
template <class T>
Olesen<T> to_olesen(const T& log_fm, const T& log_Gm, const T& alpha, const T& gamma) {
  using std::exp;
  using std::log;
  using std::log1p;
  const T beta = beta_of(alpha, gamma);
  const T t = T(1.5) * gamma;
  return {exp(log_Gm + beta * log1p(t) - gamma * log_fm), exp(log(t) - alpha * log_fm), alpha, beta,
          gamma};
}

// Composite 8-point Gauss-Legendre over [lo, hi] in panels of at most kPanelWidth. The integrands
// here are smooth, single-humped functions of ln f whose knee is ~1/alpha wide; panels of 1.0 in
// ln f resolve them to ~1e-12 relative (checked against adaptive quadrature in fit_test.cpp).
inline constexpr double kPanelWidth = 1.0;
template <class T, class F>
T gauss_legendre(F&& g, double lo, double hi) {
  const int panels = std::max(2, static_cast<int>(std::ceil((hi - lo) / kPanelWidth)));
  static constexpr std::array<double, 4> kNode{0.1834346424956498, 0.5255324099163290,
                                               0.7966664774136267, 0.9602898564975363};
  static constexpr std::array<double, 4> kWeight{0.3626837833783620, 0.3137066458778873,
                                                 0.2223810344533745, 0.1012285362903763};
  const double h = (hi - lo) / panels;
  T sum = T(0.0);
  for (int p = 0; p < panels; ++p) {
    const double mid = lo + (p + 0.5) * h, half = 0.5 * h;
    for (std::size_t i = 0; i < kNode.size(); ++i) {
      sum += kWeight[i] * half * (g(mid - half * kNode[i]) + g(mid + half * kNode[i]));
    }
  }
  return sum;
}

// sigma^2 / u*^2 carried by the band [f_lo, f_hi]: the integral of G(f)/f df = G d(ln f).
template <class T>
T band_variance_ratio(const T& log_fm, const T& log_Gm, const T& alpha, const T& gamma,
                      double log_f_lo, double log_f_hi) {
  using std::exp;
  const LogModel<T> model(log_fm, log_Gm, alpha, gamma);
  return gauss_legendre<T>([&](double log_f) { return exp(model(log_f)); }, log_f_lo, log_f_hi);
}

// The same for any Olesen parameters (criterion I not required), f_lo > 0.
inline double band_variance_ratio(const OlesenParams& p, double f_lo, double f_hi) {
  return gauss_legendre<double>([&](double log_f) { return olesen_normalised(p, std::exp(log_f)); },
                                std::log(f_lo), std::log(f_hi));
}

}  // namespace windlog::wind::fit_model
