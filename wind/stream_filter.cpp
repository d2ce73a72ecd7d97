#include "wind/stream_filter.hpp"

#include <cmath>
#include <complex>
#include <numbers>
#include <optional>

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
  ComplexBuffer design;                      // in place: the N/2 + 1 bins in, the N taps out
  double* window = nullptr;                  // the caller's transform-grid scratch (m values)
  std::complex<double>* spectrum = nullptr;  // and its m/2 + 1 bins
  Plan c2r, r2c;
  std::vector<double> taper;
  std::optional<CirculantEmbedding> embedding;  // the closed form of the eigenvalues

  std::size_t bins_n() const { return n / 2 + 1; }
  std::size_t bins_m() const { return m / 2 + 1; }
  bool edge(std::size_t q) const {
    return q == 0 || (layout.torus % 2 == 0 && q == layout.torus / 2);
  }
  // HC2R doubles every interior wavenumber's real and imaginary slot: 2^2 in the variance.
  double variance_weight(std::size_t q) const { return edge(q) ? 1.0 : 4.0; }

  // lambda_q of `t` at design bin k.
  double lambda(const CoherentTerm& t, std::size_t k, std::size_t q) const {
    CirculantEmbedding::ExponentialRow row;
    row.one_minus = static_cast<double>(t.one_minus[k]);
    row.first = static_cast<double>(t.first[k]);
    if (!t.second.empty()) row.second = static_cast<double>(t.second[k]);
    return embedding->exponential_eigenvalue(row, q);
  }
};

FilterDesigner::FilterDesigner(std::size_t n, std::size_t m, double dt_s, double lowcut_hz,
                               Crossover crossover, const LateralLayout& layout,
                               const CoherenceModel& coherence, double spacing_m, double* window,
                               std::complex<double>* spectrum)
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
  d.window = window;
  d.spectrum = spectrum;
  d.c2r = Plan::c2r(n, d.design.data(), reinterpret_cast<double*>(d.design.data()), FFTW_ESTIMATE);
  d.r2c = Plan::r2c(m, d.window, d.spectrum, FFTW_ESTIMATE);
  d.taper.resize(n / 4);
  for (std::size_t j = 0; j < n / 4; ++j) d.taper[j] = tukey(j, n) / static_cast<double>(n);
  d.embedding.emplace(layout.torus);
}

FilterDesigner::~FilterDesigner() = default;

const EmbeddingStats& FilterDesigner::stats() const {
  return impl_->stats;
}

void FilterDesigner::design(const SpectrumModel& model, int component, double u_mean_ms,
                            FilterBank& out, std::span<double> scratch_a,
                            std::span<double> scratch_b) {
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
    const std::size_t p = d.layout.torus;
    t.gain.resize(bins_n);
    t.one_minus.resize(bins_n);
    t.first.resize(bins_n);
    if (p % 2 == 1) t.second.resize(bins_n);
    for (std::size_t k = 0; k < bins_n; ++k) {
      t.gain[k] = k == 0 ? 0.0f : static_cast<float>(high_band(k));
      const double a =
          coherence_decay_per_spacing(d.coherence, component, d.spacing_m,
                                      df * static_cast<double>(k), u_mean_ms, model.height_m);
      const CirculantEmbedding::ExponentialRow row = d.embedding->exponential_row(a);
      t.one_minus[k] = static_cast<float>(row.one_minus);
      t.first[k] = static_cast<float>(row.first);
      if (p % 2 == 1) t.second[k] = static_cast<float>(row.second);
    }
    d.stats.rows += bins_n;
    out.terms.push_back(std::move(t));
    out.variance = covariance(out, out, scratch_a, scratch_b);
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
      g += t.weight * static_cast<double>(t.gain[k]) * std::sqrt(d.lambda(t, k, q) * inv_torus);
    d.design[k] = g * w_q;
  }
  d.c2r.execute();
  const std::size_t half = n / 4;
  std::fill_n(d.window, m, 0.0);
  const double* taps = reinterpret_cast<const double*>(d.design.data());
  for (std::size_t j = 0; j < half; ++j) {
    const double h = d.taper[j] * taps[j];
    d.window[j] = h;
    if (j > 0) d.window[m - j] = h;
  }
  d.r2c.execute();
  for (std::size_t k = 0; k < out.size(); ++k)
    out[k] = d.spectrum[k].real() / static_cast<double>(m);
}

double FilterDesigner::covariance(const FilterBank& a, const FilterBank& b,
                                  std::span<double> scratch_a, std::span<double> scratch_b) {
  Impl& d = *impl_;
  if (!a.coherent()) return parseval(a.gain_one, b.gain_one, d.m);
  double s = 0.0;
  for (std::size_t q = 0; q < d.layout.filters; ++q) {
    gains(a, q, scratch_a);
    gains(b, q, scratch_b);
    s += d.variance_weight(q) * parseval(scratch_a, scratch_b, d.m);
  }
  return s;
}

bool FilterDesigner::blend(FilterBank& a, const FilterBank& b, double x, double g,
                           std::span<double> scratch_a, std::span<double> scratch_b) {
  if (!a.coherent()) {
    for (std::size_t i = 0; i < a.gain_one.size(); ++i)
      a.gain_one[i] = g * ((1 - x) * a.gain_one[i] + x * b.gain_one[i]);
    a.variance = covariance(a, a, scratch_a, scratch_b);
    return true;
  }
  if (a.terms.size() + b.terms.size() > kMaxBankTerms) return false;
  // Design is linear in the gain, so blending the filters is blending their terms.
  for (CoherentTerm& t : a.terms) t.weight *= g * (1 - x);
  for (CoherentTerm t : b.terms) {
    t.weight *= g * x;
    a.terms.push_back(std::move(t));
  }
  a.variance = covariance(a, a, scratch_a, scratch_b);
  return true;
}

}  // namespace windlog::wind::detail
