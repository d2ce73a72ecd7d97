#include "wind/stream_filter.hpp"

#include <cmath>
#include <complex>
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
template <class GainA, class GainB>
double parseval(GainA a, GainB b, std::size_t m) {
  const std::size_t half = m / 2;
  double s = a(0) * b(0);
  for (std::size_t k = 1; k < (m + 1) / 2; ++k) s += 2 * a(k) * b(k);
  if (m % 2 == 0) s += a(half) * b(half);
  return static_cast<double>(m) * s;
}

}  // namespace

void FilterBank::clear() {
  // Releasing is not allocating: the stream's next() may call this.
  std::vector<double>().swap(gain_one);
  std::vector<float>().swap(gain_many);
  std::vector<double>().swap(weight);
  filters = bins = 0;
  variance = 0.0;
}

double bank_covariance(const FilterBank& a, const FilterBank& b, std::size_t m) {
  double s = 0.0;
  for (std::size_t f = 0; f < a.filters; ++f) {
    s += a.weight[f] * parseval([&](std::size_t k) { return a.gain(f, k); },
                                [&](std::size_t k) { return b.gain(f, k); }, m);
  }
  return s;
}

void blend_bank(FilterBank& a, const FilterBank& b, double x, double g, std::size_t m) {
  for (std::size_t i = 0; i < a.gain_one.size(); ++i)
    a.gain_one[i] = g * ((1 - x) * a.gain_one[i] + x * b.gain_one[i]);
  for (std::size_t i = 0; i < a.gain_many.size(); ++i)
    a.gain_many[i] = static_cast<float>(g * ((1 - x) * static_cast<double>(a.gain_many[i]) +
                                             x * static_cast<double>(b.gain_many[i])));
  a.variance = bank_covariance(a, a, m);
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
};

FilterDesigner::FilterDesigner(std::size_t n, std::size_t m, double dt_s, double lowcut_hz,
                               Crossover crossover, const LateralLayout& layout,
                               const CoherenceModel& coherence, double spacing_m)
    : impl_(std::make_unique<Impl>()) {
  *impl_ = Impl{n, m, dt_s, lowcut_hz, crossover, layout, coherence, spacing_m, {}};
}

FilterDesigner::~FilterDesigner() = default;

const EmbeddingStats& FilterDesigner::stats() const {
  return impl_->stats;
}

void FilterDesigner::design(const SpectrumModel& model, int component, double u_mean_ms,
                            FilterBank& out) {
  const Impl& d = *impl_;
  const std::size_t n = d.n, m = d.m, bins_n = n / 2 + 1, torus = d.layout.torus;
  const std::size_t filters = torus == 0 ? 1 : torus / 2 + 1;
  const double df = 1.0 / (static_cast<double>(n) * d.dt_s);
  // The embedding's eigenvalues at every design frequency, for the distinct wavenumbers.
  std::vector<float> lambda;
  if (torus != 0) {
    const CirculantEmbedding embedding(torus);
    std::vector<double> eig(filters);
    lambda.resize(bins_n * filters);
    for (std::size_t k = 0; k < bins_n; ++k) {
      const double nk = df * static_cast<double>(k);
      const double a = coherence_decay_per_spacing(d.coherence, component, d.spacing_m, nk,
                                                   u_mean_ms, model.height_m);
      embedding.exponential_eigenvalues(a, eig, impl_->stats);
      for (std::size_t q = 0; q < filters; ++q)
        lambda[k * filters + q] = static_cast<float>(eig[q] / static_cast<double>(torus));
    }
  }
  // The design grid and the transform grid; their buffers and plans live only here.
  ComplexBuffer gain(bins_n);
  RealBuffer taps(n), window(m);
  ComplexBuffer spectrum(m / 2 + 1);
  Plan c2r = Plan::c2r(n, gain.data(), taps.data(), FFTW_ESTIMATE);
  Plan r2c = Plan::r2c(m, window.data(), spectrum.data(), FFTW_ESTIMATE);
  out.clear();
  out.filters = filters;
  out.bins = m / 2 + 1;
  out.weight.assign(filters, 1.0);
  if (filters == 1)
    out.gain_one.resize(out.bins);
  else
    out.gain_many.resize(filters * out.bins);
  std::vector<double> half_taps(n / 4);
  for (std::size_t f = 0; f < filters; ++f) {
    const bool edge = f == 0 || (torus % 2 == 0 && f == torus / 2);
    const double w_q = torus == 0 || edge ? 1.0 : std::numbers::sqrt2 / 2.0;
    // Target gain sqrt(S / (2 dt)): unit white noise has one-sided PSD 2 dt.
    gain[0] = 0.0;
    for (std::size_t k = 1; k < bins_n; ++k) {
      const double nk = df * static_cast<double>(k);
      const double w = crossover_high_weight(nk, d.lowcut_hz, d.crossover);
      double g = std::sqrt(model.psd(nk) / (2.0 * d.dt_s)) * w;
      if (torus != 0) g *= std::sqrt(static_cast<double>(lambda[k * filters + f])) * w_q;
      gain[k] = g;
    }
    c2r.execute();
    // Keep the central N/2 taps (|j| < N/4) under a Tukey window (flat for |j| <= N/8, cosine
    // taper to zero at N/4), so the circular convolution of overlap-save is a true linear one
    // on the outputs it keeps.
    const std::size_t half = n / 4, flat = n / 8;
    for (std::size_t j = 0; j < half; ++j) {
      double w = 1.0;
      if (j > flat) {
        const double c = std::cos(0.5 * std::numbers::pi * static_cast<double>(j - flat) /
                                  static_cast<double>(half - flat));
        w = c * c;
      }
      half_taps[j] = w * taps[j] / static_cast<double>(n);
    }
    const double variance = even_dot(half_taps, half_taps);
    std::fill_n(window.data(), m, 0.0);
    for (std::size_t j = 0; j < half; ++j) {
      window[j] = half_taps[j];
      if (j > 0) window[m - j] = half_taps[j];
    }
    r2c.execute();
    for (std::size_t k = 0; k < out.bins; ++k) {
      const double g = spectrum[k].real() / static_cast<double>(m);  // h is even: DFT real
      if (filters == 1)
        out.gain_one[k] = g;
      else
        out.gain_many[f * out.bins + k] = static_cast<float>(g);
    }
    // HC2R doubles every interior wavenumber's real and imaginary slot: 2^2 in the variance.
    out.weight[f] = torus == 0 || edge ? 1.0 : 4.0;
    out.variance += out.weight[f] * variance;
  }
}

}  // namespace windlog::wind::detail
