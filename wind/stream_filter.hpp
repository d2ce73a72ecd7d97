#pragma once
// The stream generator's filters (wind/stream.hpp), internal to wind/.
//
// One component's 2-D filter: white noise on P lateral series is filtered in time, series by
// series, by zero-phase FIRs, then combined across the series by a halfcomplex inverse DFT of
// length P (FFTW's HC2R). Series s is slot s of the halfcomplex array: the real part of lateral
// wavenumber q = s for s <= P/2, the imaginary part of q = P - s above. Its filter is filter
// q = min(s, P - s), with gain sqrt(S(n) / (2 dt)) w_H(n) sqrt(lambda_n(q) / P) w_q, where
// lambda_n is the circulant embedding of the coherence row at frequency n (wind/coherence.hpp)
// and w_q = 1 for q = 0 and q = P/2, 1/sqrt(2) otherwise. The cross-spectrum of outputs p, p'
// is then S(n) coh(d_{p-p'}, n) exactly (docs/synthesis.md derives it). Without coherence the
// bank has one filter, gain sqrt(S / (2 dt)) w_H, and each point is its own series.
//
// Each filter is designed on the N-point grid (N = block_samples), its central N/2 taps kept
// under a Tukey window, and used as its real DFT on the overlap-save transform grid of m points
// (1/m folded in). The one filter of independent points is kept. The P/2 + 1 filters of a
// coherent bank would take (P/2 + 1)(m/2 + 1) values (2.4 MiB per component for the daemon), so
// a coherent bank keeps only what they are made of, its models' gains and the frequency-only
// factors of their eigenvalues, and FilterDesigner::gains() designs one filter at a time when a
// block needs it (P/2 + 1 transform pairs per block, a fraction of the block's own work).

#include <complex>
#include <cstddef>
#include <memory>
#include <span>
#include <vector>

#include "wind/coherence.hpp"
#include "wind/lowband.hpp"
#include "wind/models.hpp"

namespace windlog::wind::detail {

// One model's share of a coherent bank, on the design grid (N/2 + 1 bins): its high-band gain
// sqrt(S / (2 dt)) w_H, and per bin the q-independent part of lambda_n(q)
// (CirculantEmbedding::ExponentialRow). Float, like the field's tables (the stream's output is
// float); the parts are differences taken with expm1 before rounding, so they keep precision.
struct CoherentTerm {
  double weight = 1.0;
  std::vector<float> gain, one_minus, first, second;
};

struct FilterBank {
  std::vector<double> gain_one;     // independent points: the filter on the transform grid
  std::vector<CoherentTerm> terms;  // coherence: the bank is the weighted sum of these models
  double variance = 0.0;            // per point, for unit-variance noise

  bool coherent() const { return !terms.empty(); }
  void clear();
};

struct LateralLayout {
  std::size_t series = 0;              // P with coherence, else the points
  std::size_t torus = 0;               // P (0 without coherence)
  std::size_t filters = 1;             // P/2 + 1 with coherence
  std::vector<std::size_t> filter_of;  // per series
};
LateralLayout lateral_layout(std::size_t points, const CoherenceModel& coherence,
                             LateralDomain domain);

// A swap during a swap freezes the blend into a bank of the terms of both; beyond this many,
// the running swap is completed at once instead (StreamGenerator::set_models).
inline constexpr std::size_t kMaxBankTerms = 8;

class FilterDesigner {
 public:
  // n: design length, m: transform length. With coherence allocates the design buffers once;
  // window (m values) and spectrum (m/2 + 1 bins) are the caller's transform-grid scratch, with
  // FFTW's alignment, which gains() and covariance() overwrite.
  FilterDesigner(std::size_t n, std::size_t m, double dt_s, double lowcut_hz, Crossover crossover,
                 const LateralLayout& layout, const CoherenceModel& coherence, double spacing_m,
                 double* window, std::complex<double>* spectrum);
  ~FilterDesigner();

  // scratch_a, scratch_b: the caller's m/2 + 1 values each (coherence only), for the filters
  // whose variance these compute.
  // component 0 = u, 1 = v; the coherence uses u_mean_ms and height_m of the u model. Allocates.
  void design(const SpectrumModel& model, int component, double u_mean_ms, FilterBank& out,
              std::span<double> scratch_a, std::span<double> scratch_b);
  // Filter q of a coherent bank on the transform grid into gain (m/2 + 1 values). No allocation.
  void gains(const FilterBank& bank, std::size_t q, std::span<double> gain);
  // sum over filters of their weight in the output variance times sum_j a_j b_j.
  double covariance(const FilterBank& a, const FilterBank& b, std::span<double> scratch_a,
                    std::span<double> scratch_b);
  // a := g ((1 - x) a + x b), its variance recomputed. False, and nothing changed, if a
  // coherent result would exceed kMaxBankTerms terms.
  bool blend(FilterBank& a, const FilterBank& b, double x, double g, std::span<double> scratch_a,
             std::span<double> scratch_b);
  const EmbeddingStats& stats() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace windlog::wind::detail
