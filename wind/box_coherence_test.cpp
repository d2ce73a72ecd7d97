// The coherence of a turbulence box (wind/box.hpp): the sample co-coherence of pairs of points
// at lateral, vertical and diagonal separations, in octave bands, matches the model's for every
// component, under the IEC and the Davenport models (the lowest bins through the exact
// factorisation, the rest through the 2-D embedding); without coherence the points are
// independent.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <string>
#include <vector>

#include "wind/box.hpp"
#include "wind/box_test_support.hpp"
#include "wind/coherence.hpp"
#include "wind/coherence_test_support.hpp"

namespace windlog::wind {
namespace {

using testing::Band;
using testing::BoxSpectra;
using testing::SeedSpread;

constexpr std::size_t kN1 = 8, kN2 = 8;
constexpr double kD1M = 4.0, kD2M = 6.0;  // unequal, so that a swapped axis would show
constexpr std::size_t kNt = 2048;
constexpr double kDt = 0.25;
constexpr std::size_t kSeeds = 16;
// Independent points are cheap to generate: more seeds, so that the standard error estimated
// from them is itself tight (a t of 31 degrees of freedom beyond 4: 4e-4 per comparison).
constexpr std::size_t kSeedsNone = 32;
// 4 standard errors of the seed mean, as in field_coherence_test.cpp.
constexpr double kStandardErrors = 4.0;
// The spread must be small enough for the comparison to mean something: a decay off by a
// factor 2 moves the band coherence by more than 0.1 where it lies between 0.2 and 0.8.
constexpr double kMaxStandardError = 0.05;

struct Separation {
  std::size_t s1, s2;  // in spacings along axis 1 (y) and axis 2 (z)
  double metres() const {
    return std::hypot(static_cast<double>(s1) * kD1M, static_cast<double>(s2) * kD2M);
  }
};

// Lateral, vertical and diagonal.
constexpr Separation kSeparations[] = {{1, 0}, {2, 0}, {4, 0}, {0, 1}, {0, 2}, {1, 1}, {2, 1}};

// The co-coherence over all pairs (p, p + s) of the grid and the band's bins:
//   sum Re(X_p conj X_{p+s}) / sqrt(sum |X_p|^2 sum |X_{p+s}|^2),
// whose expectation is the PSD-weighted model coherence over the band's bins (every point has
// the same spectrum), up to the ratio's bias (below).
double sample_coherence(const BoxSpectra& x, Separation s, Band band) {
  double cross = 0, aa = 0, bb = 0;
  for (std::size_t i2 = 0; i2 + s.s2 < kN2; ++i2)
    for (std::size_t i1 = 0; i1 + s.s1 < kN1; ++i1) {
      const std::complex<double>* a = x.at(i1, i2);
      const std::complex<double>* b = x.at(i1 + s.s1, i2 + s.s2);
      for (std::size_t k = 1; k < x.bins(); ++k) {
        const double n = x.bin_hz(k);
        if (n < band.low_hz || n >= band.high_hz) continue;
        cross += (a[k] * std::conj(b[k])).real();
        aa += std::norm(a[k]);
        bb += std::norm(b[k]);
      }
    }
  return cross / std::sqrt(aa * bb);
}

struct Target {
  double coherence = 0;  // sum S_k coh_k / sum S_k over the band's bins
  double bias = 0;       // the allowance for the ratio estimator's bias
};

// The model's PSD-weighted coherence over the band's bins, computed at the bins themselves (not
// at the band's centre), so it is the estimator's expectation but for the bias of a ratio: for
// m independent complex terms of coherence rho it is about -rho (1 - rho^2) / (4 m) (a Monte
// Carlo of the estimator gives -0.012 at m = 8, rho = 0.58). The allowance is twice that with m
// the band's effective number of bins, (sum S)^2 / sum S^2, counting the pairs as one: they are
// more terms, so the true bias is smaller still.
Target target(const BoxSpec& spec, int component, double distance_m, Band band, double df) {
  double num = 0, den = 0, den2 = 0;
  for (std::size_t k = 1; k <= spec.nt / 2; ++k) {
    const double n = df * static_cast<double>(k);
    if (n < band.low_hz || n >= band.high_hz) continue;
    const double s = spec.psd[component](n);
    num += s * coherence(spec.coherence[component], component == 0 ? 0 : 1, distance_m, n,
                         spec.hub_speed_ms, spec.hub_height_m);
    den += s;
    den2 += s * s;
  }
  const double rho = num / den, m = den * den / den2;
  return {rho, std::fabs(rho) * (1.0 - rho * rho) / (2.0 * m)};
}

class BoxCoherence : public ::testing::TestWithParam<CoherenceKind> {};

INSTANTIATE_TEST_SUITE_P(BoxModels, BoxCoherence,
                         ::testing::Values(CoherenceKind::kIec, CoherenceKind::kDavenport),
                         [](const auto& param_info) {
                           return std::string(coherence_kind_name(param_info.param));
                         });

TEST_P(BoxCoherence, SampleCoherenceMatchesTheModelAcrossAndUpAndDiagonally) {
  const BoxSpec spec = testing::iec_box_spec(kN1, kN2, kD1M, kD2M, kNt, kDt, GetParam());
  const double df = 1.0 / (static_cast<double>(kNt) * kDt);
  const auto bands = testing::octaves(4 * df, 0.5 / kDt);
  ASSERT_EQ(bands.size(), 8u);
  constexpr std::size_t kSeps = std::size(kSeparations);
  // [component][separation][band] over seeds.
  std::vector<SeedSpread> spread(3 * kSeps * bands.size());
  for (std::size_t seed = 1; seed <= kSeeds; ++seed) {
    const Box box = testing::make_box(spec, seed);
    for (int c = 0; c < 3; ++c) {
      EXPECT_LE(box.embedding[c].clipped_fraction, 1e-6);
      const BoxSpectra x(box, c);
      for (std::size_t s = 0; s < kSeps; ++s)
        for (std::size_t b = 0; b < bands.size(); ++b)
          spread[(c * kSeps + s) * bands.size() + b].values.push_back(
              sample_coherence(x, kSeparations[s], bands[b]));
    }
  }
  for (int c = 0; c < 3; ++c)
    for (std::size_t s = 0; s < kSeps; ++s) {
      const double d = kSeparations[s].metres();
      for (std::size_t b = 0; b < bands.size(); ++b) {
        const Target t = target(spec, c, d, bands[b], df);
        const SeedSpread& sp = spread[(c * kSeps + s) * bands.size() + b];
        EXPECT_LT(sp.standard_error(), kMaxStandardError);
        EXPECT_NEAR(sp.mean(), t.coherence, kStandardErrors * sp.standard_error() + t.bias)
            << "uvw"[c] << " at (" << kSeparations[s].s1 << ", " << kSeparations[s].s2
            << ") spacings = " << d << " m, [" << bands[b].low_hz << ", " << bands[b].high_hz
            << ") Hz";
      }
    }
}

// Without coherence every point is independent: the sample coherence of neighbours is 0 within
// its spread (unbiased at rho = 0: the estimator is odd in X_{p+s}).
TEST(BoxCoherenceNone, NeighboursAreIndependent) {
  const BoxSpec spec = testing::iec_box_spec(kN1, kN2, kD1M, kD2M, kNt, kDt, CoherenceKind::kNone);
  const double df = 1.0 / (static_cast<double>(kNt) * kDt);
  const auto bands = testing::octaves(4 * df, 0.5 / kDt);
  const Separation neighbours[] = {{1, 0}, {0, 1}, {1, 1}};
  std::vector<SeedSpread> spread(3 * 3 * bands.size());
  for (std::size_t seed = 1; seed <= kSeedsNone; ++seed) {
    const Box box = testing::make_box(spec, seed);
    for (int c = 0; c < 3; ++c) {
      EXPECT_EQ(box.embedding[c].clipped, 0u);
      const BoxSpectra x(box, c);
      for (std::size_t s = 0; s < 3; ++s)
        for (std::size_t b = 0; b < bands.size(); ++b)
          spread[(c * 3 + s) * bands.size() + b].values.push_back(
              sample_coherence(x, neighbours[s], bands[b]));
    }
  }
  for (int c = 0; c < 3; ++c)
    for (std::size_t s = 0; s < 3; ++s)
      for (std::size_t b = 0; b < bands.size(); ++b) {
        const SeedSpread& sp = spread[(c * 3 + s) * bands.size() + b];
        EXPECT_LT(sp.standard_error(), kMaxStandardError);
        EXPECT_NEAR(sp.mean(), 0.0, kStandardErrors * sp.standard_error())
            << "uvw"[c] << " at (" << neighbours[s].s1 << ", " << neighbours[s].s2 << "), ["
            << bands[b].low_hz << ", " << bands[b].high_hz << ") Hz";
      }
}

}  // namespace
}  // namespace windlog::wind
