#include "wind/stream_filter.hpp"

#include <cmath>
#include <complex>
#include <limits>
#include <numbers>

#include "wind/fftw.hpp"

namespace windlog::wind::detail {
namespace {

using RealBuffer = FftwBuffer<double>;
using ComplexBuffer = FftwBuffer<std::complex<double>>;
using Plan = FftwPlan<double>;

double even_dot(const std::vector<double>& a, const std::vector<double>& b) {
  double s = a[0] * b[0];
  for (std::size_t j = 1; j < a.size(); ++j) s += 2 * a[j] * b[j];
  return s;
}

// sum_j a_j b_j of two even tap sets from their real DFTs on the m grid (1/m folded in):
// m sum_{k=0}^{m-1} A_k B_k, the half spectrum counted twice except DC and an even m's Nyquist.
double parseval(std::span<const double> a, std::span<const double> b, std::size_t m) {
  const std::size_t half = m / 2;
  double s = a[0] * b[0];
  for (std::size_t k = 1; k < (m + 1) / 2; ++k) s += 2 * a[k] * b[k];
  if (m % 2 == 0) s += a[half] * b[half];
  return static_cast<double>(m) * s;
}

// The Tukey window of the design: flat for |j| <= N/8, a cosine taper to zero at N/4, so the
// circular convolution of overlap-save is a true linear one on the outputs it keeps.
double tukey(std::size_t j, std::size_t n) {
  const std::size_t half = n / 4, flat = n / 8;
  if (j <= flat) return 1.0;
  const double c = std::cos(0.5 * std::numbers::pi * static_cast<double>(j - flat) /
                            static_cast<double>(half - flat));
  return c * c;
}

}  // namespace

void FilterBank::clear() {
  // Releasing is not allocating: the stream's next() may call this.
  std::vector<double>().swap(gain_one);
  std::vector<CoherentTerm>().swap(terms);
  variance = 0.0;
}

LateralLayout lateral_layout(std::size_t points, const CoherenceModel& coherence,
                             LateralDomain domain) {
  LateralLayout l;
  if (coherence.kind == CoherenceKind::kNone || points < 2) {
    l.series = points;
    l.filter_of.assign(points, 0);
    return l;
  }
  l.torus = embedding_size(points, domain);
  l.series = l.torus;
  l.filters = l.torus / 2 + 1;
  l.filter_of.resize(l.torus);
  for (std::size_t s = 0; s < l.torus; ++s) l.filter_of[s] = std::min(s, l.torus - s);
  return l;
}

struct FilterDesigner::Impl {
  std::size_t n = 0, m = 0;
  double dt_s = 0, lowcut_hz = 0;
  Crossover crossover = Crossover::kButterworth2;
  LateralLayout layout;
  CoherenceModel coherence;
  double spacing_m = 0;
  EmbeddingStats stats;
  // Coherence only: the design grid and the transform grid, made once.
  ComplexBuffer design;
  RealBuffer taps, window;
  ComplexBuffer spectrum;
  Plan c2r, r2c;
  std::vector<double> taper, sin2_half, cos_half, scratch_a, scratch_b;

  std::size_t bins_n() const { return n / 2 + 1; }
  std::size_t bins_m() const { return m / 2 + 1; }
  bool edge(std::size_t q) const {
    return q == 0 || (layout.torus % 2 == 0 && q == layout.torus / 2);
  }
  // HC2R doubles every interior wavenumber's real and imaginary slot: 2^2 in the variance.
  double variance_weight(std::size_t q) const { return edge(q) ? 1.0 : 4.0; }

  // lambda_q of `t` at design bin k (the closed form of wind/coherence.hpp, split at q).
  double lambda(const CoherentTerm& t, std::size_t k, std::size_t q) const {
    const double rho = t.rho[k], om_sq = t.denominator0[k];
    const double d = om_sq + rho * sin2_half[q];
    if (!(d > 0)) return q == 0 ? static_cast<double>(layout.torus) : 0.0;  // coh = 1: a = 0
    if (layout.torus % 2 == 0) return (q % 2 == 0 ? t.even[k] : t.odd[k]) / d;
    if (q == 0) return t.even[k] / d;
    const double sign = q % 2 == 0 ? 1.0 : -1.0;
    return std::sqrt(om_sq) * (1.0 + rho - sign * t.odd[k] * cos_half[q]) / d;
  }
};

FilterDesigner::FilterDesigner(std::size_t n, std::size_t m, double dt_s, double lowcut_hz,
                               Crossover crossover, const LateralLayout& layout,
                               const CoherenceModel& coherence, double spacing_m)
    : impl_(std::make_unique<Impl>()) {
  Impl& d = *impl_;
  d.n = n;
  d.m = m;
  d.dt_s = dt_s;
  d.lowcut_hz = lowcut_hz;
  d.crossover = crossover;
  d.layout = layout;
  d.coherence = coherence;
  d.spacing_m = spacing_m;
  if (layout.torus == 0) return;
  d.design = ComplexBuffer(d.bins_n());
  d.taps = RealBuffer(n);
  d.window = RealBuffer(m);
  d.spectrum = ComplexBuffer(d.bins_m());
  d.c2r = Plan::c2r(n, d.design.data(), d.taps.data(), FFTW_ESTIMATE);
  d.r2c = Plan::r2c(m, d.window.data(), d.spectrum.data(), FFTW_ESTIMATE);
  d.taper.resize(n / 4);
  for (std::size_t j = 0; j < n / 4; ++j) d.taper[j] = tukey(j, n) / static_cast<double>(n);
  const std::size_t p = layout.torus;
  for (std::size_t q = 0; q < p; ++q) {
    const double h = std::numbers::pi * static_cast<double>(q) / static_cast<double>(p);
    d.sin2_half.push_back(4.0 * std::sin(h) * std::sin(h));
    d.cos_half.push_back(std::cos(h));
  }
  d.scratch_a.resize(d.bins_m());
  d.scratch_b.resize(d.bins_m());
}

FilterDesigner::~FilterDesigner() = default;

const EmbeddingStats& FilterDesigner::stats() const {
  return impl_->stats;
}

void FilterDesigner::design(const SpectrumModel& model, int component, double u_mean_ms,
                            FilterBank& out) {
  Impl& d = *impl_;
  const std::size_t n = d.n, m = d.m, bins_n = d.bins_n();
  const double df = 1.0 / (static_cast<double>(n) * d.dt_s);
  out.clear();
  // Target gain sqrt(S / (2 dt)): unit white noise has one-sided PSD 2 dt.
  auto high_band = [&](std::size_t k) {
    const double nk = df * static_cast<double>(k);
    const double w = crossover_high_weight(nk, d.lowcut_hz, d.crossover);
    return std::sqrt(model.psd(nk) / (2.0 * d.dt_s)) * w;
  };
  if (d.layout.torus != 0) {
    CoherentTerm t;
    t.gain.resize(bins_n);
    t.rho.resize(bins_n);
    t.denominator0.resize(bins_n);
    t.even.resize(bins_n);
    t.odd.resize(bins_n);
    const std::size_t p = d.layout.torus;
    for (std::size_t k = 0; k < bins_n; ++k) {
      t.gain[k] = k == 0 ? 0.0 : high_band(k);
      const double a =
          coherence_decay_per_spacing(d.coherence, component, d.spacing_m,
                                      df * static_cast<double>(k), u_mean_ms, model.height_m);
      const bool independent = !(a < std::numeric_limits<double>::infinity());
      const double rho = independent ? 0.0 : std::exp(-a);
      const double one_minus = independent ? 1.0 : -std::expm1(-a);  // 1 - rho, exact near 1
      t.rho[k] = rho;
      t.denominator0[k] = one_minus * one_minus;
      if (p % 2 == 0) {
        const double below = independent ? 1.0 : -std::expm1(-a * static_cast<double>(p / 2));
        t.even[k] = one_minus * (1.0 + rho) * below;         // (1 - rho^2)(1 - rho^K)
        t.odd[k] = one_minus * (1.0 + rho) * (2.0 - below);  // (1 - rho^2)(1 + rho^K)
      } else {
        const double k1 = static_cast<double>((p + 1) / 2);
        // q = 0: (1 - rho)((1 - rho^(K+1)) + rho (1 - rho^K)), free of cancellation.
        t.even[k] = independent
                        ? 1.0
                        : one_minus * (-std::expm1(-a * k1) - rho * std::expm1(-a * (k1 - 1.0)));
        t.odd[k] = independent ? 0.0 : 2.0 * std::exp(-a * k1);  // 2 rho^(K+1)
      }
    }
    d.stats.rows += bins_n;
    out.terms.push_back(std::move(t));
    out.variance = covariance(out, out);
    return;
  }
  // Independent points: one filter, kept. Its buffers and plans live only here.
  ComplexBuffer gain(bins_n);
  RealBuffer taps(n), window(m);
  ComplexBuffer spectrum(m / 2 + 1);
  Plan c2r = Plan::c2r(n, gain.data(), taps.data(), FFTW_ESTIMATE);
  Plan r2c = Plan::r2c(m, window.data(), spectrum.data(), FFTW_ESTIMATE);
  gain[0] = 0.0;
  for (std::size_t k = 1; k < bins_n; ++k) gain[k] = high_band(k);
  c2r.execute();
  const std::size_t half = n / 4;
  std::vector<double> half_taps(half);
  for (std::size_t j = 0; j < half; ++j)
    half_taps[j] = tukey(j, n) * taps[j] / static_cast<double>(n);
  out.variance = even_dot(half_taps, half_taps);
  std::fill_n(window.data(), m, 0.0);
  for (std::size_t j = 0; j < half; ++j) {
    window[j] = half_taps[j];
    if (j > 0) window[m - j] = half_taps[j];
  }
  r2c.execute();
  out.gain_one.resize(m / 2 + 1);
  for (std::size_t k = 0; k < out.gain_one.size(); ++k)
    out.gain_one[k] = spectrum[k].real() / static_cast<double>(m);  // h is even: DFT real
}

void FilterDesigner::gains(const FilterBank& bank, std::size_t q, std::span<double> out) {
  Impl& d = *impl_;
  const std::size_t n = d.n, m = d.m;
  const double w_q = d.edge(q) ? 1.0 : std::numbers::sqrt2 / 2.0;
  const double inv_torus = 1.0 / static_cast<double>(d.layout.torus);
  for (std::size_t k = 0; k < d.bins_n(); ++k) {
    double g = 0.0;
    for (const CoherentTerm& t : bank.terms)
      g += t.weight * t.gain[k] * std::sqrt(d.lambda(t, k, q) * inv_torus);
    d.design[k] = g * w_q;
  }
  d.c2r.execute();
  const std::size_t half = n / 4;
  std::fill_n(d.window.data(), m, 0.0);
  for (std::size_t j = 0; j < half; ++j) {
    const double h = d.taper[j] * d.taps[j];
    d.window[j] = h;
    if (j > 0) d.window[m - j] = h;
  }
  d.r2c.execute();
  for (std::size_t k = 0; k < out.size(); ++k)
    out[k] = d.spectrum[k].real() / static_cast<double>(m);
}

double FilterDesigner::covariance(const FilterBank& a, const FilterBank& b) {
  Impl& d = *impl_;
  if (!a.coherent()) return parseval(a.gain_one, b.gain_one, d.m);
  double s = 0.0;
  for (std::size_t q = 0; q < d.layout.filters; ++q) {
    gains(a, q, d.scratch_a);
    gains(b, q, d.scratch_b);
    s += d.variance_weight(q) * parseval(d.scratch_a, d.scratch_b, d.m);
  }
  return s;
}

bool FilterDesigner::blend(FilterBank& a, const FilterBank& b, double x, double g) {
  if (!a.coherent()) {
    for (std::size_t i = 0; i < a.gain_one.size(); ++i)
      a.gain_one[i] = g * ((1 - x) * a.gain_one[i] + x * b.gain_one[i]);
    a.variance = covariance(a, a);
    return true;
  }
  if (a.terms.size() + b.terms.size() > kMaxBankTerms) return false;
  // Design is linear in the gain, so blending the filters is blending their terms.
  for (CoherentTerm& t : a.terms) t.weight *= g * (1 - x);
  for (CoherentTerm t : b.terms) {
    t.weight *= g * x;
    a.terms.push_back(std::move(t));
  }
  a.variance = covariance(a, a);
  return true;
}

}  // namespace windlog::wind::detail
