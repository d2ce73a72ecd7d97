#include "wind/field.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

#include "wind/fftw.hpp"
#include "wind/field_coherent.hpp"
#include "wind/float_normal_generator.hpp"
#include "wind/profile.hpp"
#include "wind/simd.hpp"
#include "wind/synthesis_detail.hpp"

namespace windlog::wind {

namespace {

bool same_model(const SpectrumModel& a, const SpectrumModel& b) {
  return a.kind == b.kind && a.olesen.A == b.olesen.A && a.olesen.B == b.olesen.B &&
         a.olesen.alpha == b.olesen.alpha && a.olesen.beta == b.olesen.beta &&
         a.olesen.gamma == b.olesen.gamma && a.height_m == b.height_m &&
         a.mean_speed_ms == b.mean_speed_ms && a.ustar_ms == b.ustar_ms;
}

// The per-value scale of one component's spectrum, as the fftwf input holds it (re, im of bins
// 0 .. N/2): scale[2k] = scale[2k+1] = bin_amplitudes()[k], except that DC and the Nyquist
// imaginary part get 0. Recomputed only when the model or
// grid changes: a regenerated field with the same model (the common case) skips the ~25k pow()
// calls of bin_amplitudes().
struct AmplitudeCache {
  std::vector<float> scale;
  std::vector<double> amp;
  SpectrumModel model{};
  double dt_s = 0.0, lowcut_hz = -1.0;

  std::span<const float> get(const SpectrumModel& m, std::size_t samples, double dt,
                             double lowcut) {
    if (!(dt_s == dt && lowcut_hz == lowcut && same_model(model, m))) {
      const std::size_t bins = samples / 2 + 1;
      amp.resize(bins);
      bin_amplitudes(m, samples, dt, lowcut, amp);
      scale.resize(2 * bins);
      for (std::size_t k = 0; k < bins; ++k)
        scale[2 * k] = scale[2 * k + 1] = static_cast<float>(amp[k]);
      scale[0] = scale[1] = 0.0f;
      scale[2 * bins - 1] = 0.0f;
      model = m;
      dt_s = dt;
      lowcut_hz = lowcut;
    }
    return scale;
  }
};

// dst[k] += add[k]: one IEEE addition per element, so every clone gives the same bits.
WINDLOG_TARGET_CLONES
void add_in_place(float* __restrict dst, const float* __restrict add, std::size_t n) {
  for (std::size_t k = 0; k < n; ++k) dst[k] += add[k];
}

}  // namespace

struct FieldGenerator::Impl {
  std::size_t points = 0, samples = 0, bins = 0;
  // One c2r plan, executed point by point with fftwf_execute_dft_c2r into the point's row of the
  // Field: normals, transform and output of a point stay in L1/L2, which measured faster than
  // one plan_many over all points.
  FftwBuffer<std::complex<float>> spectrum;  // one point's bins
  FftwBuffer<float> series;  // planning buffer; the output when a row's alignment differs
  int series_alignment = 0;  // FftwPlan<float>::alignment_of(series)
  FftwPlan<float> plan;      // c2r, spectrum -> series
  AmplitudeCache cache_u, cache_v;
  bool measure = false;
  std::unique_ptr<detail::CoherentFieldPath> coherent;  // made on first coherent use
  std::vector<float> low_band;  // the last call's low band, rounded to float
  // The last sigma scaling of u (a sum over every bin): reused while its inputs are unchanged.
  struct {
    bool valid = false;
    SpectrumModel in{}, out{};
    std::optional<double> sigma;
    SigmaBand band{};
    double dt_s = 0.0;
  } scale_cache;

  Expected<SpectrumModel, SynthesisError> scaled_u(const SpectrumModel& m, const FieldOptions& o) {
    auto& c = scale_cache;
    if (c.valid && same_model(c.in, m) && c.sigma == o.target_sigma_u_ms &&
        c.band.low_hz == o.sigma_band.low_hz && c.band.high_hz == o.sigma_band.high_hz &&
        c.dt_s == o.dt_s)
      return c.out;
    auto scaled = detail::prepare_model(m, o.target_sigma_u_ms, o.sigma_band, samples, o.dt_s);
    if (!scaled) return scaled;
    c = {true, m, *scaled, o.target_sigma_u_ms, o.sigma_band, o.dt_s};
    return scaled;
  }

  // Point p's series of one component (stream 2p + component), plus `dc` in every sample, into
  // `row` (samples values).
  void synthesize_point(std::span<const float> scale, std::uint64_t seed, std::size_t p,
                        std::uint64_t component, float dc, float* row) {
    auto normals = FloatNormalGenerator::for_stream(seed, 2 * p + component);
    float* coefficients = reinterpret_cast<float*>(spectrum.data());
    // Bins 1 .. N/2 take N draws: bin k uses draws 2k-2 (re) and 2k-1 (im), the Nyquist
    // imaginary draw scaled to zero. N is a whole number of generator blocks for the usual
    // power-of-two lengths, so nothing is drawn in vain.
    normals.fill_scaled(std::span<float>(coefficients + 2, samples), scale.subspan(2));
    coefficients[0] = dc;  // c2r adds X_0 to every sample (unnormalised)
    coefficients[1] = 0.0f;
    if (FftwPlan<float>::alignment_of(row) == series_alignment) {
      plan.execute_c2r(spectrum.data(), row);
    } else {
      plan.execute();
      std::copy_n(series.data(), samples, row);
    }
  }
};

Expected<FieldGenerator, SynthesisError> FieldGenerator::create(std::size_t points,
                                                                std::size_t samples,
                                                                FftPlanning planning) {
  WINDLOG_TRY(detail::check_grid(samples, 1.0, "FieldGenerator"));
  if (points == 0) {
    return unexpected(
        SynthesisError{SynthesisErrc::kInvalidLength, "FieldGenerator: points must be >= 1"});
  }
  auto impl = std::make_unique<Impl>();
  impl->points = points;
  impl->samples = samples;
  impl->bins = samples / 2 + 1;
  impl->spectrum = FftwBuffer<std::complex<float>>(impl->bins);
  impl->series = FftwBuffer<float>(samples);
  if (impl->spectrum.data() == nullptr || impl->series.data() == nullptr) {
    return unexpected(SynthesisError{
        SynthesisErrc::kInvalidLength,
        "FieldGenerator: cannot allocate " + std::to_string(samples) + "-sample buffers"});
  }
  impl->measure = planning == FftPlanning::kMeasure;
  impl->series_alignment = FftwPlan<float>::alignment_of(impl->series.data());
  impl->plan =
      FftwPlan<float>::c2r(samples, impl->spectrum.data(), impl->series.data(),
                           planning == FftPlanning::kMeasure ? FFTW_MEASURE : FFTW_ESTIMATE);
  if (!impl->plan) {
    return unexpected(
        SynthesisError{SynthesisErrc::kInvalidLength,
                       "FieldGenerator: FFTW cannot plan " + std::to_string(samples) + " samples"});
  }
  return FieldGenerator(std::move(impl));
}

FieldGenerator::FieldGenerator(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
FieldGenerator::~FieldGenerator() = default;
FieldGenerator::FieldGenerator(FieldGenerator&&) noexcept = default;
FieldGenerator& FieldGenerator::operator=(FieldGenerator&&) noexcept = default;

Expected<void, SynthesisError> FieldGenerator::generate(const SpectrumModel& u_model,
                                                        const SpectrumModel& v_model,
                                                        const FieldOptions& opt,
                                                        std::span<const double> low_band,
                                                        Field& out) {
  Impl& g = *impl_;
  if (opt.points != g.points || opt.samples != g.samples) {
    return unexpected(SynthesisError{
        SynthesisErrc::kSizeMismatch,
        "FieldGenerator: made for " + std::to_string(g.points) + " x " + std::to_string(g.samples) +
            ", asked for " + std::to_string(opt.points) + " x " + std::to_string(opt.samples)});
  }
  if (auto ok = detail::check_grid(opt.samples, opt.dt_s, "field"); !ok) return ok;
  if (auto ok = detail::check_model(u_model, "field u"); !ok) return ok;
  if (auto ok = detail::check_model(v_model, "field v"); !ok) return ok;
  if (!(opt.lowcut_hz >= 0) || !std::isfinite(opt.lowcut_hz)) {
    return unexpected(
        SynthesisError{SynthesisErrc::kInvalidCutoff, "field: lowcut_hz must be >= 0"});
  }
  WINDLOG_TRY(check_coherence(opt.coherence));
  if (!(opt.spacing_m > 0) || !std::isfinite(opt.spacing_m)) {
    return unexpected(
        SynthesisError{SynthesisErrc::kInvalidLength,
                       "field: spacing_m must be > 0, got " + std::to_string(opt.spacing_m)});
  }
  if (!low_band.empty() && low_band.size() != opt.samples) {
    return unexpected(SynthesisError{SynthesisErrc::kSizeMismatch,
                                     "field: low band has " + std::to_string(low_band.size()) +
                                         " samples, the field " + std::to_string(opt.samples)});
  }
  auto u_scaled = g.scaled_u(u_model, opt);
  WINDLOG_TRY(u_scaled);

  const std::span<const float> scale_u =
      g.cache_u.get(*u_scaled, g.samples, opt.dt_s, opt.lowcut_hz);
  const std::span<const float> scale_v = g.cache_v.get(v_model, g.samples, opt.dt_s, 0.0);
  g.low_band.assign(low_band.begin(), low_band.end());  // double -> float, once per call

  out.points = g.points;
  out.samples = g.samples;
  out.dt_s = opt.dt_s;
  out.spacing_m = opt.spacing_m;
  out.mean_speed_ms = u_model.mean_speed_ms;
  out.u.resize(g.points * g.samples);
  out.v.resize(g.points * g.samples);

  out.coherence = opt.coherence.kind;
  out.lateral = opt.lateral;
  out.torus_points = 0;
  out.embedding[0] = out.embedding[1] = {};

  const auto mean = static_cast<float>(out.mean_speed_ms);
  const std::size_t n = g.samples;
  if (opt.coherence.kind != CoherenceKind::kNone && g.points > 1) {
    if (!g.coherent || g.coherent->domain() != opt.lateral) {
      g.coherent =
          std::make_unique<detail::CoherentFieldPath>(g.points, g.samples, opt.lateral, g.measure);
      if (!g.coherent->ok()) {
        g.coherent.reset();
        return unexpected(SynthesisError{SynthesisErrc::kInvalidLength,
                                         "field: cannot plan the coherent " +
                                             std::to_string(g.points) + " x " +
                                             std::to_string(g.samples) + " synthesis"});
      }
    }
    detail::CoherentFieldPath& c = *g.coherent;
    c.prepare(0, g.cache_u.amp, opt.coherence, opt.spacing_m, opt.dt_s, u_model.mean_speed_ms,
              u_model.height_m);
    c.prepare(1, g.cache_v.amp, opt.coherence, opt.spacing_m, opt.dt_s, u_model.mean_speed_ms,
              u_model.height_m);
    c.synthesize(0, opt.seed, mean, out.u.data());
    if (!g.low_band.empty())
      for (std::size_t p = 0; p < g.points; ++p)
        add_in_place(out.u.data() + p * n, g.low_band.data(), n);
    c.synthesize(1, opt.seed, 0.0f, out.v.data());
    out.torus_points = c.torus_points();
    out.embedding[0] = c.stats(0);
    out.embedding[1] = c.stats(1);
    return {};
  }

  for (std::size_t p = 0; p < g.points; ++p) {
    float* u_row = out.u.data() + p * n;
    g.synthesize_point(scale_u, opt.seed, p, 0, mean, u_row);
    if (!g.low_band.empty()) add_in_place(u_row, g.low_band.data(), n);
    g.synthesize_point(scale_v, opt.seed, p, 1, 0.0f, out.v.data() + p * n);
  }
  return {};
}

Expected<Field, SynthesisError> synthesize_field(const SpectrumModel& u_model,
                                                 const SpectrumModel& v_model,
                                                 const FieldOptions& opt,
                                                 std::span<const double> low_band) {
  auto gen = FieldGenerator::create(opt.points, opt.samples, FftPlanning::kEstimate);
  WINDLOG_TRY(gen);
  Field field;
  WINDLOG_TRY(gen->generate(u_model, v_model, opt, low_band, field));
  return field;
}

void scale_field_to_height(Field& field, double sensor_height_m, double target_height_m,
                           double alpha) {
  const double ratio = scale_to_height(1.0, sensor_height_m, target_height_m, alpha);
  const auto r = static_cast<float>(ratio);
  for (float& x : field.u) x *= r;
  for (float& x : field.v) x *= r;
  field.mean_speed_ms *= ratio;
}

}  // namespace windlog::wind
