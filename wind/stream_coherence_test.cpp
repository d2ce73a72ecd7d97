// The coherent stream (wind/stream.hpp with Config::coherence): a long stream's sample
// coherence matches the model at 1, 2, 4 and 8 spacings in octave bands, and a model swap keeps
// it (the same coherence through a fade between spectra at one mean speed) or moves it to the
// new model's (a new mean speed). The stream's other guarantees are the parameterised cases of
// stream_test.cpp.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <vector>

#include "wind/coherence_test_support.hpp"
#include "wind/paper_cases.hpp"
#include "wind/stream.hpp"

namespace windlog::wind {
namespace {

constexpr double kDt = 0.05;
constexpr double kLowcutHz = 0.1;
constexpr double kSpacingM = 0.5;
constexpr std::size_t kPoints = 16;
constexpr std::size_t kSegment = 1024;  // Welch segments of 51 s
constexpr std::size_t kSeeds = 8;
constexpr double kStandardErrors = 4.0;  // of the seed mean, as in field_coherence_test.cpp
constexpr double kMaxStandardError = 0.05;
constexpr std::size_t kSeparations[] = {1, 2, 4, 8};

SpectrumModel case1(ModelKind kind) {
  return paper_case_model(*paper_case_by_name("case1"), kind);
}

StreamGenerator::Config config(std::uint64_t seed) {
  StreamGenerator::Config c;
  c.points = kPoints;
  c.dt_s = kDt;
  c.block_samples = StreamGenerator::recommended_block_samples(kDt, kLowcutHz);
  c.seed = seed;
  c.lowcut_hz = kLowcutHz;
  c.coherence.kind = CoherenceKind::kDavenport;
  c.spacing_m = kSpacingM;
  return c;
}

std::vector<std::vector<double>> take(StreamGenerator& g, std::size_t samples, bool want_v) {
  std::vector<float> u(samples * kPoints), v(u.size());
  EXPECT_TRUE(g.next(samples, u, v));
  std::vector<std::vector<double>> out(kPoints, std::vector<double>(samples));
  const std::vector<float>& src = want_v ? v : u;
  for (std::size_t k = 0; k < samples; ++k)
    for (std::size_t p = 0; p < kPoints; ++p) out[p][k] = static_cast<double>(src[k * kPoints + p]);
  return out;
}

// Per seed, the coherence of every (separation, band) of one component; then each against the
// model's band-weighted coherence at mean speed `mean_ms`, PSD weights from `psd`.
struct CoherenceCheck {
  std::vector<testing::Band> bands = testing::octaves(2 * kLowcutHz, 0.5 / kDt);
  std::vector<testing::SeedSpread> spread = std::vector<testing::SeedSpread>(4 * bands.size());

  void add(const std::vector<std::vector<double>>& series) {
    const testing::LineSpectra spectra(series, kDt, kSegment, true);
    for (std::size_t s = 0; s < 4; ++s)
      for (std::size_t b = 0; b < bands.size(); ++b)
        spread[s * bands.size() + b].values.push_back(
            spectra.coherence(kSeparations[s], bands[b], false));
  }

  void expect_model(int component, double decay, double mean_ms,
                    const std::function<double(double)>& psd, const char* what) const {
    const testing::LineSpectra grid({std::vector<double>(kSegment)}, kDt, kSegment, true);
    const CoherenceModel model{CoherenceKind::kDavenport, decay, decay};
    for (std::size_t s = 0; s < 4; ++s) {
      const double d = static_cast<double>(kSeparations[s]) * kSpacingM;
      for (std::size_t b = 0; b < bands.size(); ++b) {
        const double expected = grid.expected(bands[b], psd, [&](double n) {
          return coherence(model, component, d, n, mean_ms, 3.0);
        });
        const testing::SeedSpread& sp = spread[s * bands.size() + b];
        EXPECT_LT(sp.standard_error(), kMaxStandardError);
        EXPECT_NEAR(sp.mean(), expected, kStandardErrors * sp.standard_error())
            << what << " at " << d << " m, [" << bands[b].low_hz << ", " << bands[b].high_hz
            << ") Hz";
      }
    }
  }
};

std::function<double(double)> high_band(const SpectrumModel& m) {
  return [m](double n) {
    const double w = crossover_high_weight(n, kLowcutHz, Crossover::kButterworth2);
    return m.psd(n) * w * w;
  };
}

TEST(StreamCoherence, LongStreamMatchesTheModelAtOneToEightSpacings) {
  const SpectrumModel u = case1(ModelKind::kOlesen), v = case1(ModelKind::kKaimalV);
  CoherenceCheck cu, cv;
  for (std::size_t seed = 0; seed < kSeeds; ++seed) {
    for (int c = 0; c < 2; ++c) {
      auto g = StreamGenerator::create(config(500 + seed), u, v);
      ASSERT_TRUE(g);
      (c == 0 ? cu : cv).add(take(*g, 32 * kSegment, c == 1));
    }
  }
  ASSERT_EQ(cu.bands.size(), 5u);
  cu.expect_model(0, kDefaultDavenportDecayU, u.mean_speed_ms, high_band(u), "u");
  cv.expect_model(1, kDefaultDavenportDecayV, u.mean_speed_ms, high_band(v), "v");
}

TEST(StreamCoherence, AModelSwapKeepsTheCoherenceOrMovesItToTheNewModel) {
  const SpectrumModel u = case1(ModelKind::kOlesen), v = case1(ModelKind::kKaimalV);
  // Same mean speed, another spectrum: the coherence is the same function of n throughout the
  // fade. Then a faster wind: afterwards the coherence is the new U's (higher: n d / U smaller).
  SpectrumModel other = u;
  other.kind = ModelKind::kKaimalU;
  other.ustar_ms *= 1.6;
  SpectrumModel fast = u;
  fast.mean_speed_ms = 2.5 * u.mean_speed_ms;
  SpectrumModel fast_v = v;
  fast_v.mean_speed_ms = fast.mean_speed_ms;
  const std::size_t fade = 16 * kSegment;
  CoherenceCheck during, after;
  for (std::size_t seed = 0; seed < kSeeds; ++seed) {
    auto g = StreamGenerator::create(config(700 + seed), u, v);
    ASSERT_TRUE(g);
    take(*g, 2 * kSegment, false);
    ASSERT_TRUE(g->set_models(other, v, static_cast<double>(fade) * kDt));
    during.add(take(*g, fade, false));
    ASSERT_TRUE(g->set_models(fast, fast_v, 0.0));
    take(*g, 4096, false);  // the old filter's memory (its span) is gone
    after.add(take(*g, 16 * kSegment, false));
  }
  const auto mix = [&](double n) { return 0.5 * (high_band(u)(n) + high_band(other)(n)); };
  during.expect_model(0, kDefaultDavenportDecayU, u.mean_speed_ms, mix, "during the fade");
  after.expect_model(0, kDefaultDavenportDecayU, fast.mean_speed_ms, high_band(fast),
                     "after the swap to the faster wind");
}

// Swaps requested faster than they fade: each is frozen into the blend until the blend would
// grow past detail::kMaxBankTerms models, then the newest waits for the running fade to end.
// Either way the output stays continuous: no increment stands out from the stream's own.
TEST(StreamCoherence, SwapsFasterThanTheyFadeKeepTheOutputContinuous) {
  const SpectrumModel u = case1(ModelKind::kOlesen), v = case1(ModelKind::kKaimalV);
  auto g = StreamGenerator::create(config(31), u, v);
  ASSERT_TRUE(g);
  std::vector<float> su(kPoints * 10), sv(su.size());
  std::vector<double> increments;
  float last = 0;
  bool first = true;
  auto run = [&](std::size_t steps) {
    for (std::size_t i = 0; i < steps; i += 10) {
      ASSERT_TRUE(g->next(10, su, sv));
      for (std::size_t k = 0; k < 10; ++k) {
        if (!first) increments.push_back(std::fabs(static_cast<double>(su[k * kPoints] - last)));
        last = su[k * kPoints];
        first = false;
      }
    }
  };
  run(200);
  constexpr int kSwaps = 12;  // beyond kMaxBankTerms: some must wait
  for (int i = 0; i < kSwaps; ++i) {
    SpectrumModel m = u;
    m.mean_speed_ms = u.mean_speed_ms * (i % 2 == 0 ? 1.5 : 0.8);
    m.ustar_ms = u.ustar_ms * (i % 2 == 0 ? 3.0 : 0.3);
    SpectrumModel mv = v;
    mv.mean_speed_ms = m.mean_speed_ms;
    mv.ustar_ms = m.ustar_ms;
    ASSERT_TRUE(g->set_models(m, mv, 20.0));  // 400 steps, requests 150 steps apart
    run(150);
  }
  EXPECT_TRUE(g->swapping());
  run(1000);  // the running fade, then the waiting one
  EXPECT_FALSE(g->swapping());
  // Each increment against the rms of its 100 neighbours: the level changes a lot between
  // these models, so only the local scale says what a normal increment is. A Gaussian increment
  // beyond 6 local sds has a chance of 2e-9; a jump between two different fields is of the
  // order of the field's sd, ~10 times the increment's at 20 Hz.
  constexpr std::size_t kHalfWindow = 50;
  double worst = 0;
  for (std::size_t k = kHalfWindow; k + kHalfWindow < increments.size(); ++k) {
    double ss = 0;
    for (std::size_t j = k - kHalfWindow; j <= k + kHalfWindow; ++j)
      if (j != k) ss += increments[j] * increments[j];
    worst = std::max(worst, increments[k] / std::sqrt(ss / (2 * kHalfWindow)));
  }
  EXPECT_LT(worst, 6.0);
}

}  // namespace
}  // namespace windlog::wind
