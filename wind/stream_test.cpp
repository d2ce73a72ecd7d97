#include "wind/stream.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <new>
#include <numbers>
#include <numeric>
#include <string>
#include <utility>
#include <vector>

#include "wind/paper_cases.hpp"
#include "wind/psd.hpp"
#include "wind/spectral_test_support.hpp"
#include "wind/synthesis.hpp"

// Counts heap allocations so the test can check that next() does not allocate. GCC flags free()
// in a replaced operator delete as mismatched once inlined; the pairing here is deliberate.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
namespace {
std::atomic<std::size_t> g_allocations{0};
}
void* operator new(std::size_t n) {
  ++g_allocations;
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}
#pragma GCC diagnostic pop

namespace windlog::wind {
namespace {

constexpr double kDt = 0.05;               // 20 Hz render rate
constexpr double kLowcutHz = 0.1;          // the daemon's live low band sits below this
constexpr double kOctaveTolerance = 0.10;  // required: a long stream keeps the PSD within 10 %

SpectrumModel case1_u() {
  return paper_case_model(*paper_case_by_name("case1"));
}

SpectrumModel case1_v() {
  SpectrumModel m = case1_u();
  m.kind = ModelKind::kKaimalV;
  return m;
}

// The coherence the parameterised tests run with: every guarantee of the independent stream
// (PSD, seams, request sizes, hop, variance, swaps, no allocation) must hold with it too.
CoherenceKind g_coherence = CoherenceKind::kNone;

StreamGenerator::Config config(std::size_t points, std::uint64_t seed = 1) {
  StreamGenerator::Config c;
  c.coherence.kind = g_coherence;
  c.spacing_m = 0.5;
  c.points = points;
  c.dt_s = kDt;
  c.block_samples = StreamGenerator::recommended_block_samples(kDt, kLowcutHz);
  c.seed = seed;
  c.lowcut_hz = kLowcutHz;
  c.crossover = Crossover::kButterworth2;
  return c;
}

// Runs the generator for `samples` steps and returns each point's u (or v) series.
std::vector<std::vector<double>> run(StreamGenerator& g, std::size_t samples, bool want_v) {
  const std::size_t points = g.config().points;
  std::vector<std::vector<double>> series(points, std::vector<double>(samples));
  constexpr std::size_t kChunk = 333;  // deliberately not a divisor of the block length
  std::vector<float> u(kChunk * points), v(kChunk * points);
  for (std::size_t k = 0; k < samples; k += kChunk) {
    const std::size_t n = std::min(kChunk, samples - k);
    EXPECT_TRUE(g.next(n, std::span(u).first(n * points), std::span(v).first(n * points)));
    const std::vector<float>& src = want_v ? v : u;
    for (std::size_t j = 0; j < n; ++j)
      for (std::size_t p = 0; p < points; ++p)
        series[p][k + j] = static_cast<double>(src[j * points + p]);
  }
  return series;
}

class StreamTest : public ::testing::TestWithParam<CoherenceKind> {
 protected:
  void SetUp() override { g_coherence = GetParam(); }
  void TearDown() override { g_coherence = CoherenceKind::kNone; }
};

INSTANTIATE_TEST_SUITE_P(Coherence, StreamTest,
                         ::testing::Values(CoherenceKind::kNone, CoherenceKind::kDavenport,
                                           CoherenceKind::kIec),
                         [](const auto& param_info) {
                           return std::string(coherence_kind_name(param_info.param));
                         });

TEST(Stream, RecommendedBlockResolvesTheCutoff) {
  EXPECT_EQ(StreamGenerator::recommended_block_samples(kDt, 0.0), 8192u);
  // Filter span (half the block) >= 8 cut-off periods.
  const std::size_t n = StreamGenerator::recommended_block_samples(kDt, kLowcutHz);
  EXPECT_GE(static_cast<double>(n) / 2 * kDt, 8.0 / kLowcutHz);  // n is even: same value
  EXPECT_EQ(n & (n - 1), 0u);
}

TEST_P(StreamTest, LongStreamKeepsTheModelPsdInEveryOctave) {
  auto g = StreamGenerator::create(config(4), case1_u(), case1_v());
  ASSERT_TRUE(g);
  constexpr std::size_t kSegment = 4096;
  constexpr std::size_t kSamples = kSegment * 96;  // 96 segments of 205 s, ~190 blocks
  const SpectrumModel models[2] = {case1_u(), case1_v()};
  for (int comp = 0; comp < 2; ++comp) {
    const auto series = run(*g, kSamples, comp == 1);
    Periodogram welch(kSegment, /*hann=*/true);
    testing::PsdAverage avg;
    for (const auto& s : series)
      for (std::size_t at = 0; at + kSegment <= s.size(); at += kSegment)
        avg.add(welch.compute(std::span(s).subspan(at, kSegment), kDt));
    const auto mean = avg.mean();
    auto target = [&](double n) {
      const double w = crossover_high_weight(n, kLowcutHz, Crossover::kButterworth2);
      return models[comp].psd(n) * w * w;
    };
    // From the cut-off (where the high band is half power) to the 10 Hz Nyquist.
    const auto bands = testing::octave_bands(avg.freq_hz, mean, avg.df_hz, kLowcutHz, 10.0, target);
    ASSERT_EQ(bands.size(), 6u);
    for (const auto& b : bands) {
      EXPECT_NEAR(b.measured / b.expected, 1.0, kOctaveTolerance)
          << (comp ? "v" : "u") << " octave [" << b.low_hz << ", " << b.high_hz << ") Hz";
    }
  }
}

// Variance of increments x[k+1] - x[k] at block joins (k + 1 a multiple of `block`) against
// inside blocks, as a ratio.
double join_increment_ratio(const std::vector<std::vector<double>>& series, std::size_t block) {
  double join = 0, inside = 0;
  std::size_t n_join = 0, n_inside = 0;
  for (const auto& s : series) {
    for (std::size_t k = 0; k + 1 < s.size(); ++k) {
      const double d = s[k + 1] - s[k];
      if ((k + 1) % block == 0) {
        join += d * d;
        ++n_join;
      } else {
        inside += d * d;
        ++n_inside;
      }
    }
  }
  return (join / static_cast<double>(n_join)) / (inside / static_cast<double>(n_inside));
}

TEST_P(StreamTest, IncrementsAtBlockJoinsAreIndistinguishableFromInsideBlocks) {
  const StreamGenerator::Config cfg = config(16, 5);
  auto g = StreamGenerator::create(cfg, case1_u(), case1_v());
  ASSERT_TRUE(g);
  const std::size_t block = cfg.block_samples / 2;  // outputs per block
  const std::size_t samples = block * 64;
  const auto series = run(*g, samples, false);
  const std::size_t blocks = samples / block;
  const double joins = static_cast<double>(series.size() * (blocks - 1));
  // The variance of a mean of J squared Gaussian increments has relative sd sqrt(2/J); 4.5 of
  // them is the tolerance (J = 1008 here: 20 %).
  const double tolerance = 4.5 * std::sqrt(2.0 / joins);
  EXPECT_NEAR(join_increment_ratio(series, block), 1.0, tolerance);

  // Negative control: the same statistic on independent IFFT blocks butted together shows the
  // seam clearly, so the check above can fail.
  SynthesisOptions opt;
  opt.samples = block;
  opt.dt_s = kDt;
  opt.lowcut_hz = kLowcutHz;
  Synthesizer synth(block);
  std::vector<std::vector<double>> naive(series.size(), std::vector<double>(samples));
  std::vector<double> piece(block);
  for (std::size_t p = 0; p < naive.size(); ++p) {
    for (std::size_t at = 0; at < samples; at += block) {
      opt.seed = p * 1000 + at;
      ASSERT_TRUE(synth.synthesize(case1_u(), opt, piece));
      std::copy(piece.begin(), piece.end(), naive[p].begin() + static_cast<std::ptrdiff_t>(at));
    }
  }
  EXPECT_GT(join_increment_ratio(naive, block), 1.0 + 3 * tolerance);
}

TEST_P(StreamTest, OutputDoesNotDependOnRequestSizesAndFollowsTheSeed) {
  auto a = StreamGenerator::create(config(3, 9), case1_u(), case1_v());
  auto b = StreamGenerator::create(config(3, 9), case1_u(), case1_v());
  auto c = StreamGenerator::create(config(3, 10), case1_u(), case1_v());
  ASSERT_TRUE(a && b && c);
  constexpr std::size_t kTotal = 9000, kPoints = 3;
  std::vector<float> ua(kTotal * kPoints), va(kTotal * kPoints), ub(ua.size()), vb(ua.size());
  ASSERT_TRUE(a->next(kTotal, ua, va));
  const std::size_t sizes[] = {1, 0, 17, 2047, 2048, 2049, 2838};
  std::size_t at = 0;
  for (std::size_t n : sizes) {
    ASSERT_TRUE(b->next(n, std::span(ub).subspan(at * kPoints, n * kPoints),
                        std::span(vb).subspan(at * kPoints, n * kPoints)));
    at += n;
  }
  ASSERT_EQ(at, kTotal);
  EXPECT_EQ(ua, ub);
  EXPECT_EQ(va, vb);
  EXPECT_EQ(a->samples_emitted(), kTotal);
  std::vector<float> uc(ua.size()), vc(ua.size());
  ASSERT_TRUE(c->next(kTotal, uc, vc));
  EXPECT_NE(ua, uc);
}

TEST_P(StreamTest, TheHopChangesNothingButTheTransformSizes) {
  // The output is one linear convolution of the same noise with the same taps, whatever the
  // hop: only float rounding may differ. Across several blocks and a model swap.
  constexpr std::size_t kTotal = 9000, kPoints = 3, kSwapAt = 3000;
  SpectrumModel fast = case1_u();
  fast.kind = ModelKind::kKaimalU;
  fast.mean_speed_ms = 12.0;
  fast.ustar_ms = 0.9;
  auto run_with_hop = [&](std::size_t hop) {
    StreamGenerator::Config cfg = config(kPoints, 9);
    cfg.hop_samples = hop;
    auto g = StreamGenerator::create(cfg, case1_u(), case1_v());
    EXPECT_TRUE(g);
    std::vector<float> u(kTotal * kPoints), v(u.size());
    EXPECT_TRUE(g->next(kSwapAt, std::span(u).first(kSwapAt * kPoints),
                        std::span(v).first(kSwapAt * kPoints)));
    EXPECT_TRUE(g->set_models(fast, case1_v(), 20.0));
    EXPECT_TRUE(g->next(kTotal - kSwapAt, std::span(u).subspan(kSwapAt * kPoints),
                        std::span(v).subspan(kSwapAt * kPoints)));
    return std::pair(u, v);
  };
  const auto reference = run_with_hop(0);  // block_samples / 2 = 2048
  constexpr float kRounding = 1e-5f;       // m/s; the values are O(1 m/s)
  for (std::size_t hop : {std::size_t{256}, std::size_t{1000}}) {
    const auto [u, v] = run_with_hop(hop);
    std::size_t differ = 0;
    for (std::size_t i = 0; i < u.size(); ++i) {
      differ += std::abs(u[i] - reference.first[i]) > kRounding;
      differ += std::abs(v[i] - reference.second[i]) > kRounding;
    }
    EXPECT_EQ(differ, 0u) << "hop " << hop;
  }
}

TEST_P(StreamTest, SampleVarianceConvergesToTheFilterVariance) {
  auto g = StreamGenerator::create(config(8, 3), case1_u(), case1_v());
  ASSERT_TRUE(g);
  const auto series = run(*g, 40000, false);
  double s = 0, n = 0;
  for (const auto& x : series)
    for (double v : x) s += v * v, n += 1;
  // 8 points x 2000 s of a process with ~1 s correlation: ~2 % scatter.
  constexpr double kVarianceTolerance = 0.08;
  EXPECT_NEAR(s / n / g->u_variance(), 1.0, kVarianceTolerance);
  // And the filter variance is the model's high band, within the FIR's resolution.
  const SpectrumModel m = case1_u();
  double band = 0;
  // A geometric sweep: its exact point count does not matter.
  // NOLINTNEXTLINE(clang-analyzer-security.FloatLoopCounter)
  for (double f = 1e-4; f < 10.0; f *= 1.001) {
    const double w = crossover_high_weight(f, kLowcutHz, Crossover::kButterworth2);
    band += m.psd(f) * w * w * f * std::log(1.001);
  }
  EXPECT_NEAR(g->u_variance() / band, 1.0, 0.05);
}

TEST_P(StreamTest, SwappingToTheSameModelChangesNothing) {
  auto a = StreamGenerator::create(config(2, 4), case1_u(), case1_v());
  auto b = StreamGenerator::create(config(2, 4), case1_u(), case1_v());
  ASSERT_TRUE(a && b);
  std::vector<float> ua(2 * 3000), va(ua.size()), ub(ua.size()), vb(ua.size());
  ASSERT_TRUE(a->next(1000, std::span(ua).first(2000), std::span(va).first(2000)));
  ASSERT_TRUE(b->next(1000, std::span(ub).first(2000), std::span(vb).first(2000)));
  ASSERT_TRUE(b->set_models(case1_u(), case1_v(), 50.0));
  EXPECT_TRUE(b->swapping());
  ASSERT_TRUE(a->next(2000, std::span(ua).subspan(2000), std::span(va).subspan(2000)));
  ASSERT_TRUE(b->next(2000, std::span(ub).subspan(2000), std::span(vb).subspan(2000)));
  EXPECT_FALSE(b->swapping());  // 50 s = 1000 samples < 2000
  constexpr float kBlendRounding = 1e-5f;
  for (std::size_t i = 0; i < ua.size(); ++i) EXPECT_NEAR(ua[i], ub[i], kBlendRounding) << i;
}

TEST(Stream, ModelSwapKeepsTheEnsembleVarianceOnTheBlend) {
  // Old and new spectra are far apart (case 1 vs a Kaimal u at 12 m/s: little overlap), so an
  // unnormalised blend would dip towards (1-a)^2 + a^2 of the variance mid-swap.
  constexpr std::size_t kPoints = 256;
  auto g = StreamGenerator::create(config(kPoints, 21), case1_u(), case1_v());
  ASSERT_TRUE(g);
  SpectrumModel fast = case1_u();
  fast.kind = ModelKind::kKaimalU;
  fast.mean_speed_ms = 12.0;
  fast.ustar_ms = 0.9;
  std::vector<float> u(kPoints * 400), v(u.size());
  ASSERT_TRUE(g->next(400, u, v));
  const double var_old = g->u_variance();
  constexpr double kCrossfadeS = 40.0;
  ASSERT_TRUE(g->set_models(fast, case1_v(), kCrossfadeS));
  const auto steps = static_cast<std::size_t>(kCrossfadeS / kDt);
  std::vector<float> su(kPoints * steps), sv(su.size());
  ASSERT_TRUE(g->next(steps, su, sv));
  EXPECT_FALSE(g->swapping());
  const double var_new = g->u_variance();
  ASSERT_GT(var_new, 2 * var_old);  // a real change of level
  // Windows of 40 steps x 256 points; the window's ensemble variance against the blend target.
  constexpr std::size_t kWindow = 40;
  constexpr double kWindowTolerance = 0.15;
  for (std::size_t w = 0; w + kWindow <= steps; w += kWindow) {
    double s = 0;
    for (std::size_t k = w; k < w + kWindow; ++k)
      for (std::size_t p = 0; p < kPoints; ++p) {
        const auto x = static_cast<double>(su[k * kPoints + p]);
        s += x * x;
      }
    const double measured = s / (kWindow * kPoints);
    const double t = (static_cast<double>(w) + kWindow / 2.0) / static_cast<double>(steps);
    const double a = std::pow(std::sin(0.5 * std::numbers::pi * t), 2);
    const double target = (1 - a) * var_old + a * var_new;
    EXPECT_NEAR(measured / target, 1.0, kWindowTolerance) << "window at " << w;
  }
}

TEST_P(StreamTest, NextDoesNotAllocateInSteadyState) {
  auto g = StreamGenerator::create(config(8), case1_u(), case1_v());
  ASSERT_TRUE(g);
  std::vector<float> u(8 * 500), v(u.size());
  ASSERT_TRUE(g->next(500, u, v));
  ASSERT_TRUE(g->set_models(case1_u(), case1_v(), 30.0));  // allocation allowed here
  const std::size_t before = g_allocations.load();
  for (int i = 0; i < 40; ++i) ASSERT_TRUE(g->next(500, u, v));  // crosses blocks and the swap
  EXPECT_EQ(g_allocations.load(), before);
}

TEST(Stream, RejectsBadConfigurationAndSpans) {
  StreamGenerator::Config c = config(4);
  c.block_samples = 1000;
  EXPECT_EQ(StreamGenerator::create(c, case1_u(), case1_v()).error().code,
            SynthesisErrc::kInvalidLength);
  c = config(4);
  c.hop_samples = c.block_samples / 2 + 1;
  EXPECT_EQ(StreamGenerator::create(c, case1_u(), case1_v()).error().code,
            SynthesisErrc::kInvalidLength);
  c = config(0);
  EXPECT_FALSE(StreamGenerator::create(c, case1_u(), case1_v()));
  c = config(4);
  c.dt_s = 0;
  EXPECT_EQ(StreamGenerator::create(c, case1_u(), case1_v()).error().code,
            SynthesisErrc::kInvalidTimeStep);
  c = config(4);
  c.lowcut_hz = 11.0;
  EXPECT_EQ(StreamGenerator::create(c, case1_u(), case1_v()).error().code,
            SynthesisErrc::kInvalidCutoff);
  SpectrumModel bad = case1_u();
  bad.height_m = 0;
  EXPECT_EQ(StreamGenerator::create(config(4), bad, case1_v()).error().code,
            SynthesisErrc::kInvalidModel);
  auto g = StreamGenerator::create(config(4), case1_u(), case1_v());
  ASSERT_TRUE(g);
  std::vector<float> u(7), v(8);
  EXPECT_EQ(g->next(2, u, v).error().code, SynthesisErrc::kSizeMismatch);
  EXPECT_EQ(g->samples_emitted(), 0u);
  EXPECT_FALSE(g->set_models(bad, case1_v(), 1.0));
}

}  // namespace
}  // namespace windlog::wind
