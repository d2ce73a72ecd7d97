// generate_box(): the spectral synthesis of wind/box.hpp. Per component and time bin k = 1..nt/2:
//   - coherence kNone: independent points, X_p = a_k Z_p;
//   - where the 2-D embedding is exact (it clips no more than kExactClipFraction of the bin's
//     variance): X = the first n1 x n2 points of FFT2(a_k sqrt(lambda / P) Z) on the torus;
//   - else, on an open grid of at most kMaxExactPoints points, X = a_k L Z with L the Cholesky
//     factor of the coherence matrix (wind/box_exact.hpp); otherwise the clipped embedding,
//     whose lost variance is reported.
// a_k is the bin amplitude of wind/synthesis.hpp (0.5 sqrt(S df), sqrt(S df) at Nyquist) and Z
// complex white noise, so E|X_p|^2 = 2 a_k^2 at every point. The spectra go into the box's rows
// (nt/2 + 1 complex values fill a row of nt + 2 floats), the low band is imposed, and one
// in-place c2r per row gives the series.
#include <algorithm>
#include <cmath>
#include <complex>
#include <string>
#include <vector>

#include "wind/box.hpp"
#include "wind/box_detail.hpp"
#include "wind/box_embedding.hpp"
#include "wind/box_exact.hpp"
#include "wind/float_normal_generator.hpp"

namespace windlog::wind {
namespace {

constexpr std::uint64_t kBoxStreamBase = std::uint64_t{3} << 40;
constexpr std::uint64_t kBoxExactStreamBase = std::uint64_t{5} << 40;
// A bin whose embedding would lose more than this fraction of its variance is factored exactly.
constexpr double kExactClipFraction = 1e-7;
// Bins per batch of 2-D transforms.
constexpr std::size_t kBinsPerChunk = 4;

using Cf = std::complex<float>;

class Synthesis {
 public:
  Synthesis(const BoxSpec& spec, Box& box, const BoxProgress& progress)
      : spec_(spec),
        box_(box),
        progress_(progress),
        n1_(spec.n1),
        n2_(spec.n2),
        points_(spec.n1 * spec.n2),
        half_(spec.nt / 2),
        periodic_(spec.plane == BoxPlane::kHorizontal || spec.periodic_y),
        embedding_(spec.n1, spec.n2, spec.d1_m, spec.d2_m, periodic_,
                   spec.plane == BoxPlane::kHorizontal),
        df_(1.0 / (static_cast<double>(spec.nt) * spec.dt_s)) {
    torus_ = embedding_.torus1() * embedding_.torus2();
    quarter_.resize(embedding_.quarter1() * embedding_.quarter2());
    z_ = FftwBuffer<Cf>(kBinsPerChunk * torus_);
    lateral_ = FftwBuffer<Cf>(kBinsPerChunk * torus_);
    if (z_.data() == nullptr || lateral_.data() == nullptr || !embedding_.ok()) return;
    const std::size_t p1 = embedding_.torus1(), p2 = embedding_.torus2();
    along1_ = FftwPlan<float>::c2c_strided(p1, 1, kBinsPerChunk * p2, p1, z_.data(),
                                           lateral_.data(), FFTW_BACKWARD, FFTW_ESTIMATE);
    along2_ = FftwPlan<float>::c2c_strided(p2, p1, n1_, 1, lateral_.data(), lateral_.data(),
                                           FFTW_BACKWARD, FFTW_ESTIMATE);
    amp_.assign(spec.components, std::vector<double>(half_ + 1, 0.0));
    for (int c = 0; c < spec.components; ++c)
      for (std::size_t k = 1; k <= half_; ++k) {
        const double var = std::max(0.0, spec.psd[c](df_ * static_cast<double>(k))) * df_;
        amp_[c][k] = k == half_ ? std::sqrt(var) : 0.5 * std::sqrt(var);
      }
    exact_.assign(spec.components * (half_ + 1), 0);
    total_work_ = static_cast<double>(spec.components) * static_cast<double>(half_) * 1.25;
  }

  bool ok() const { return along1_ && along2_; }

  void run(std::uint64_t seed) {
    exact_pass(seed);
    for (int c = 0; c < spec_.components; ++c) {
      box_.embedding[c].torus1 = embedding_.torus1();
      box_.embedding[c].torus2 = embedding_.torus2();
      if (spec_.coherence[c].kind == CoherenceKind::kNone) independent_pass(c, seed);
    }
    embedded_pass(seed);
    if (spec_.low_band) detail::impose_low_band(spec_, *spec_.low_band, box_);
    time_pass();
  }

 private:
  double decay(int c, std::size_t k) const {
    return coherence_decay_per_spacing(spec_.coherence[c], c == 0 ? 0 : 1, 1.0,
                                       df_ * static_cast<double>(k), spec_.hub_speed_ms,
                                       spec_.hub_height_m);
  }
  Cf* spectrum(int c, std::size_t point) {
    return reinterpret_cast<Cf*>(box_.series(c, point % n1_, point / n1_));
  }
  void report(double work) {
    work_ += work;
    if (progress_) progress_(std::min(1.0, work_ / total_work_));
  }

  // The lowest bins, upward until the embedding is exact for every component: one factor per
  // distinct decay, shared by the components that have it.
  void exact_pass(std::uint64_t seed) {
    if (periodic_ || points_ > detail::kMaxExactPoints) return;
    std::vector<FloatNormalGenerator> normals;
    for (int c = 0; c < spec_.components; ++c)
      normals.push_back(FloatNormalGenerator::for_stream(seed, kBoxExactStreamBase + c));
    std::unique_ptr<detail::ExactCoherence> dense;
    double dense_decay = 0.0;
    std::size_t dense_bin = 0;  // the bin whose decay `dense` holds (0: none)
    std::vector<float> z(2 * points_);
    std::vector<Cf> x(points_);
    for (std::size_t k = 1; k <= half_; ++k) {
      bool any = false;
      for (int c = 0; c < spec_.components; ++c) {
        if (spec_.coherence[c].kind == CoherenceKind::kNone) continue;
        const double a = decay(c, k);
        if (!(dense && dense_decay == a && dense_bin == k)) {
          if (embedding_.eigenvalues(a, quarter_) <= kExactClipFraction) continue;
          if (!dense)
            dense = std::make_unique<detail::ExactCoherence>(n1_, n2_, spec_.d1_m, spec_.d2_m);
          dense_bin = 0;
          if (!dense->factor(a)) continue;  // leave it to the (clipped) embedding
          dense_decay = a;
          dense_bin = k;
        }
        any = true;
        exact_[c * (half_ + 1) + k] = 1;
        normals[c].fill(std::span<float>(z));
        dense->colour(z, amp_[c][k], x);
        for (std::size_t p = 0; p < points_; ++p) spectrum(c, p)[k] = x[p];
      }
      if (!any) break;
    }
  }

  void independent_pass(int c, std::uint64_t seed) {
    auto normals = FloatNormalGenerator::for_stream(seed, kBoxStreamBase + c);
    std::vector<float> z(2 * points_);
    for (std::size_t k = 1; k <= half_; ++k) {
      normals.fill(std::span<float>(z));
      const auto a = static_cast<float>(amp_[c][k]);
      for (std::size_t p = 0; p < points_; ++p)
        spectrum(c, p)[k] = {a * z[2 * p], a * z[2 * p + 1]};
    }
    report(static_cast<double>(half_));
  }

  // Chunks of bins outer, components inner, so that components with the same decay (v and w
  // always; u too under IEC) share one eigenvalue table per bin.
  void embedded_pass(std::uint64_t seed) {
    const std::size_t p1 = embedding_.torus1(), p2 = embedding_.torus2();
    std::vector<FloatNormalGenerator> normals;
    std::vector<int> coherent;
    for (int c = 0; c < spec_.components; ++c) {
      normals.push_back(FloatNormalGenerator::for_stream(seed, kBoxStreamBase + c));
      if (spec_.coherence[c].kind != CoherenceKind::kNone) coherent.push_back(c);
    }
    if (coherent.empty()) return;
    std::vector<double> variance(spec_.components, 0.0), lost(spec_.components, 0.0);
    // scale_[(j * 3 + c) * torus]: sqrt(lambda) of bin j of the chunk for component c.
    std::vector<float> scale(kBinsPerChunk * kBoxComponents * torus_);
    std::vector<double> decays(kBinsPerChunk * kBoxComponents), clips(decays.size());
    for (std::size_t k0 = 1; k0 <= half_; k0 += kBinsPerChunk) {
      const std::size_t bins = std::min(kBinsPerChunk, half_ - k0 + 1);
      for (std::size_t j = 0; j < bins; ++j)
        for (int c : coherent) {
          const std::size_t k = k0 + j, slot = j * kBoxComponents + c;
          decays[slot] = decay(c, k);
          if (exact_[c * (half_ + 1) + k]) continue;
          int same = -1;
          for (int b : coherent)
            if (b < c && !exact_[b * (half_ + 1) + k] &&
                decays[j * kBoxComponents + b] == decays[slot])
              same = b;
          float* dst = scale.data() + slot * torus_;
          if (same >= 0) {
            const std::size_t from = j * kBoxComponents + same;
            std::copy_n(scale.data() + from * torus_, torus_, dst);
            clips[slot] = clips[from];
          } else {
            clips[slot] = embedding_.eigenvalues(decays[slot], quarter_);
            fill_scale(p1, p2, dst);
          }
          box_.embedding[c].clipped += clips[slot] > 0.0 ? 1 : 0;
        }
      for (int c : coherent) {
        auto* z = reinterpret_cast<float*>(z_.data());
        normals[c].fill(std::span<float>(z, 2 * bins * torus_));
        for (std::size_t j = 0; j < bins; ++j) {
          const std::size_t k = k0 + j, slot = j * kBoxComponents + c;
          // The bin's share of the variance, S df: 4 a^2 (two parts, bins k and N - k), a^2 at
          // Nyquist.
          const double a2 = (k == half_ ? 1.0 : 4.0) * amp_[c][k] * amp_[c][k];
          variance[c] += a2;
          if (exact_[c * (half_ + 1) + k]) continue;
          lost[c] += a2 * clips[slot];
          const auto base = static_cast<float>(amp_[c][k] / std::sqrt(static_cast<double>(torus_)));
          const float* t = scale.data() + slot * torus_;
          float* zb = z + 2 * j * torus_;
          for (std::size_t i = 0; i < torus_; ++i) {
            zb[2 * i] *= base * t[i];
            zb[2 * i + 1] *= base * t[i];
          }
        }
        if (bins < kBinsPerChunk)
          std::fill(z_.data() + bins * torus_, z_.data() + kBinsPerChunk * torus_, Cf{});
        along1_.execute();
        for (std::size_t j = 0; j < bins; ++j) {
          const std::size_t k = k0 + j;
          if (exact_[c * (half_ + 1) + k]) continue;
          Cf* out = lateral_.data() + j * torus_;
          along2_.execute_c2c(out, out);
          for (std::size_t i2 = 0; i2 < n2_; ++i2)
            for (std::size_t i1 = 0; i1 < n1_; ++i1)
              spectrum(c, i2 * n1_ + i1)[k] = out[i2 * p1 + i1];
        }
        report(static_cast<double>(bins));
      }
    }
    for (int c : coherent)
      box_.embedding[c].clipped_fraction = variance[c] > 0.0 ? lost[c] / variance[c] : 0.0;
  }

  // sqrt(lambda) over the whole torus from the quarter (lambda is even in q1 and q2).
  void fill_scale(std::size_t p1, std::size_t p2, float* dst) const {
    const std::size_t q1 = embedding_.quarter1();
    for (std::size_t l = 0; l < p2; ++l) {
      const std::size_t row = std::min(l, p2 - l) * q1;
      for (std::size_t i = 0; i < p1; ++i)
        dst[l * p1 + i] = static_cast<float>(std::sqrt(quarter_[row + std::min(i, p1 - i)]));
    }
  }

  // One in-place c2r per row; row 0's plan serves all (every row starts at a 64-byte multiple
  // from FFTW's allocation, so all share its alignment).
  void time_pass() {
    float* row0 = box_.series(0, 0, 0);
    const auto plan =
        FftwPlan<float>::c2r(spec_.nt, reinterpret_cast<Cf*>(row0), row0, FFTW_ESTIMATE);
    for (int c = 0; c < spec_.components; ++c) {
      for (std::size_t p = 0; p < points_; ++p) {
        Cf* s = spectrum(c, p);
        s[0] = {0.0f, 0.0f};
        s[half_].imag(0.0f);
        plan.execute_c2r(s, reinterpret_cast<float*>(s));
      }
      report(0.25 * static_cast<double>(half_));
    }
  }

  const BoxSpec& spec_;
  Box& box_;
  const BoxProgress& progress_;
  std::size_t n1_, n2_, points_, half_, torus_ = 1;
  bool periodic_;
  detail::BoxEmbedding embedding_;
  double df_;
  std::vector<double> quarter_;
  FftwBuffer<Cf> z_, lateral_;
  FftwPlan<float> along1_, along2_;
  std::vector<std::vector<double>> amp_;
  std::vector<char> exact_;
  double work_ = 0.0, total_work_ = 1.0;
};

}  // namespace

Expected<Box, SynthesisError> generate_box(const BoxSpec& spec, std::uint64_t seed,
                                           const BoxProgress& progress) {
  if (auto ok = check_box_spec(spec); !ok) return unexpected(ok.error());
  Box box(spec.plane, spec.n1, spec.n2, spec.nt, spec.components);
  if (!box.ok())
    return unexpected(SynthesisError{
        SynthesisErrc::kInvalidLength,
        "cannot allocate the box: " + std::to_string(box_memory_bytes(spec) >> 20) + " MiB"});
  const bool horizontal = spec.plane == BoxPlane::kHorizontal;
  box.d1_m = spec.d1_m;
  box.d2_m = spec.d2_m;
  box.dt_s = spec.dt_s;
  box.hub_height_m = spec.hub_height_m;
  box.hub_speed_ms = spec.hub_speed_ms;
  box.z_bottom_m = horizontal ? spec.hub_height_m : spec.z_bottom_m;
  box.mean_u_ms = box_mean_profile(spec);
  Synthesis synthesis(spec, box, progress);
  if (!synthesis.ok())
    return unexpected(SynthesisError{SynthesisErrc::kInvalidLength, "cannot plan the box FFTs"});
  synthesis.run(seed);
  return box;
}

}  // namespace windlog::wind
