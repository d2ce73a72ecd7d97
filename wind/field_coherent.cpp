#include "wind/field_coherent.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <vector>

#include "wind/fftw.hpp"
#include "wind/float_normal_generator.hpp"

namespace windlog::wind::detail {
namespace {

// Time bins per lateral batch: 16 bins x P = 128 points is 16 KiB of complex floats, so the
// normals, their scaling, the lateral FFTs and the transposition all stay in L1.
constexpr std::size_t kBinsPerChunk = 16;
// Per-point spectrum rows start 64-byte aligned, so every row has FFTW's planned alignment.
constexpr std::size_t kRowAlignComplex = 8;

bool same_coherence(const CoherenceModel& a, const CoherenceModel& b) {
  return a.kind == b.kind && a.decay_u == b.decay_u && a.decay_v == b.decay_v;
}

struct Table {
  bool valid = false;
  std::vector<double> amp;
  CoherenceModel coherence{};
  double spacing_m = 0, dt_s = 0, mean_speed_ms = 0, height_m = 0;
  std::vector<float> scale;  // [(k - 1) * P + q], k = 1 .. N/2
  EmbeddingStats stats;
};

}  // namespace

struct CoherentFieldPath::Impl {
  std::size_t points = 0, samples = 0, torus = 0, half = 0, stride = 0;
  LateralDomain domain = LateralDomain::kLine;
  FftwBuffer<std::complex<float>> chunk, lateral_out, rows;
  FftwBuffer<float> series;
  FftwPlan<float> lateral, time;
  int series_alignment = 0;
  CirculantEmbedding embedding;
  std::vector<double> lambda;
  Table table[2];

  Impl(std::size_t m, std::size_t n, LateralDomain d)
      : points(m),
        samples(n),
        torus(embedding_size(m, d)),
        half(n / 2),
        stride((n / 2 + 1 + kRowAlignComplex - 1) / kRowAlignComplex * kRowAlignComplex),
        domain(d),
        embedding(torus) {}
};

CoherentFieldPath::CoherentFieldPath(std::size_t points, std::size_t samples, LateralDomain domain,
                                     bool measure)
    : impl_(std::make_unique<Impl>(points, samples, domain)) {
  Impl& s = *impl_;
  const unsigned flags = measure ? FFTW_MEASURE : FFTW_ESTIMATE;
  s.chunk = FftwBuffer<std::complex<float>>(kBinsPerChunk * s.torus);
  s.lateral_out = FftwBuffer<std::complex<float>>(kBinsPerChunk * s.torus);
  s.rows = FftwBuffer<std::complex<float>>(s.points * s.stride);
  s.series = FftwBuffer<float>(samples);
  if (s.chunk.data() == nullptr || s.lateral_out.data() == nullptr || s.rows.data() == nullptr ||
      s.series.data() == nullptr)
    return;
  // Out of place: an in-place batch makes FFTW copy every transform through a buffer.
  s.lateral = FftwPlan<float>::c2c_batch(s.torus, kBinsPerChunk, s.chunk.data(),
                                         s.lateral_out.data(), FFTW_BACKWARD, flags);
  s.time = FftwPlan<float>::c2r(samples, s.rows.data(), s.series.data(), flags);
  s.series_alignment = FftwPlan<float>::alignment_of(s.series.data());
  s.lambda.assign(s.torus, 0.0);
}

CoherentFieldPath::~CoherentFieldPath() = default;

bool CoherentFieldPath::ok() const {
  return impl_->lateral && impl_->time;
}

std::size_t CoherentFieldPath::torus_points() const {
  return impl_->torus;
}

LateralDomain CoherentFieldPath::domain() const {
  return impl_->domain;
}

const EmbeddingStats& CoherentFieldPath::stats(int component) const {
  return impl_->table[component].stats;
}

void CoherentFieldPath::prepare(int component, std::span<const double> amp,
                                const CoherenceModel& model, double spacing_m, double dt_s,
                                double mean_speed_ms, double height_m) {
  Impl& s = *impl_;
  Table& t = s.table[component];
  if (t.valid && same_coherence(t.coherence, model) && t.spacing_m == spacing_m && t.dt_s == dt_s &&
      t.mean_speed_ms == mean_speed_ms && t.height_m == height_m &&
      std::equal(amp.begin(), amp.end(), t.amp.begin(), t.amp.end()))
    return;
  t.amp.assign(amp.begin(), amp.end());
  t.coherence = model;
  t.spacing_m = spacing_m;
  t.dt_s = dt_s;
  t.mean_speed_ms = mean_speed_ms;
  t.height_m = height_m;
  t.stats = {};
  t.scale.resize(s.half * s.torus);
  const double df = 1.0 / (static_cast<double>(s.samples) * dt_s);
  const double inv_torus = 1.0 / static_cast<double>(s.torus);
  const std::size_t distinct = s.torus / 2 + 1;  // lambda_q = lambda_{P-q}
  for (std::size_t k = 1; k <= s.half; ++k) {
    const double n_hz = df * static_cast<double>(k);
    const double a =
        coherence_decay_per_spacing(model, component, spacing_m, n_hz, mean_speed_ms, height_m);
    s.embedding.exponential_eigenvalues(a, std::span(s.lambda).first(distinct), t.stats);
    float* dst = t.scale.data() + (k - 1) * s.torus;
    const double scale = amp[k] * std::sqrt(inv_torus);
    // Two plain loops (the scale, then its mirror lambda_{P-q} = lambda_q) so both vectorise.
    for (std::size_t q = 0; q < distinct; ++q)
      dst[q] = static_cast<float>(scale * std::sqrt(s.lambda[q]));
    for (std::size_t q = distinct; q < s.torus; ++q) dst[q] = dst[s.torus - q];
  }
  t.valid = true;
}

void CoherentFieldPath::synthesize(int component, std::uint64_t seed, float dc, float* out) {
  Impl& s = *impl_;
  const std::size_t P = s.torus;
  const float* scale = s.table[component].scale.data();
  auto normals = FloatNormalGenerator::for_stream(
      seed, kCoherentStreamBase + static_cast<unsigned>(component));
  auto* z = reinterpret_cast<float*>(s.chunk.data());
  for (std::size_t k0 = 1; k0 <= s.half; k0 += kBinsPerChunk) {
    const std::size_t bins = std::min(kBinsPerChunk, s.half - k0 + 1);
    const std::size_t values = bins * P;
    normals.fill(std::span<float>(z, 2 * values));
    const float* t = scale + (k0 - 1) * P;
    for (std::size_t i = 0; i < values; ++i) {
      z[2 * i] *= t[i];
      z[2 * i + 1] *= t[i];
    }
    s.lateral.execute();
    for (std::size_t p = 0; p < s.points; ++p) {
      std::complex<float>* dst = s.rows.data() + p * s.stride + k0;
      for (std::size_t j = 0; j < bins; ++j) dst[j] = s.lateral_out[j * P + p];
    }
  }
  const std::size_t n = s.samples;
  for (std::size_t p = 0; p < s.points; ++p) {
    std::complex<float>* spectrum = s.rows.data() + p * s.stride;
    spectrum[0] = {dc, 0.0f};     // c2r adds X_0 to every sample (unnormalised)
    spectrum[s.half].imag(0.0f);  // the Nyquist bin of a real series is real: keep Re y
    float* row = out + p * n;
    if (FftwPlan<float>::alignment_of(row) == s.series_alignment) {
      s.time.execute_c2r(spectrum, row);
    } else {
      s.time.execute_c2r(spectrum, s.series.data());
      std::copy_n(s.series.data(), n, row);
    }
  }
}

}  // namespace windlog::wind::detail
