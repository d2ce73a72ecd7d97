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
// under a Tukey window, and stored as its real DFT on the overlap-save transform grid of m
// points (1/m folded in).

#include <cstddef>
#include <memory>
#include <vector>

#include "wind/coherence.hpp"
#include "wind/lowband.hpp"
#include "wind/models.hpp"

namespace windlog::wind::detail {

struct FilterBank {
  std::size_t filters = 0, bins = 0;  // bins = m/2 + 1
  std::vector<double> gain_one;       // filters == 1: the filter's gain, double
  std::vector<float> gain_many;       // filters > 1: [f * bins + k], float (memory)
  std::vector<double> weight;         // per filter, its factor in the output variance
  double variance = 0.0;              // per point, for unit-variance noise

  double gain(std::size_t f, std::size_t k) const {
    return filters == 1 ? gain_one[k] : static_cast<double>(gain_many[f * bins + k]);
  }
  void clear();
};

// sum over filters of weight_f * sum_j a_f[j] b_f[j], from the gains (Parseval on the m grid).
double bank_covariance(const FilterBank& a, const FilterBank& b, std::size_t m);
// a := g ((1 - x) a + x b) filter by filter, its variance recomputed.
void blend_bank(FilterBank& a, const FilterBank& b, double x, double g, std::size_t m);

struct LateralLayout {
  std::size_t series = 0;              // P with coherence, else the points
  std::size_t torus = 0;               // P (0 without coherence)
  std::vector<std::size_t> filter_of;  // per series
};
LateralLayout lateral_layout(std::size_t points, const CoherenceModel& coherence,
                             LateralDomain domain);

class FilterDesigner {
 public:
  // n: design length, m: transform length.
  FilterDesigner(std::size_t n, std::size_t m, double dt_s, double lowcut_hz, Crossover crossover,
                 const LateralLayout& layout, const CoherenceModel& coherence, double spacing_m);
  ~FilterDesigner();

  // component 0 = u, 1 = v; the coherence uses u_mean_ms and height_m of the u model.
  void design(const SpectrumModel& model, int component, double u_mean_ms, FilterBank& out);
  const EmbeddingStats& stats() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace windlog::wind::detail
