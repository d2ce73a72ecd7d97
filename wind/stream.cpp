#include "wind/stream.hpp"

#include <fftw3.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <complex>
#include <cstring>
#include <mutex>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

#include "wind/psd.hpp"
#include "wind/rng.hpp"
#include "wind/synthesis_detail.hpp"

namespace windlog::wind {
namespace {

constexpr std::size_t kMinBlockSamples = 64;
constexpr std::size_t kMinRecommendedBlock = 1024;
constexpr std::size_t kDefaultBlock = 8192;
constexpr double kFilterSpanPerCutoff = 8.0;  // filter span >= 8 periods of the cut-off

struct FftwFree {
  void operator()(void* p) const { fftw_free(p); }
};
using RealBuffer = std::unique_ptr<double[], FftwFree>;
using ComplexBuffer = std::unique_ptr<std::complex<double>[], FftwFree>;

RealBuffer alloc_real(std::size_t n) {
  return RealBuffer(fftw_alloc_real(n));
}
ComplexBuffer alloc_complex(std::size_t n) {
  return ComplexBuffer(reinterpret_cast<std::complex<double>*>(fftw_alloc_complex(n)));
}

// A zero-phase FIR filter for one model: gain[k] multiplies the noise spectrum (1/N folded in),
// taps[j] is its circular impulse response (for variances and blends).
struct Filter {
  std::vector<double> gain;
  std::vector<double> taps;
  double variance = 0.0;  // sum of taps^2: the output variance for unit white noise
};

// One component (u or v) at every point.
struct Component {
  Filter active, incoming;
  double covariance = 0.0;                      // sum active.taps * incoming.taps, during a swap
  std::vector<RealBuffer> noise;                // per point, N samples: the current block's input
  std::vector<NormalGenerator> rng;             // per point
  std::vector<float> out_active, out_incoming;  // point-major [p * B + j], current block
};

}  // namespace

struct StreamGenerator::Impl {
  Config cfg;
  std::size_t n = 0;  // FFT length
  std::size_t b = 0;  // outputs per block, n / 2
  fftw_plan r2c = nullptr, c2r = nullptr;
  RealBuffer real_scratch;
  ComplexBuffer spectrum, product;
  Component comp[2];    // u, v
  std::size_t pos = 0;  // read position in the current block, 0 .. b
  std::uint64_t emitted = 0;
  bool swapping = false;
  std::uint64_t swap_start = 0;
  double swap_len = 0.0;  // samples

  ~Impl() {
    const std::lock_guard lock(fftw_planner_mutex());
    if (r2c) fftw_destroy_plan(r2c);
    if (c2r) fftw_destroy_plan(c2r);
  }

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
    const double vo = c.active.variance, vn = c.incoming.variance;
    const double raw = (1 - a) * (1 - a) * vo + a * a * vn + 2 * a * (1 - a) * c.covariance;
    const double want = (1 - a) * vo + a * vn;
    return raw > 0 ? std::sqrt(want / raw) : 0.0;
  }

  void design(const SpectrumModel& model, Filter& f) {
    const double df = 1.0 / (static_cast<double>(n) * cfg.dt_s);
    const std::size_t bins = n / 2 + 1;
    // Target gain sqrt(S / (2 dt)) on the N-point grid: unit white noise has one-sided PSD 2 dt.
    product[0] = 0.0;
    for (std::size_t k = 1; k < bins; ++k) {
      const double nk = df * static_cast<double>(k);
      const double w = crossover_high_weight(nk, cfg.lowcut_hz, cfg.crossover);
      product[k] = std::sqrt(model.psd(nk) / (2.0 * cfg.dt_s)) * w;
    }
    fftw_execute_dft_c2r(c2r, reinterpret_cast<fftw_complex*>(product.get()), real_scratch.get());
    // Keep the central K = N/2 taps (|j| < N/4) under a Tukey window (flat for |j| <= N/8, cosine
    // taper to zero at N/4), so the circular convolution below is a true linear one on the
    // N/2 outputs overlap-save keeps.
    const std::size_t half = n / 4, flat = n / 8;
    f.taps.assign(n, 0.0);
    f.variance = 0.0;
    for (std::size_t j = 0; j < half; ++j) {
      double w = 1.0;
      if (j > flat) {
        const double c = std::cos(0.5 * std::numbers::pi * static_cast<double>(j - flat) /
                                  static_cast<double>(half - flat));
        w = c * c;
      }
      const double tap = w * real_scratch[j] / static_cast<double>(n);
      f.taps[j] = tap;
      if (j > 0) f.taps[n - j] = tap;
      f.variance += j > 0 ? 2 * tap * tap : tap * tap;
    }
    std::copy(f.taps.begin(), f.taps.end(), real_scratch.get());
    fftw_execute_dft_r2c(r2c, real_scratch.get(), reinterpret_cast<fftw_complex*>(spectrum.get()));
    f.gain.resize(bins);
    for (std::size_t k = 0; k < bins; ++k)
      f.gain[k] = spectrum[k].real() / static_cast<double>(n);  // h is even: its DFT is real
  }

  // Filters point p's current noise block with `f` into out[p * b ...].
  void filter_block(Component& c, std::size_t p, const Filter& f, std::vector<float>& out) {
    fftw_execute_dft_r2c(r2c, c.noise[p].get(), reinterpret_cast<fftw_complex*>(spectrum.get()));
    const std::size_t bins = n / 2 + 1;
    for (std::size_t k = 0; k < bins; ++k) product[k] = spectrum[k] * f.gain[k];
    fftw_execute_dft_c2r(c2r, reinterpret_cast<fftw_complex*>(product.get()), real_scratch.get());
    // Valid outputs of the circular convolution with taps |j| < N/4: indices N/4 .. 3N/4.
    const double* y = real_scratch.get() + n / 4;
    float* dst = out.data() + p * b;
    for (std::size_t j = 0; j < b; ++j) dst[j] = static_cast<float>(y[j]);
  }

  void advance_noise(Component& c, std::size_t p) {
    double* x = c.noise[p].get();
    std::memmove(x, x + b, b * sizeof(double));
    c.rng[p].fill(std::span<double>(x + b, n - b));
  }

  void next_block() {
    for (Component& c : comp) {
      for (std::size_t p = 0; p < cfg.points; ++p) {
        advance_noise(c, p);
        filter_block(c, p, c.active, c.out_active);
        if (swapping) filter_block(c, p, c.incoming, c.out_incoming);
      }
    }
    pos = 0;
  }

  void refilter_current(Component& c, bool incoming_too) {
    for (std::size_t p = 0; p < cfg.points; ++p) {
      filter_block(c, p, c.active, c.out_active);
      if (incoming_too) filter_block(c, p, c.incoming, c.out_incoming);
    }
  }

  void finish_swap() {
    for (Component& c : comp) {
      std::swap(c.active, c.incoming);
      std::swap(c.out_active, c.out_incoming);
    }
    swapping = false;
  }
};

std::size_t StreamGenerator::recommended_block_samples(double dt_s, double lowcut_hz) {
  if (!(lowcut_hz > 0) || !(dt_s > 0)) return kDefaultBlock;
  const double taps = kFilterSpanPerCutoff / (lowcut_hz * dt_s);
  const double wanted = std::max(static_cast<double>(kMinRecommendedBlock), 2.0 * taps);
  constexpr double kMaxBlock = 1 << 24;  // 16 M samples: beyond that the cut-off is unrealistic
  return std::bit_ceil(static_cast<std::size_t>(std::min(wanted, kMaxBlock)));
}

Expected<StreamGenerator, SynthesisError> StreamGenerator::create(const Config& config,
                                                                  const SpectrumModel& u_model,
                                                                  const SpectrumModel& v_model) {
  if (config.points == 0) {
    return unexpected(
        SynthesisError{SynthesisErrc::kInvalidLength, "StreamGenerator: points must be >= 1"});
  }
  if (config.block_samples < kMinBlockSamples || !std::has_single_bit(config.block_samples)) {
    return unexpected(SynthesisError{SynthesisErrc::kInvalidLength,
                                     "StreamGenerator: block_samples must be a power of two >= 64, "
                                     "got " +
                                         std::to_string(config.block_samples)});
  }
  if (!(config.dt_s > 0) || !std::isfinite(config.dt_s)) {
    return unexpected(
        SynthesisError{SynthesisErrc::kInvalidTimeStep,
                       "StreamGenerator: dt_s must be > 0, got " + std::to_string(config.dt_s)});
  }
  if (!(config.lowcut_hz >= 0) || !(config.lowcut_hz < 0.5 / config.dt_s)) {
    return unexpected(SynthesisError{SynthesisErrc::kInvalidCutoff,
                                     "StreamGenerator: lowcut_hz must lie in [0, Nyquist), got " +
                                         std::to_string(config.lowcut_hz)});
  }
  if (auto ok = detail::check_model(u_model, "StreamGenerator u"); !ok)
    return unexpected(ok.error());
  if (auto ok = detail::check_model(v_model, "StreamGenerator v"); !ok)
    return unexpected(ok.error());

  auto impl = std::make_unique<Impl>();
  Impl& s = *impl;
  s.cfg = config;
  s.n = config.block_samples;
  s.b = s.n / 2;
  const std::size_t bins = s.n / 2 + 1;
  s.real_scratch = alloc_real(s.n);
  s.spectrum = alloc_complex(bins);
  s.product = alloc_complex(bins);
  {
    const std::lock_guard lock(fftw_planner_mutex());
    s.r2c = fftw_plan_dft_r2c_1d(static_cast<int>(s.n), s.real_scratch.get(),
                                 reinterpret_cast<fftw_complex*>(s.spectrum.get()), FFTW_ESTIMATE);
    s.c2r = fftw_plan_dft_c2r_1d(static_cast<int>(s.n),
                                 reinterpret_cast<fftw_complex*>(s.product.get()),
                                 s.real_scratch.get(), FFTW_ESTIMATE);
  }
  for (std::size_t c = 0; c < 2; ++c) {
    Component& comp = s.comp[c];
    comp.noise.reserve(config.points);
    comp.rng.reserve(config.points);
    for (std::size_t p = 0; p < config.points; ++p) {
      comp.rng.push_back(NormalGenerator::for_stream(config.seed, 2 * p + c));
      comp.noise.push_back(alloc_real(s.n));
      // The first block's input: its second half is drawn by next_block(), the first half here.
      double* x = comp.noise.back().get();
      comp.rng.back().fill(std::span<double>(x + s.b, s.n - s.b));
    }
    comp.out_active.assign(config.points * s.b, 0.0f);
    comp.out_incoming.assign(config.points * s.b, 0.0f);
  }
  s.design(u_model, s.comp[0].active);
  s.design(v_model, s.comp[1].active);
  s.next_block();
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
    if (s.pos == s.b) s.next_block();
    const std::size_t chunk = std::min(samples - k, s.b - s.pos);
    float* outs[2] = {u_out.data(), v_out.data()};
    for (std::size_t c = 0; c < 2; ++c) {
      const Component& comp = s.comp[c];
      float* dst = outs[c] + k * points;
      if (!s.swapping) {
        for (std::size_t j = 0; j < chunk; ++j)
          for (std::size_t p = 0; p < points; ++p)
            dst[j * points + p] = comp.out_active[p * s.b + s.pos + j];
        continue;
      }
      for (std::size_t j = 0; j < chunk; ++j) {
        const double a = s.blend_at(s.emitted + j);
        const double g = Impl::blend_gain(comp, a);
        const auto wo = static_cast<float>(g * (1 - a));
        const auto wn = static_cast<float>(g * a);
        for (std::size_t p = 0; p < points; ++p) {
          const std::size_t i = p * s.b + s.pos + j;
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
    for (Component& c : s.comp) {
      const double g = Impl::blend_gain(c, a);
      for (std::size_t i = 0; i < c.active.gain.size(); ++i)
        c.active.gain[i] = g * ((1 - a) * c.active.gain[i] + a * c.incoming.gain[i]);
      double var = 0.0;
      for (std::size_t i = 0; i < c.active.taps.size(); ++i) {
        c.active.taps[i] = g * ((1 - a) * c.active.taps[i] + a * c.incoming.taps[i]);
        var += c.active.taps[i] * c.active.taps[i];
      }
      c.active.variance = var;
    }
    s.swapping = false;
  }
  s.design(u_model, s.comp[0].incoming);
  s.design(v_model, s.comp[1].incoming);
  const double len = crossfade_s / s.cfg.dt_s;
  if (!(len >= 1.0)) {
    for (Component& c : s.comp) std::swap(c.active, c.incoming);
    for (Component& c : s.comp) s.refilter_current(c, false);
    return {};
  }
  for (Component& c : s.comp) {
    double cov = 0.0;
    for (std::size_t i = 0; i < c.active.taps.size(); ++i)
      cov += c.active.taps[i] * c.incoming.taps[i];
    c.covariance = cov;
    s.refilter_current(c, true);
  }
  s.swapping = true;
  s.swap_start = s.emitted;
  s.swap_len = len;
  return {};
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
