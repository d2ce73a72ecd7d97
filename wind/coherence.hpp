#pragma once
// Lateral coherence of the wind field and its circulant embedding.
//
// The cross-spectrum of two points a lateral distance d apart is S_ij(n) = S(n) coh(d, n), for u
// and for v alike (each with its own decay). Two models, both exponential in d:
//   davenport: coh = exp(-C n d / U)                                   (Davenport 1961)
//   iec:       coh = exp(-12 sqrt((n d / U)^2 + (0.12 d / L_c)^2)),  L_c = 8.1 Lambda_1,
//              Lambda_1 = 0.7 z for z <= 60 m, else 42 m              (IEC 61400-1 ed. 3)
// and `none`, independent points. docs/synthesis.md gives the defaults and their sources.
//
// Circulant embedding. On a regular lateral line of M points the covariance at each frequency is
// Toeplitz, c_j = coh(j dy, n). Put the line on a torus of P >= 2(M - 1) points with circular
// distance d_j = min(j, P - j) dy: the circulant whose first row is coh(d_j) has eigenvalues
// lambda_q = sum_j coh(d_j) e^{-2 pi i q j / P} (real, as the row is symmetric), and
//   y_p = P^{-1/2} sum_q sqrt(lambda_q) Z_q e^{2 pi i q p / P},  Z_q iid unit complex normal,
// has E[y_p conj(y_p')] = coh(d_{p - p'}) exactly; keeping p < M gives the line. When the row
// coh(d_0) .. coh(d_{P/2}) is non-negative, non-increasing and convex in d, every lambda_q >= 0
// (a symmetric circulant of such a row is non-negative definite; Dietrich and Newsam 1997). Both
// models are exp(-k d) with k >= 0, which is all three, so their embeddings never need clipping.
// Any negative eigenvalue that rounding or another row produces is set to 0 and counted
// (EmbeddingStats), never hidden. A periodic lateral domain uses P = M: the torus is the field.

#include <cstddef>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "common/expected.hpp"
#include "wind/synthesis_error.hpp"

namespace windlog::wind {

enum class CoherenceKind { kNone, kDavenport, kIec };

// "none", "davenport", "iec".
std::string_view coherence_kind_name(CoherenceKind kind);
// The inverse; kInvalidModel naming the accepted names for anything else.
Expected<CoherenceKind, SynthesisError> parse_coherence_kind(std::string_view name);

// How the lateral line is closed: an open line (embedded in a larger torus), or a periodic
// domain of M points whose last point neighbours the first (the field tiles across y).
enum class LateralDomain { kLine, kPeriodic };
std::string_view lateral_domain_name(LateralDomain domain);  // "line", "periodic"
Expected<LateralDomain, SynthesisError> parse_lateral_domain(std::string_view name);

inline constexpr double kDefaultDavenportDecayU = 10.0;
inline constexpr double kDefaultDavenportDecayV = 6.5;

struct CoherenceModel {
  CoherenceKind kind = CoherenceKind::kNone;
  double decay_u = kDefaultDavenportDecayU;  // Davenport C for u (dimensionless)
  double decay_v = kDefaultDavenportDecayV;  // Davenport C for v
};

// kInvalidModel unless both decays are finite and >= 0.
Expected<void, SynthesisError> check_coherence(const CoherenceModel& model);
// Parses "C_u,C_v" (two finite numbers >= 0) into model.decay_u/decay_v.
Expected<void, SynthesisError> parse_coherence_decay(std::string_view text, CoherenceModel& model);

// IEC 61400-1 ed. 3 coherence scale L_c = 8.1 Lambda_1 at hub (here: sensor) height z.
double iec_coherence_scale_m(double height_m);

// coh(d, n) for one component (component 0 = u, 1 = v) at mean speed U and height z (the IEC
// scale). 1 at d = 0; for kNone, 0 at d > 0. Requires U > 0.
double coherence(const CoherenceModel& model, int component, double separation_m, double freq_hz,
                 double mean_speed_ms, double height_m);

// Below this, neighbouring points are effectively independent: a spacing whose neighbour
// coherence at the lowest frequency a field carries is smaller is too coarse for coherence to
// show at any frequency, and the daemon and windlog synth warn.
inline constexpr double kNegligibleCoherence = 0.05;
// Both models are exp(-a d / spacing) at a given frequency: a, the decay per spacing, of one
// component (infinity for kNone, whose row is 1, 0, 0, ...). coherence() is exp(-a d/spacing).
double coherence_decay_per_spacing(const CoherenceModel& model, int component, double spacing_m,
                                   double freq_hz, double mean_speed_ms, double height_m);

// coh(spacing, lowest_hz) of the u component: the largest neighbour coherence a field whose
// lowest frequency is lowest_hz can have (both models decrease with n).
double neighbour_coherence(const CoherenceModel& model, double spacing_m, double lowest_hz,
                           double mean_speed_ms, double height_m);

// The torus size for M points: M for a periodic domain; otherwise the smallest P >= 2(M - 1)
// whose prime factors are 2, 3 and 5 (at least 1), so the lateral transforms stay fast.
std::size_t embedding_size(std::size_t points, LateralDomain domain);
// The smallest p >= max(n, 1) whose prime factors are 2, 3 and 5 (and that is even, if asked):
// a size FFTW transforms fast. embedding_size() and the boxes' 2-D tori use it.
std::size_t smooth_size_at_least(std::size_t n, bool even);

struct EmbeddingStats {
  std::size_t rows = 0;         // eigenvalue rows computed (frequencies x components)
  std::size_t clipped = 0;      // negative eigenvalues set to 0
  double min_eigenvalue = 0.0;  // the most negative eigenvalue seen (relative to lambda's mean)
};

// The circulant embedding of one coherence row: `row` holds coh(d_j) for j = 0 .. P/2 (circular
// distances 0 .. floor(P/2) spacings); writes the P eigenvalues lambda_q (q = 0 .. P-1, real and
// symmetric), with any negative one set to 0 and counted in `stats`. One real FFT of P points
// (double precision, planned once per instance). Thread-compatible.
class CirculantEmbedding {
 public:
  explicit CirculantEmbedding(std::size_t torus_points);
  ~CirculantEmbedding();
  CirculantEmbedding(CirculantEmbedding&&) noexcept;
  CirculantEmbedding& operator=(CirculantEmbedding&&) noexcept;
  CirculantEmbedding(const CirculantEmbedding&) = delete;
  CirculantEmbedding& operator=(const CirculantEmbedding&) = delete;

  std::size_t torus_points() const { return torus_; }
  // row.size() must be torus_points()/2 + 1, eigenvalues.size() torus_points().
  void eigenvalues(std::span<const double> row, std::span<double> eigenvalues,
                   EmbeddingStats& stats);
  // The same for the exponential row coh(d_j) = exp(-a j), in closed form: with rho = e^-a,
  // theta_q = 2 pi q / P and D = 1 - 2 rho cos theta_q + rho^2,
  //   P even: lambda_q = (1 - rho^2) (1 - (-1)^q rho^(P/2)) / D,
  //   P odd:  lambda_q = (1 - rho) (1 + rho - 2 (-1)^q rho^((P+1)/2) cos(pi q / P)) / D,
  // evaluated with expm1 so that it stays exact as rho -> 1 (lambda_0 -> P). Every factor is
  // >= 0, which is the non-negativity of these embeddings; O(P) and no FFT. a >= 0, or infinity
  // (independent points: lambda = 1). Writes q = 0 .. out.size() - 1 (<= P).
  void exponential_eigenvalues(double a, std::span<double> eigenvalues,
                               EmbeddingStats& stats) const;

  // The same closed form split at q, for callers that keep the frequency's part and evaluate
  // the wavenumbers later (the stream's filters): the q-independent factors of one row, and
  // lambda_q from them. rho = 1 - one_minus; first is 1 - rho^(P/2) for an even torus and
  // (1 - rho^(K+1)) + rho (1 - rho^K) for an odd one (K = (P - 1)/2), second 2 rho^(K+1) (odd
  // only); the differences come from expm1, so they keep their precision as rho -> 1.
  struct ExponentialRow {
    double one_minus = 1.0, first = 1.0, second = 0.0;
  };
  ExponentialRow exponential_row(double a) const;
  double exponential_eigenvalue(const ExponentialRow& row, std::size_t q) const;

 private:
  struct Impl;
  std::size_t torus_ = 0;
  std::unique_ptr<Impl> impl_;
};

}  // namespace windlog::wind
