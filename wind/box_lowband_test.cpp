// A box with a measured low band at its hub point (BoxSpec::low_band, wind/box_detail.hpp): the
// hub's u carries the given series below the crossover, every point moves by its coherence with
// the hub times the hub's change (far points, of small coherence, barely), v and w are left, and
// when the given series is itself a draw of the model a neighbour follows the hub in the low
// band with the model's coherence and keeps the model's spectrum.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstring>
#include <string>
#include <vector>

#include "wind/box.hpp"
#include "wind/box_test_support.hpp"
#include "wind/coherence.hpp"
#include "wind/coherence_test_support.hpp"
#include "wind/fftw.hpp"
#include "wind/lowband.hpp"

namespace windlog::wind {
namespace {

using testing::BoxSpectra;
using testing::SeedSpread;

constexpr std::size_t kN = 9;  // 9 x 9 points at 5 m, the hub in the middle
constexpr std::size_t kHub = 4;
constexpr double kSpacingM = 5.0;
constexpr std::size_t kNt = 2048;
constexpr double kDt = 0.25;
constexpr double kCutoffHz = 0.4;
const double kLowTopHz = kCutoffHz * std::pow(2.0, -0.25);     // w_L = 1 below
const double kHighBottomHz = kCutoffHz * std::pow(2.0, 0.25);  // w_H = 1 above
constexpr std::size_t kSeeds = 16;
constexpr double kStandardErrors = 4.0;  // of the seed mean, as in field_coherence_test.cpp

BoxSpec spec_for(CoherenceKind kind) {
  return testing::iec_box_spec(kN, kN, kSpacingM, kSpacingM, kNt, kDt, kind);
}

// The given series: the low band (cosine half-octave crossover at the cut-off) of the hub u of
// an unconstrained box of the same model from another seed, so a draw of the model itself.
std::vector<double> model_low_band(const BoxSpec& spec, std::uint64_t seed) {
  const Box other = testing::make_box(spec, seed);
  const float* u = other.series(0, kHub, kHub);
  const std::vector<double> x(u, u + kNt);
  auto low = measured_low_band(x, kDt, kCutoffHz, kNt, kDt);
  EXPECT_TRUE(low);
  return low ? *low : std::vector<double>(kNt, 0.0);
}

BoxSpec with_low_band(BoxSpec spec, std::vector<double> series) {
  spec.low_band = BoxLowBand{std::move(series), kCutoffHz, kHub, kHub};
  return spec;
}

// X_k = r2c(x)_k / nt, k = 0 .. nt/2: the box's convention (BoxSpectra), in double.
std::vector<std::complex<double>> fourier(const double* x) {
  FftwBuffer<double> in(kNt);
  FftwBuffer<std::complex<double>> out(kNt / 2 + 1);
  const auto plan = FftwPlan<double>::r2c(kNt, in.data(), out.data(), FFTW_ESTIMATE);
  std::copy(x, x + kNt, in.data());
  plan.execute();
  std::vector<std::complex<double>> c(out.data(), out.data() + kNt / 2 + 1);
  for (auto& v : c) v /= static_cast<double>(kNt);
  return c;
}

// The series low-passed by FFT: bins 1 .. below kLowTopHz kept, the rest (and the mean) zeroed.
std::vector<double> low_pass(const double* x) {
  FftwBuffer<double> in(kNt);
  FftwBuffer<std::complex<double>> spectrum(kNt / 2 + 1);
  const auto forward = FftwPlan<double>::r2c(kNt, in.data(), spectrum.data(), FFTW_ESTIMATE);
  const auto inverse = FftwPlan<double>::c2r(kNt, spectrum.data(), in.data(), FFTW_ESTIMATE);
  std::copy(x, x + kNt, in.data());
  forward.execute();
  for (std::size_t k = 0; k <= kNt / 2; ++k)
    if (k == 0 || static_cast<double>(k) / (kNt * kDt) >= kLowTopHz) spectrum[k] = 0.0;
  inverse.execute();
  std::vector<double> out(in.data(), in.data() + kNt);
  for (double& v : out) v /= static_cast<double>(kNt);
  return out;
}

double relative_rms_error(const std::vector<double>& got, const std::vector<double>& want) {
  double e = 0, w = 0;
  for (std::size_t t = 0; t < got.size(); ++t) {
    e += (got[t] - want[t]) * (got[t] - want[t]);
    w += want[t] * want[t];
  }
  return std::sqrt(e / w);
}

class BoxLowBandModels : public ::testing::TestWithParam<CoherenceKind> {};

INSTANTIATE_TEST_SUITE_P(BoxModels, BoxLowBandModels,
                         ::testing::Values(CoherenceKind::kIec, CoherenceKind::kDavenport),
                         [](const auto& param_info) {
                           return std::string(coherence_kind_name(param_info.param));
                         });

// Below cutoff 2^-1/4 the hub's u is the given series exactly (to float rounding of the box);
// v and w are not constrained.
TEST_P(BoxLowBandModels, TheHubCarriesTheGivenLowBandAndVAndWAreLeft) {
  const BoxSpec plain = spec_for(GetParam());
  const std::vector<double> given = model_low_band(plain, 1000);
  const BoxSpec spec = with_low_band(plain, given);
  const Box box = testing::make_box(spec, 3), free = testing::make_box(plain, 3);
  const float* hub = box.series(0, kHub, kHub);
  const std::vector<double> hub_u(hub, hub + kNt);
  const double error = relative_rms_error(low_pass(hub_u.data()), low_pass(given.data()));
  EXPECT_LT(error, 1e-6);  // the box's float rounding: about 1e-7
  // Without the constraint the hub's low band is another draw: the comparison can tell.
  const float* free_hub = free.series(0, kHub, kHub);
  const std::vector<double> free_u(free_hub, free_hub + kNt);
  EXPECT_GT(relative_rms_error(low_pass(free_u.data()), low_pass(given.data())), 0.5);
  for (int c = 1; c < 3; ++c)
    for (std::size_t i2 = 0; i2 < kN; ++i2)
      for (std::size_t i1 = 0; i1 < kN; ++i1)
        EXPECT_EQ(std::memcmp(box.series(c, i1, i2), free.series(c, i1, i2), kNt * sizeof(float)),
                  0);
}

// With and without the constraint (one seed: the same model draws), every point p changes by
//   Delta X_p = coh(r_p, n) (L - (1 - w_H) X_h),
// the hub's change times p's coherence with it: the kriged share. So a far point (small
// coherence) barely moves, and above the crossover nothing does.
TEST_P(BoxLowBandModels, EveryPointMovesByItsCoherenceWithTheHub) {
  const BoxSpec plain = spec_for(GetParam());
  const std::vector<double> given = model_low_band(plain, 1001);
  const BoxSpec spec = with_low_band(plain, given);
  const BoxSpectra x(testing::make_box(spec, 5), 0), x0(testing::make_box(plain, 5), 0);
  const std::vector<std::complex<double>> l = fourier(given.data());
  const std::complex<double>* hub0 = x0.at(kHub, kHub);
  // From 0.125 Hz up the far corner's coherence with the hub is below 0.1 (Davenport 0.094,
  // IEC 0.059), so there its change is below 0.1^2 of the hub's.
  constexpr double kUpperLowHz = 0.125;
  std::vector<std::complex<double>> hub_change(x.bins());
  double hub_energy = 0, hub_upper = 0;
  for (std::size_t k = 1; k < x.bins(); ++k) {
    const double n = x.bin_hz(k);
    const double w_high = crossover_high_weight(n, kCutoffHz, Crossover::kCosineHalfOctave);
    hub_change[k] = w_high >= 1.0 ? 0.0 : l[k] - (1.0 - w_high) * hub0[k];
    hub_energy += std::norm(hub_change[k]);
    if (n >= kUpperLowHz) hub_upper += std::norm(hub_change[k]);
  }
  double near_energy = 0, far_energy = 0, far_upper = 0;
  for (std::size_t i2 = 0; i2 < kN; ++i2)
    for (std::size_t i1 = 0; i1 < kN; ++i1) {
      const double r =
          kSpacingM * std::hypot(static_cast<double>(i1) - kHub, static_cast<double>(i2) - kHub);
      double error = 0, energy = 0, upper = 0;
      for (std::size_t k = 1; k < x.bins(); ++k) {
        const double n = x.bin_hz(k);
        const double coh =
            coherence(spec.coherence[0], 0, r, n, spec.hub_speed_ms, spec.hub_height_m);
        const std::complex<double> change = x.at(i1, i2)[k] - x0.at(i1, i2)[k];
        error += std::norm(change - coh * hub_change[k]);
        energy += std::norm(change);
        if (n >= kUpperLowHz) upper += std::norm(change);
        if (n >= kHighBottomHz) {
          EXPECT_LT(std::abs(change), 1e-6 * std::sqrt(hub_energy)) << i1 << ", " << i2;
        }
      }
      // Float rounding of the two boxes: 6e-8 of their rms, against the hub's change.
      EXPECT_LT(std::sqrt(error / hub_energy), 1e-5) << "point " << i1 << ", " << i2;
      if (i1 == kHub + 1 && i2 == kHub) near_energy = energy;
      if (i1 == 0 && i2 == 0) far_energy = energy, far_upper = upper;
    }
  // The far corner (28 m) moves less than a neighbour (5 m), which moves less than the hub; and
  // where its coherence is small it barely moves.
  EXPECT_LT(far_energy, near_energy);
  EXPECT_LT(near_energy, hub_energy);
  EXPECT_LT(far_upper, 0.1 * 0.1 * hub_upper);
}

// When the given series is a draw of the model, the constrained box is a conditional draw of it:
// in octave bands below the crossover a point's co-coherence with the hub is the model's
// coherence at its distance (PSD-weighted over the band's bins), and its low-band power is the
// model's. The bias allowance is box_coherence_test.cpp's, rho (1 - rho^2) / (2 m).
TEST_P(BoxLowBandModels, PointsFollowTheHubWithTheirCoherenceInTheLowBand) {
  const BoxSpec plain = spec_for(GetParam());
  const double df = 1.0 / (kNt * kDt);
  const auto bands = testing::octaves(4 * df, kLowTopHz);
  ASSERT_EQ(bands.size(), 5u);
  struct Point {
    std::size_t i1, i2;
  };
  const Point points[] = {{kHub + 1, kHub}, {kHub, kHub + 1}, {kHub + 2, kHub + 1}, {0, 0}};
  constexpr std::size_t kPoints = std::size(points);
  std::vector<SeedSpread> coh(kPoints * bands.size()), power(kPoints * bands.size());
  for (std::size_t seed = 1; seed <= kSeeds; ++seed) {
    const BoxSpec spec = with_low_band(plain, model_low_band(plain, 1000 + seed));
    const BoxSpectra x(testing::make_box(spec, seed), 0);
    const std::complex<double>* hub = x.at(kHub, kHub);
    for (std::size_t p = 0; p < kPoints; ++p) {
      const std::complex<double>* y = x.at(points[p].i1, points[p].i2);
      for (std::size_t b = 0; b < bands.size(); ++b) {
        double cross = 0, aa = 0, bb = 0, model = 0;
        for (std::size_t k = 1; k < x.bins(); ++k) {
          const double n = x.bin_hz(k);
          if (n < bands[b].low_hz || n >= bands[b].high_hz) continue;
          cross += (y[k] * std::conj(hub[k])).real();
          aa += std::norm(y[k]);
          bb += std::norm(hub[k]);
          model += plain.psd[0](n) * df / 2.0;  // E|X_k|^2
        }
        coh[p * bands.size() + b].values.push_back(cross / std::sqrt(aa * bb));
        power[p * bands.size() + b].values.push_back(aa / model);
      }
    }
  }
  for (std::size_t p = 0; p < kPoints; ++p) {
    const double r = kSpacingM * std::hypot(static_cast<double>(points[p].i1) - kHub,
                                            static_cast<double>(points[p].i2) - kHub);
    for (std::size_t b = 0; b < bands.size(); ++b) {
      double num = 0, den = 0, den2 = 0;
      for (std::size_t k = 1; k <= kNt / 2; ++k) {
        const double n = df * static_cast<double>(k);
        if (n < bands[b].low_hz || n >= bands[b].high_hz) continue;
        const double s = plain.psd[0](n);
        num += s * coherence(plain.coherence[0], 0, r, n, plain.hub_speed_ms, plain.hub_height_m);
        den += s;
        den2 += s * s;
      }
      const double rho = num / den, bias = rho * (1 - rho * rho) / (2 * den * den / den2);
      const SeedSpread& c = coh[p * bands.size() + b];
      const SeedSpread& w = power[p * bands.size() + b];
      const std::string where = "at " + std::to_string(r) + " m, [" +
                                std::to_string(bands[b].low_hz) + ", " +
                                std::to_string(bands[b].high_hz) + ") Hz";
      // Spreads small enough to tell a weight of coh from coh^2 or 1 (1 gives the far corner
      // three times the model's power).
      EXPECT_LT(c.standard_error(), 0.08) << where;
      EXPECT_LT(w.standard_error(), 0.15) << where;
      EXPECT_NEAR(c.mean(), rho, kStandardErrors * c.standard_error() + bias) << where;
      EXPECT_NEAR(w.mean(), 1.0, kStandardErrors * w.standard_error()) << where;
    }
  }
}

}  // namespace
}  // namespace windlog::wind
