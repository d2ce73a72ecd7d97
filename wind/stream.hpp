#pragma once
// An endless, seamless generator of zero-mean high-band turbulence u and v at M lateral points,
// at any time step, for the daemon's live field.
//
// Algorithm ("better than cross-fades"): each series is an endless white-noise sequence filtered
// by a zero-phase FIR filter whose gain is sqrt(S(n) / (2 dt)) times the high-band crossover
// weight, run as FFT overlap-save. The output is therefore one stationary Gaussian process:
// there are no block joins in its statistics at all (consecutive blocks are exactly what a single
// long convolution would give), and the output does not depend on how next() calls are sized.
// The filter spans block_samples/2 taps, which sets the lowest frequency it resolves, about
// 4 / (block_samples/2 * dt) Hz; see recommended_block_samples(). docs/synthesis.md has details.
//
// Model swap: the old and new filters are applied to the SAME noise and the outputs blended with
// a(t) = sin^2(pi t / (2 crossfade_s)), with a gain that keeps the variance at
// (1 - a) sigma_old^2 + a sigma_new^2 exactly (the eddies continue, only their spectrum changes).
//
// Coherence: with Config::coherence the filter is two-dimensional (wind/stream_filter.hpp): P
// lateral series of noise (the circulant embedding's torus, wind/coherence.hpp), each filtered
// by the FIR of its lateral wavenumber, combined per time step by an inverse real DFT of length
// P, of which the first `points` are kept. Everything above (one stationary process, no seams,
// independence from next() sizes, the same-noise swap) holds unchanged, because the time
// filtering is the same overlap-save and the lateral transform is exact and per sample. Cost:
// P series instead of `points`, and one length-P transform per step.
//
// Memory is allocated in the constructor (and by set_models for filter design); next() does not
// allocate. It is O(points * hop_samples) floats plus O(block_samples) scratch: the noise is
// never stored, each transform regenerates its input window from the saved generator state
// (the normal source's sequence depends only on how many values were drawn). Thread-compatible:
// one instance used by one thread at a time.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>

#include "common/expected.hpp"
#include "wind/coherence.hpp"
#include "wind/lowband.hpp"
#include "wind/models.hpp"
#include "wind/synthesis_error.hpp"

namespace windlog::wind {

class StreamGenerator {
 public:
  struct Config {
    std::size_t points = 64;
    double dt_s = 1.0 / 60.0;
    std::size_t block_samples = 8192;  // filter design length; power of two >= 64. The filter
                                       // spans block_samples/2 taps.
    // Outputs per transform pair, in [1, block_samples/2]; 0 means block_samples/2. Each
    // transform has length block_samples/2 + hop_samples (keep its factors small, e.g. a power
    // of two). The output is the same for every hop (up to float rounding): a smaller hop only
    // trades memory (points * hop_samples floats per component) for more, smaller transforms.
    std::size_t hop_samples = 0;
    std::uint64_t seed = 1;
    double lowcut_hz = 0.0;  // model faded out below this (0: full model down to the filter's
                             // resolution); the daemon adds the measured low band itself
    Crossover crossover = Crossover::kButterworth2;
    // Lateral coherence between the points, spacing_m apart (kNone: independent points, the
    // output of earlier versions). The coherence's U is the u model's mean speed, so a model
    // swap also moves the coherence. See "Coherence" above.
    CoherenceModel coherence{};
    LateralDomain lateral = LateralDomain::kLine;
    double spacing_m = 1.0;
  };

  // The block length whose filter resolves `lowcut_hz` (span >= 8 / lowcut_hz seconds), at
  // least 1024, a power of two. For lowcut_hz <= 0 returns 8192.
  static std::size_t recommended_block_samples(double dt_s, double lowcut_hz);

  // Fails on points == 0, dt_s <= 0, block_samples not a power of two >= 64, hop_samples above
  // block_samples/2, spacing_m <= 0, a negative or non-finite coherence decay, or an invalid
  // model (non-positive mean speed or height).
  static Expected<StreamGenerator, SynthesisError> create(const Config& config,
                                                          const SpectrumModel& u_model,
                                                          const SpectrumModel& v_model);

  ~StreamGenerator();
  StreamGenerator(StreamGenerator&&) noexcept;
  StreamGenerator& operator=(StreamGenerator&&) noexcept;
  StreamGenerator(const StreamGenerator&) = delete;
  StreamGenerator& operator=(const StreamGenerator&) = delete;

  const Config& config() const;

  // The next `samples` time steps, time-major: u_out[k * points + p] is point p at step k (m/s,
  // zero mean). Both spans must hold samples * points values (else kSizeMismatch, nothing
  // written). Any samples >= 0; no allocation.
  Expected<void, SynthesisError> next(std::size_t samples, std::span<float> u_out,
                                      std::span<float> v_out);

  // Start a variance-preserving swap to new models, beginning at the next sample emitted and
  // lasting crossfade_s (<= 0: switch at once, a step in the spectrum; the noise, and so the
  // eddies' timing, carries on). A swap requested during a swap starts from the current blend.
  // Designs the new filters (allocates; a few ms at block_samples = 8192 and 64 points); fails
  // like create() on an invalid model, leaving the current models running.
  Expected<void, SynthesisError> set_models(const SpectrumModel& u_model,
                                            const SpectrumModel& v_model, double crossfade_s);

  // The circulant embeddings of every filter design so far (create() and each set_models()):
  // rows computed and negative eigenvalues clipped. Always zero rows without coherence.
  const EmbeddingStats& embedding_stats() const;

  std::uint64_t samples_emitted() const;
  bool swapping() const;  // a model cross-fade is in progress

  // The variance (m^2/s^2) the filters produce at the next sample, per component: what a long
  // stream's sample variance converges to (the model's high band as resolved by the filter).
  // During a swap, the blend (1 - a) sigma_old^2 + a sigma_new^2.
  double u_variance() const;
  double v_variance() const;

 private:
  struct Impl;
  explicit StreamGenerator(std::unique_ptr<Impl> impl);
  // create()'s rules on the configuration alone (wind/stream_config.cpp).
  static Expected<void, SynthesisError> check(const Config& config);
  std::unique_ptr<Impl> impl_;
};

}  // namespace windlog::wind
