#pragma once
// Test-only reference quadrature, independent of the Gauss-Legendre rule in wind/fit_model.hpp:
// adaptive Simpson on ln f, so a spectrum in its natural d(ln f) form is integrated to a requested
// relative accuracy. Used by the models and fit tests to check closed forms against numerics.

#include <cmath>

namespace windlog::wind::testing {

namespace detail {
template <class F>
double simpson_step(F& g, double a, double b, double fa, double fm, double fb, double whole,
                    double tol, int depth) {
  const double m = 0.5 * (a + b), lm = 0.5 * (a + m), rm = 0.5 * (m + b);
  const double flm = g(lm), frm = g(rm);
  const double left = (m - a) / 6 * (fa + 4 * flm + fm), right = (b - m) / 6 * (fm + 4 * frm + fb);
  const double delta = left + right - whole;
  if (depth <= 0 || std::abs(delta) <= 15 * tol) return left + right + delta / 15;
  return simpson_step(g, a, m, fa, flm, fm, left, tol / 2, depth - 1) +
         simpson_step(g, m, b, fm, frm, fb, right, tol / 2, depth - 1);
}
}  // namespace detail

// Integral of g(x) dx over [a, b] to absolute tolerance abs_tol (Richardson-corrected adaptive
// Simpson, at most 2^max_depth panels along any path). The interval is first cut into 64 panels
// so that narrow peaks cannot be missed by the first coarse estimate.
template <class F>
double adaptive_simpson(F g, double a, double b, double abs_tol, int max_depth = 40) {
  constexpr int kPanels = 64;
  const double h = (b - a) / kPanels;
  double sum = 0;
  for (int i = 0; i < kPanels; ++i) {
    const double lo = a + i * h, hi = lo + h, mid = 0.5 * (lo + hi);
    const double flo = g(lo), fmid = g(mid), fhi = g(hi);
    sum += detail::simpson_step(g, lo, hi, flo, fmid, fhi, h / 6 * (flo + 4 * fmid + fhi),
                                abs_tol / kPanels, max_depth);
  }
  return sum;
}

// Golden-section search for the maximum of a unimodal g on [a, b], to |b - a| <= tol.
template <class F>
double golden_max(F g, double a, double b, double tol) {
  const double r = 0.5 * (std::sqrt(5.0) - 1.0);
  double c = b - r * (b - a), d = a + r * (b - a), gc = g(c), gd = g(d);
  while (b - a > tol) {
    if (gc > gd) {
      b = d;
      d = c;
      gd = gc;
      c = b - r * (b - a);
      gc = g(c);
    } else {
      a = c;
      c = d;
      gc = gd;
      d = a + r * (b - a);
      gd = g(d);
    }
  }
  return 0.5 * (a + b);
}

}  // namespace windlog::wind::testing
