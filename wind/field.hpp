#pragma once
// A 2-D wind field: M lateral points, each an N-sample series of longitudinal u (the fitted
// model, Eq. 10) and lateral v (Kaimal, Eq. 11), with Step 3's low band shared by every point.
// With FieldOptions::coherence the points are spatially coherent: the cross-spectrum of two
// points d apart is S(n) coh(d, n) (wind/coherence.hpp), made by one 2-D spectral synthesis
// with circulant embedding (wind/field_coherent.hpp). With CoherenceKind::kNone (the paper's
// Section 3.2, which ignores spatial correlation) they are independent, as follows. Taylor
// sampling is in wind/taylor.hpp.
//
// Independent points: point p's series depend only on (seed, p):
// FloatNormalGenerator::for_stream(seed, 2p) for u and 2p+1 for v (wind/rng.hpp), whose draws 2k-2
// and 2k-1 are Re and Im of bin k = 1 .. N/2. Single precision throughout (the output is float):
// float amplitudes, float normals scaled straight into the fftwf input, the mean in the DC bin, and
// one fftwf c2r plan run point by point that writes each point's series directly into the Field, so
// a point's whole pipeline stays in cache and nothing is converted or copied afterwards.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "common/expected.hpp"
#include "wind/coherence.hpp"
#include "wind/models.hpp"
#include "wind/synthesis.hpp"
#include "wind/synthesis_error.hpp"

namespace windlog::wind {

struct FieldOptions {
  std::size_t points = 16;
  std::size_t samples = 1024;  // even, >= 2
  double dt_s = 1.0;
  double spacing_m = 1.0;  // lateral distance between neighbouring points
  std::uint64_t seed = 1;
  // u's model is scaled to this sigma (SynthesisOptions semantics: model scaling over
  // sigma_band, before the low-cut fade). nullopt: the u model as given. v is never rescaled:
  // Eq. 11 ties sigma_v to u* (sigma_v^2 = 2.37 u*^2).
  std::optional<double> target_sigma_u_ms;
  SigmaBand sigma_band{};
  // Step 3 cut-off: u's model is faded out below it (kCosineHalfOctave crossover) and the
  // low_band passed to generate() is added instead. v keeps its full model: the sensor measures
  // only the longitudinal speed, so there is no measured v low band.
  double lowcut_hz = 0.0;
  // Lateral coherence; kNone gives independent points (the output of earlier versions, bit for
  // bit). windlog synth and the daemon default to davenport. The mean speed that scales n d / U
  // is the u model's, the IEC scale uses its height.
  CoherenceModel coherence{};
  // kPeriodic: the M points are a periodic domain (point M - 1 neighbours point 0), so the field
  // tiles across y with period points * spacing_m. Only matters with coherence.
  LateralDomain lateral = LateralDomain::kLine;
};

// u includes the mean; v is the lateral fluctuation. Point-major: u[p * samples + k].
struct Field {
  std::size_t points = 0;
  std::size_t samples = 0;
  double dt_s = 1.0;
  double spacing_m = 1.0;
  double mean_speed_ms = 0.0;  // the mean added to u (the u model's U, or after height scaling)
  CoherenceKind coherence = CoherenceKind::kNone;
  LateralDomain lateral = LateralDomain::kLine;
  std::size_t torus_points = 0;  // the circulant embedding's P (0 without coherence)
  EmbeddingStats embedding[2];   // u, v: eigenvalue rows and how many were clipped
  std::vector<float> u, v;

  float u_at(std::size_t point, std::size_t k) const { return u[point * samples + k]; }
  float v_at(std::size_t point, std::size_t k) const { return v[point * samples + k]; }
};

// How FieldGenerator plans its transform.
enum class FftPlanning {
  // FFTW_MEASURE: times candidate algorithms once (tens of ms for 8192 points; FFTW's in-process
  // wisdom makes later generators of the same size plan instantly). About 1.5x faster
  // transforms than kEstimate on x86-64; the chosen algorithm, and so the last bits of the
  // output, may differ between processes.
  kMeasure,
  // FFTW_ESTIMATE: no timing, for one-shot use. Reproducible between processes on one machine
  // unless the process already holds wisdom for the size (then FFTW uses it).
  kEstimate,
};

// Reusable generator (plan, buffers and amplitude tables made once) for a fixed
// (points, samples). Thread-compatible; it plans through FftwPlan (wind/fftw.hpp).
class FieldGenerator {
 public:
  static Expected<FieldGenerator, SynthesisError> create(
      std::size_t points, std::size_t samples, FftPlanning planning = FftPlanning::kMeasure);
  ~FieldGenerator();
  FieldGenerator(FieldGenerator&&) noexcept;
  FieldGenerator& operator=(FieldGenerator&&) noexcept;
  FieldGenerator(const FieldGenerator&) = delete;
  FieldGenerator& operator=(const FieldGenerator&) = delete;

  // Fills `out` (resized on first use, reused after). opt.points/samples must match create().
  // low_band: empty, or exactly opt.samples zero-mean values at opt.dt_s (measured_low_band() of
  // wind/lowband.hpp), added to u at every point. Fails on mismatched sizes, dt_s <= 0, an
  // invalid model or sigma.
  Expected<void, SynthesisError> generate(const SpectrumModel& u_model,
                                          const SpectrumModel& v_model, const FieldOptions& opt,
                                          std::span<const double> low_band, Field& out);

 private:
  struct Impl;
  explicit FieldGenerator(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

// One-shot wrapper around FieldGenerator (FftPlanning::kEstimate).
Expected<Field, SynthesisError> synthesize_field(const SpectrumModel& u_model,
                                                 const SpectrumModel& v_model,
                                                 const FieldOptions& opt,
                                                 std::span<const double> low_band = {});

// The paper's grass-height scaling (Section 4.2, Eq. 1): every u sample (mean AND fluctuation)
// and every v sample is multiplied by (target/sensor)^alpha, as is mean_speed_ms. Scaling the
// whole instantaneous speed keeps the turbulence intensity I_u = sigma_u / U unchanged, which is
// what a power-law profile with height-independent I_u implies. Heights must be > 0.
void scale_field_to_height(Field& field, double sensor_height_m, double target_height_m,
                           double alpha);

}  // namespace windlog::wind
