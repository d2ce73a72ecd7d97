#include "wind/field.hpp"

#include <fftw3.h>

#include <cmath>
#include <complex>
#include <mutex>
#include <string>
#include <utility>

#include "wind/profile.hpp"
#include "wind/psd.hpp"
#include "wind/rng.hpp"
#include "wind/synthesis_detail.hpp"

namespace windlog::wind {

namespace {

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && \
    !defined(__SANITIZE_ADDRESS__)
// The baseline x86-64 ISA converts two doubles per instruction; these clones do 8 or 16. Each
// element is one IEEE addition and one rounding to float, so every clone gives the same bits.
#define WINDLOG_FIELD_CLONES __attribute__((target_clones("default", "avx2", "avx512f")))
#else
#define WINDLOG_FIELD_CLONES
#endif

// dst[k] = float(src[k] + offset[k] + mean), offset optional (nullptr).
WINDLOG_FIELD_CLONES
void to_float(const double* __restrict src, const double* __restrict offset, double mean,
              float* __restrict dst, std::size_t n) {
  if (offset == nullptr) {
    for (std::size_t k = 0; k < n; ++k) dst[k] = static_cast<float>(src[k] + mean);
  } else {
    for (std::size_t k = 0; k < n; ++k) dst[k] = static_cast<float>(src[k] + offset[k] + mean);
  }
}

bool same_model(const SpectrumModel& a, const SpectrumModel& b) {
  return a.kind == b.kind && a.olesen.A == b.olesen.A && a.olesen.B == b.olesen.B &&
         a.olesen.alpha == b.olesen.alpha && a.olesen.beta == b.olesen.beta &&
         a.olesen.gamma == b.olesen.gamma && a.height_m == b.height_m &&
         a.mean_speed_ms == b.mean_speed_ms && a.ustar_ms == b.ustar_ms;
}

// Per-bin amplitudes of one component, recomputed only when the model or grid changes: a
// regenerated field with the same model (the common case) skips the ~25k pow() calls.
struct AmplitudeCache {
  std::vector<double> amp;
  SpectrumModel model{};
  double dt_s = 0.0, lowcut_hz = -1.0;

  const std::vector<double>& get(const SpectrumModel& m, std::size_t samples, double dt,
                                 double lowcut) {
    if (!(dt_s == dt && lowcut_hz == lowcut && same_model(model, m))) {
      amp.resize(samples / 2 + 1);
      bin_amplitudes(m, samples, dt, lowcut, amp);
      model = m;
      dt_s = dt;
      lowcut_hz = lowcut;
    }
    return amp;
  }
};

}  // namespace

struct FieldGenerator::Impl {
  std::size_t points = 0, samples = 0, bins = 0;
  // One c2r plan, executed point by point: normals, weights, transform and float conversion of
  // a point all stay in L2, which measured faster than one plan_many over all points.
  fftw_plan plan = nullptr;
  std::complex<double>* spectrum = nullptr;  // one point's bins
  double* series = nullptr;                  // one point's samples
  AmplitudeCache cache_u, cache_v;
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

  ~Impl() {
    if (plan) {
      const std::lock_guard lock(fftw_planner_mutex());
      fftw_destroy_plan(plan);
    }
    fftw_free(spectrum);
    fftw_free(series);
  }

  // Point p's series of one component (stream 2p + component) into `series`.
  void synthesize_point(std::span<const double> amplitude, std::uint64_t seed, std::size_t p,
                        std::uint64_t component) {
    NormalGenerator normals = NormalGenerator::for_stream(seed, 2 * p + component);
    Rng unused_phases(0);
    detail::fill_coefficients(amplitude, CoefficientMode::kGaussian, normals, unused_phases,
                              spectrum);
    fftw_execute(plan);
  }
};

Expected<FieldGenerator, SynthesisError> FieldGenerator::create(std::size_t points,
                                                                std::size_t samples) {
  if (auto ok = detail::check_grid(samples, 1.0, "FieldGenerator"); !ok)
    return unexpected(ok.error());
  if (points == 0) {
    return unexpected(
        SynthesisError{SynthesisErrc::kInvalidLength, "FieldGenerator: points must be >= 1"});
  }
  auto impl = std::make_unique<Impl>();
  impl->points = points;
  impl->samples = samples;
  impl->bins = samples / 2 + 1;
  impl->spectrum = reinterpret_cast<std::complex<double>*>(fftw_alloc_complex(impl->bins));
  impl->series = fftw_alloc_real(samples);
  {
    const std::lock_guard lock(fftw_planner_mutex());
    impl->plan = fftw_plan_dft_c2r_1d(static_cast<int>(samples),
                                      reinterpret_cast<fftw_complex*>(impl->spectrum), impl->series,
                                      FFTW_ESTIMATE);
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
  if (!low_band.empty() && low_band.size() != opt.samples) {
    return unexpected(SynthesisError{SynthesisErrc::kSizeMismatch,
                                     "field: low band has " + std::to_string(low_band.size()) +
                                         " samples, the field " + std::to_string(opt.samples)});
  }
  auto u_scaled = g.scaled_u(u_model, opt);
  if (!u_scaled) return unexpected(u_scaled.error());

  const std::vector<double>& amp_u = g.cache_u.get(*u_scaled, g.samples, opt.dt_s, opt.lowcut_hz);
  const std::vector<double>& amp_v = g.cache_v.get(v_model, g.samples, opt.dt_s, 0.0);

  out.points = g.points;
  out.samples = g.samples;
  out.dt_s = opt.dt_s;
  out.spacing_m = opt.spacing_m;
  out.mean_speed_ms = u_model.mean_speed_ms;
  out.u.resize(g.points * g.samples);
  out.v.resize(g.points * g.samples);

  const double mean = out.mean_speed_ms;
  const std::size_t n = g.samples;
  for (std::size_t p = 0; p < g.points; ++p) {
    g.synthesize_point(amp_u, opt.seed, p, 0);
    to_float(g.series, low_band.empty() ? nullptr : low_band.data(), mean, out.u.data() + p * n, n);
    g.synthesize_point(amp_v, opt.seed, p, 1);
    to_float(g.series, nullptr, 0.0, out.v.data() + p * n, n);
  }
  return {};
}

Expected<Field, SynthesisError> synthesize_field(const SpectrumModel& u_model,
                                                 const SpectrumModel& v_model,
                                                 const FieldOptions& opt,
                                                 std::span<const double> low_band) {
  auto gen = FieldGenerator::create(opt.points, opt.samples);
  if (!gen) return unexpected(gen.error());
  Field field;
  if (auto ok = gen->generate(u_model, v_model, opt, low_band, field); !ok)
    return unexpected(ok.error());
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
