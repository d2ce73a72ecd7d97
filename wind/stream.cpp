#include "wind/stream.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

#include "wind/fftw.hpp"
#include "wind/field_coherent.hpp"
#include "wind/normal_generator.hpp"
#include "wind/stream_filter.hpp"
#include "wind/synthesis_detail.hpp"

namespace windlog::wind {
namespace {

using RealBuffer = FftwBuffer<double>;
using ComplexBuffer = FftwBuffer<std::complex<double>>;
using Plan = FftwPlan<double>;
using detail::FilterBank;
using detail::kCoherentStreamBase;

// One series (a point, or a lateral wavenumber slot with coherence) of one component. Its noise
// is never stored: a window is regenerated from the generator state at its first sample.
struct Series {
  explicit Series(const NormalGenerator& g) : window_start(g) {}
  // At the first noise sample of the current window. Only this one state is kept (a generator
  // holds a block of values, 2 KiB): the next window's start is drawn again when it is due.
  NormalGenerator window_start;
};

// One component (u or v) at every point.
struct Component {
  FilterBank active, incoming;
  FilterBank pending;       // a swap requested while the blend could not be frozen (set_models)
  double covariance = 0.0;  // of the active and incoming outputs, during a swap
  std::vector<Series> series;
  // Series-major [s * hop + j], the current block; after the lateral transform its first
  // `points` rows are the points. out_incoming exists only during a swap.
  FftwBuffer<float> out_active, out_incoming;
  // Coherence: one wavenumber's filter of each bank, designed when a block needs it.
  std::vector<double> gain_active, gain_incoming;
};

}  // namespace

struct StreamGenerator::Impl {
  Config cfg;
  std::size_t n = 0;    // design length (block_samples): the filter spans n/2 taps
  std::size_t hop = 0;  // outputs per block
  std::size_t m = 0;    // transform length, n/2 + hop
  Plan r2c, c2r;        // length m, on window / spectrum / product
  RealBuffer window;    // a noise window in, a filtered window out
  ComplexBuffer spectrum, product;
  detail::LateralLayout layout;
  std::unique_ptr<detail::FilterDesigner> designer;
  FftwPlan<float> lateral;  // HC2R of length P down the columns of a series-major block
  Component comp[2];        // u, v
  std::size_t pos = 0;      // read position in the current block, 0 .. hop
  std::uint64_t emitted = 0;
  bool swapping = false;
  bool pending = false;    // comp[].pending holds the next swap, to start when this one ends
  double pending_len = 0;  // its cross-fade, samples
  std::uint64_t swap_start = 0;
  double swap_len = 0.0;  // samples

  // Blend weight a in [0, 1] at global sample t.
  double blend_at(std::uint64_t t) const {
    if (!swapping) return 0.0;
    const double x =
        std::clamp((static_cast<double>(t) - static_cast<double>(swap_start)) / swap_len, 0.0, 1.0);
    const double s = std::sin(0.5 * std::numbers::pi * x);
    return s * s;
  }

  // Output gain that keeps var = (1-a) s_o^2 + a s_n^2 for the correlated blend.
  static double blend_gain(const Component& c, double a) {
    const double vo = c.active.variance, vn = c.incoming.variance;  // per point
    const double raw = (1 - a) * (1 - a) * vo + a * a * vn + 2 * a * (1 - a) * c.covariance;
    const double want = (1 - a) * vo + a * vn;
    return raw > 0 ? std::sqrt(want / raw) : 0.0;
  }

  // Designs `f` for comp[component] (its gain buffers are the designer's scratch).
  void design(const SpectrumModel& model, int component, double u_mean_ms, FilterBank& f) {
    Component& c = comp[component];
    designer->design(model, component, u_mean_ms, f, c.gain_active, c.gain_incoming);
  }

  double covariance(Component& c) {
    return designer->covariance(c.active, c.incoming, c.gain_active, c.gain_incoming);
  }

  bool coherent() const { return layout.torus != 0; }

  FftwBuffer<float> block_buffer() const { return FftwBuffer<float>(layout.series * hop); }

  // The current window's noise into `window`.
  void load_window(const Series& s) {
    NormalGenerator g = s.window_start;
    g.fill(std::span<double>(window.data(), m));
  }

  // Filters the spectrum of the current window with `gain` into out[s * hop ...].
  void apply(const double* gain, std::size_t s, FftwBuffer<float>& out) {
    const std::size_t bins = m / 2 + 1;
    for (std::size_t k = 0; k < bins; ++k) product[k] = spectrum[k] * gain[k];
    c2r.execute_c2r(product.data(), window.data());
    // Valid outputs of the circular convolution with taps |j| < N/4 start at N/4.
    const double* y = window.data() + n / 4;
    float* dst = out.data() + s * hop;
    for (std::size_t j = 0; j < hop; ++j) dst[j] = static_cast<float>(y[j]);
  }

  // Regenerates and filters series s's current window with the given gains (incoming: null
  // outside a swap).
  void filter_series(Component& c, std::size_t s, const double* active, const double* incoming) {
    load_window(c.series[s]);
    r2c.execute_r2c(window.data(), spectrum.data());
    apply(active, s, c.out_active);
    if (incoming != nullptr) apply(incoming, s, c.out_incoming);
  }

  void filter_component(Component& c, bool incoming_too) {
    if (!coherent()) {
      for (std::size_t s = 0; s < layout.series; ++s)
        filter_series(c, s, c.active.gain_one.data(),
                      incoming_too ? c.incoming.gain_one.data() : nullptr);
      return;
    }
    // Wavenumber by wavenumber: its filter(s), then its one or two halfcomplex slots.
    const std::size_t torus = layout.torus;
    for (std::size_t q = 0; q < layout.filters; ++q) {
      designer->gains(c.active, q, c.gain_active);
      if (incoming_too) designer->gains(c.incoming, q, c.gain_incoming);
      const double* in = incoming_too ? c.gain_incoming.data() : nullptr;
      filter_series(c, q, c.gain_active.data(), in);
      if (q != 0 && torus - q != q) filter_series(c, torus - q, c.gain_active.data(), in);
    }
    // The series' filtered block becomes the points' (HC2R across series, per step).
    lateral.execute_r2r(c.out_active.data(), c.out_active.data());
    if (incoming_too) lateral.execute_r2r(c.out_incoming.data(), c.out_incoming.data());
  }

  void next_block() {
    for (Component& c : comp) {
      // Each window starts hop draws after the last: draw them again (into the scratch window,
      // which load_window overwrites) rather than keep a second generator per series.
      for (Series& s : c.series) s.window_start.fill(std::span<double>(window.data(), hop));
      filter_component(c, swapping);
    }
    pos = 0;
  }

  void finish_swap() {
    for (Component& c : comp) {
      std::swap(c.active, c.incoming);
      std::swap(c.out_active, c.out_incoming);
      // Releasing is not allocating: next() stays allocation-free.
      c.incoming.clear();
      if (!pending) c.out_incoming = FftwBuffer<float>();
    }
    swapping = false;
    if (pending) start_pending();
  }

  // The deferred swap (set_models) begins where the last one ended: designed already, so this
  // only moves banks, designs per wavenumber into scratch and refilters; nothing is allocated.
  void start_pending() {
    for (Component& c : comp) {
      std::swap(c.incoming, c.pending);
      c.pending.clear();
      c.covariance = covariance(c);
      filter_component(c, true);
    }
    pending = false;
    swapping = true;
    swap_start = emitted;
    swap_len = pending_len;
  }
};

Expected<StreamGenerator, SynthesisError> StreamGenerator::create(const Config& config,
                                                                  const SpectrumModel& u_model,
                                                                  const SpectrumModel& v_model) {
  WINDLOG_TRY(check(config));
  WINDLOG_TRY(detail::check_model(u_model, "StreamGenerator u"));
  WINDLOG_TRY(detail::check_model(v_model, "StreamGenerator v"));

  auto impl = std::make_unique<Impl>();
  Impl& s = *impl;
  s.cfg = config;
  s.n = config.block_samples;
  s.hop = config.hop_samples == 0 ? s.n / 2 : config.hop_samples;
  s.cfg.hop_samples = s.hop;
  s.m = s.n / 2 + s.hop;
  const std::size_t bins = s.m / 2 + 1;
  s.window = RealBuffer(s.m);
  s.spectrum = ComplexBuffer(bins);
  s.product = ComplexBuffer(bins);
  s.r2c = Plan::r2c(s.m, s.window.data(), s.spectrum.data(), FFTW_ESTIMATE);
  s.c2r = Plan::c2r(s.m, s.product.data(), s.window.data(), FFTW_ESTIMATE);
  s.layout = detail::lateral_layout(config.points, config.coherence, config.lateral);
  s.designer = std::make_unique<detail::FilterDesigner>(
      s.n, s.m, config.dt_s, config.lowcut_hz, config.crossover, s.layout, config.coherence,
      config.spacing_m, s.window.data(), s.spectrum.data());
  // Independent points keep streams 2p + c; the lateral series of a coherent stream use their own.
  const std::uint64_t base = s.layout.torus == 0 ? 0 : kCoherentStreamBase;
  for (std::size_t c = 0; c < 2; ++c) {
    Component& comp = s.comp[c];
    comp.series.reserve(s.layout.series);
    for (std::size_t i = 0; i < s.layout.series; ++i)
      comp.series.emplace_back(NormalGenerator::for_stream(config.seed, base + 2 * i + c));
    comp.out_active = s.block_buffer();
    if (s.layout.torus != 0) {
      comp.gain_active.assign(s.m / 2 + 1, 0.0);
      comp.gain_incoming.assign(s.m / 2 + 1, 0.0);
    }
  }
  if (s.layout.torus != 0) {
    s.lateral = FftwPlan<float>::hc2r_columns(s.layout.torus, s.hop, s.comp[0].out_active.data(),
                                              s.comp[0].out_active.data(), FFTW_ESTIMATE);
  }
  if (s.window.data() == nullptr || s.comp[0].out_active.data() == nullptr ||
      s.comp[1].out_active.data() == nullptr || !s.r2c || !s.c2r ||
      (s.layout.torus != 0 && !s.lateral)) {
    return unexpected(SynthesisError{SynthesisErrc::kInvalidLength,
                                     "StreamGenerator: cannot allocate or plan " +
                                         std::to_string(s.layout.series) + " series of " +
                                         std::to_string(s.m) + " samples"});
  }
  s.design(u_model, 0, u_model.mean_speed_ms, s.comp[0].active);
  s.design(v_model, 1, u_model.mean_speed_ms, s.comp[1].active);
  // The first window starts at each series' first noise sample.
  for (Component& comp : s.comp) s.filter_component(comp, false);
  return StreamGenerator(std::move(impl));
}

StreamGenerator::StreamGenerator(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
StreamGenerator::~StreamGenerator() = default;
StreamGenerator::StreamGenerator(StreamGenerator&&) noexcept = default;
StreamGenerator& StreamGenerator::operator=(StreamGenerator&&) noexcept = default;

const StreamGenerator::Config& StreamGenerator::config() const {
  return impl_->cfg;
}

Expected<void, SynthesisError> StreamGenerator::next(std::size_t samples, std::span<float> u_out,
                                                     std::span<float> v_out) {
  Impl& s = *impl_;
  const std::size_t points = s.cfg.points;
  if (u_out.size() != samples * points || v_out.size() != samples * points) {
    return unexpected(SynthesisError{
        SynthesisErrc::kSizeMismatch,
        "StreamGenerator::next: " + std::to_string(samples) + " samples x " +
            std::to_string(points) + " points needs spans of " + std::to_string(samples * points) +
            ", got " + std::to_string(u_out.size()) + " and " + std::to_string(v_out.size())});
  }
  std::size_t k = 0;
  while (k < samples) {
    if (s.pos == s.hop) s.next_block();
    const std::size_t chunk = std::min(samples - k, s.hop - s.pos);
    float* outs[2] = {u_out.data(), v_out.data()};
    for (std::size_t c = 0; c < 2; ++c) {
      const Component& comp = s.comp[c];
      float* dst = outs[c] + k * points;
      if (!s.swapping) {
        for (std::size_t j = 0; j < chunk; ++j)
          for (std::size_t p = 0; p < points; ++p)
            dst[j * points + p] = comp.out_active[p * s.hop + s.pos + j];
        continue;
      }
      for (std::size_t j = 0; j < chunk; ++j) {
        const double a = s.blend_at(s.emitted + j);
        const double g = Impl::blend_gain(comp, a);
        const auto wo = static_cast<float>(g * (1 - a));
        const auto wn = static_cast<float>(g * a);
        for (std::size_t p = 0; p < points; ++p) {
          const std::size_t i = p * s.hop + s.pos + j;
          dst[j * points + p] = wo * comp.out_active[i] + wn * comp.out_incoming[i];
        }
      }
    }
    s.pos += chunk;
    s.emitted += chunk;
    k += chunk;
    if (s.swapping && static_cast<double>(s.emitted - s.swap_start) >= s.swap_len) {
      s.finish_swap();
    }
  }
  return {};
}

Expected<void, SynthesisError> StreamGenerator::set_models(const SpectrumModel& u_model,
                                                           const SpectrumModel& v_model,
                                                           double crossfade_s) {
  if (auto ok = detail::check_model(u_model, "StreamGenerator::set_models u"); !ok) return ok;
  if (auto ok = detail::check_model(v_model, "StreamGenerator::set_models v"); !ok) return ok;
  Impl& s = *impl_;
  if (s.swapping) {
    // Freeze the current blend into the active filter: filtering by g((1-a) H_o + a H_n) is
    // exactly what the blended output is at this instant, so the output stays continuous.
    const double a = s.blend_at(s.emitted);
    bool frozen = true;
    for (const Component& c : s.comp)
      frozen = frozen && c.active.terms.size() + c.incoming.terms.size() <= detail::kMaxBankTerms;
    if (!frozen) {
      // Swaps arriving faster than they fade would grow a frozen coherent blend without
      // bound: the running swap goes on, and this one starts when it ends (the latest request
      // replaces any earlier waiting one), so the output stays continuous.
      s.design(u_model, 0, u_model.mean_speed_ms, s.comp[0].pending);
      s.design(v_model, 1, u_model.mean_speed_ms, s.comp[1].pending);
      s.pending = true;
      s.pending_len = std::max(crossfade_s / s.cfg.dt_s, 1.0);
      return {};
    }
    for (Component& c : s.comp)
      s.designer->blend(c.active, c.incoming, a, Impl::blend_gain(c, a), c.gain_active,
                        c.gain_incoming);
    s.swapping = false;
  }
  s.design(u_model, 0, u_model.mean_speed_ms, s.comp[0].incoming);
  s.design(v_model, 1, u_model.mean_speed_ms, s.comp[1].incoming);
  const double len = crossfade_s / s.cfg.dt_s;
  if (!(len >= 1.0)) {
    for (Component& c : s.comp) {
      std::swap(c.active, c.incoming);
      c.incoming.clear();
      c.out_incoming = FftwBuffer<float>();
      s.filter_component(c, false);
    }
    return {};
  }
  for (Component& c : s.comp) {
    c.covariance = s.covariance(c);
    if (c.out_incoming.data() == nullptr) c.out_incoming = s.block_buffer();
    s.filter_component(c, true);
  }
  s.swapping = true;
  s.swap_start = s.emitted;
  s.swap_len = len;
  return {};
}

const EmbeddingStats& StreamGenerator::embedding_stats() const {
  return impl_->designer->stats();
}

std::uint64_t StreamGenerator::samples_emitted() const {
  return impl_->emitted;
}

bool StreamGenerator::swapping() const {
  return impl_->swapping;
}

double StreamGenerator::u_variance() const {
  const Impl& s = *impl_;
  const double a = s.blend_at(s.emitted);
  return (1 - a) * s.comp[0].active.variance + a * s.comp[0].incoming.variance;
}

double StreamGenerator::v_variance() const {
  const Impl& s = *impl_;
  const double a = s.blend_at(s.emitted);
  return (1 - a) * s.comp[1].active.variance + a * s.comp[1].incoming.variance;
}

}  // namespace windlog::wind
