#include "wind/rng.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <span>
#include <vector>

#include "wind/float_normal_generator.hpp"
#include "wind/normal_generator.hpp"
#include "wind/simd.hpp"
#include "wind/xoshiro_lanes.hpp"

namespace windlog::wind {
namespace {

constexpr std::size_t kMomentSamples = 1 << 21;
// Standard errors of the sample moments for N draws are sqrt(1/N), sqrt(2/N) and sqrt(24/N) for
// mean, variance and kurtosis; 5 of them bound a fixed-seed check with no flakiness.
constexpr double kSigmas = 5.0;
// Kolmogorov-Smirnov critical value at alpha = 0.001 is 1.95 / sqrt(N).
constexpr double kKsCoefficient = 1.95;

double normal_cdf(double x) {
  return 0.5 * std::erfc(-x / std::sqrt(2.0));
}

void expect_standard_normal(std::vector<double> x) {
  const auto n = static_cast<double>(x.size());
  double m1 = 0, m2 = 0, m4 = 0;
  for (double v : x) m1 += v;
  m1 /= n;
  for (double v : x) {
    const double d = (v - m1) * (v - m1);
    m2 += d;
    m4 += d * d;
  }
  m2 /= n;
  m4 /= n;
  EXPECT_LT(std::fabs(m1), kSigmas * std::sqrt(1.0 / n));
  EXPECT_LT(std::fabs(m2 - 1.0), kSigmas * std::sqrt(2.0 / n));
  EXPECT_LT(std::fabs(m4 / (m2 * m2) - 3.0), kSigmas * std::sqrt(24.0 / n));
  std::sort(x.begin(), x.end());
  double d_max = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double f = normal_cdf(x[i]);
    d_max = std::max({d_max, f - static_cast<double>(i) / n, static_cast<double>(i + 1) / n - f});
  }
  EXPECT_LT(d_max, kKsCoefficient / std::sqrt(n));
  // The tail beyond the Ziggurat's base strip (R = 3.654) must be populated at the right rate.
  const auto tail = std::count_if(x.begin(), x.end(), [](double v) { return std::fabs(v) > 3.7; });
  const double expected_tail = n * 2.0 * (1.0 - normal_cdf(3.7));
  EXPECT_NEAR(static_cast<double>(tail), expected_tail, kSigmas * std::sqrt(expected_tail));
}

TEST(Splitmix64, MatchesTheReferenceSequenceFromZero) {
  // Vigna's splitmix64.c from state 0.
  std::uint64_t state = 0;
  EXPECT_EQ(splitmix64(state), 0xe220a8397b1dcdafULL);
  EXPECT_EQ(splitmix64(state), 0x6e789e6aa1b965f4ULL);
  EXPECT_EQ(splitmix64(state), 0x06c45d188009454fULL);
}

TEST(Rng, SameSeedSameStreamDifferentSeedDifferentStream) {
  Rng a(42), b(42), c(43);
  int differ = 0;
  for (int i = 0; i < 1000; ++i) {
    const std::uint64_t x = a.next_u64();
    EXPECT_EQ(x, b.next_u64());
    differ += x != c.next_u64();
  }
  EXPECT_EQ(differ, 1000);
  Rng s0 = Rng::for_stream(7, 0), s1 = Rng::for_stream(7, 1);
  EXPECT_NE(s0.next_u64(), s1.next_u64());
}

TEST(Rng, UniformsStayInTheirIntervals) {
  Rng r(3);
  for (int i = 0; i < 100000; ++i) {
    const double u = r.uniform01();
    EXPECT_GE(u, 0.0);
    EXPECT_LT(u, 1.0);
    const double o = r.uniform_open01();
    EXPECT_GT(o, 0.0);
    EXPECT_LT(o, 1.0);
  }
}

TEST(Rng, ScalarNormalsAreStandardNormal) {
  Rng r(11);
  std::vector<double> x(kMomentSamples);
  r.fill_normal(x);
  expect_standard_normal(std::move(x));
}

TEST(NormalGenerator, BulkNormalsAreStandardNormal) {
  NormalGenerator g(12);
  std::vector<double> x(kMomentSamples);
  g.fill(x);
  expect_standard_normal(std::move(x));
}

TEST(NormalGenerator, SimdPathIsBitIdenticalToPortablePath) {
  // kAvx2 is the portable kernel here (NormalGenerator has none for AVX2); kAvx512 is it too on
  // a CPU without AVX-512F.
  for (auto path : {NormalPath::kAuto, NormalPath::kAvx2, NormalPath::kAvx512}) {
    NormalGenerator fast(5, path), portable(5, NormalGenerator::Path::kPortable);
    std::vector<double> a(100000), b(100000);
    fast.fill(a);
    portable.fill(b);
    EXPECT_EQ(a, b) << "path " << static_cast<int>(path);
  }
}

TEST(NormalGenerator, OutputDoesNotDependOnHowFillIsChunked) {
  NormalGenerator whole(9), pieces(9);
  std::vector<double> a(5000), b(5000);
  whole.fill(a);
  const std::size_t chunks[] = {1, 7, 255, 256, 257, 1000, 3224};
  std::size_t at = 0;
  for (std::size_t c : chunks) {
    pieces.fill(std::span<double>(b).subspan(at, c));
    at += c;
  }
  ASSERT_EQ(at, b.size());
  EXPECT_EQ(a, b);
  EXPECT_EQ(whole.next(), pieces.next());
}

TEST(NormalGenerator, StreamsAndSeedsDiffer) {
  auto a = NormalGenerator::for_stream(1, 0), b = NormalGenerator::for_stream(1, 1);
  auto c = NormalGenerator::for_stream(2, 0), a2 = NormalGenerator::for_stream(1, 0);
  std::vector<double> xa(256), xb(256), xc(256), xa2(256);
  a.fill(xa);
  b.fill(xb);
  c.fill(xc);
  a2.fill(xa2);
  EXPECT_EQ(xa, xa2);
  EXPECT_NE(xa, xb);
  EXPECT_NE(xa, xc);
  // Neighbouring streams must also be uncorrelated, not just different.
  double sab = 0;
  NormalGenerator p = NormalGenerator::for_stream(1, 10), q = NormalGenerator::for_stream(1, 11);
  constexpr int kN = 200000;
  for (int i = 0; i < kN; ++i) sab += p.next() * q.next();
  EXPECT_LT(std::fabs(sab / kN), kSigmas / std::sqrt(static_cast<double>(kN)));
}

}  // namespace
}  // namespace windlog::wind

namespace windlog::wind {
namespace {

TEST(NormalGenerator, ScaledPairFillEqualsFillThenScale) {
  std::vector<double> scale(2600);
  for (std::size_t k = 0; k < scale.size(); ++k) scale[k] = 0.5 + 0.001 * static_cast<double>(k);
  NormalGenerator plain(21), scaled(21);
  // Three values first, so the scaled call starts mid-block and its internal chunks split
  // (re, im) pairs (253 buffered values, then whole blocks, then a tail).
  std::vector<double> head_a(3), head_b(3), a(5196), b(5196);
  plain.fill(head_a);
  scaled.fill(head_b);
  plain.fill(a);
  for (std::size_t j = 0; j < a.size(); ++j) a[j] *= scale[j / 2];
  scaled.fill_scaled_pairs(b, scale);
  EXPECT_EQ(head_a, head_b);
  EXPECT_EQ(a, b);
}

std::vector<double> to_double(const std::vector<float>& x) {
  return std::vector<double>(x.begin(), x.end());
}

TEST(FloatNormalGenerator, BulkNormalsAreStandardNormal) {
  FloatNormalGenerator g(12);
  std::vector<float> x(2 * kMomentSamples);
  g.fill(x);
  // The tail beyond this Ziggurat's base strip (R = 4.216 with 2048 layers) is populated at the
  // right rate too: ~70 expected values of 4.2 M.
  const auto tail = std::count_if(x.begin(), x.end(), [](float v) { return std::fabs(v) > 4.3f; });
  const double expected_tail = static_cast<double>(x.size()) * 2.0 * (1.0 - normal_cdf(4.3));
  EXPECT_NEAR(static_cast<double>(tail), expected_tail, kSigmas * std::sqrt(expected_tail));
  expect_standard_normal(to_double(x));
}

// Whether this build and CPU run `path`'s FloatNormalGenerator kernel (else it falls back to the
// portable one, and comparing it with the portable path would prove nothing).
bool float_path_runs(NormalPath path) {
  switch (path) {
    case NormalPath::kAvx2:
      return detail::cpu_has_avx2();
    case NormalPath::kAvx512:
      return detail::cpu_has_avx512f();
    default:
      return true;
  }
}

// values of `fast` and `portable` (same seed) in fills of the given sizes, scaled when `scale`
// is not empty (scale[j] applies to the j-th value drawn), then one next() each: equal bits.
void expect_same_floats(FloatNormalGenerator& fast, FloatNormalGenerator& portable,
                        std::span<const std::size_t> sizes, std::span<const float> scale) {
  std::size_t at = 0;
  for (std::size_t n : sizes) {
    std::vector<float> a(n), b(n);
    if (scale.empty()) {
      fast.fill(a);
      portable.fill(b);
    } else {
      fast.fill_scaled(a, scale.subspan(at, n));
      portable.fill_scaled(b, scale.subspan(at, n));
    }
    // memcmp, not ==: the same bits (signed zeros included), not merely equal values.
    ASSERT_EQ(std::memcmp(a.data(), b.data(), n * sizeof(float)), 0)
        << "fill of " << n << " values from value " << at;
    at += n;
  }
  const float x = fast.next(), y = portable.next();
  EXPECT_EQ(std::memcmp(&x, &y, sizeof x), 0);
}

// Each vector kernel (and kAuto, whichever it picks) against the portable one: several seeds,
// unscaled and scaled, over ~1700 blocks each (some ~1000 slow-path values, in every lane),
// in fills that are whole blocks, odd sizes and block-straddling tails.
void expect_float_path_matches_portable(NormalPath path) {
  const std::size_t sizes[] = {256,  1,   3,  255,   257,  100000, 7,
                               4097, 511, 31, 65536, 2048, 13,     250001};
  std::size_t total = 0;
  for (std::size_t n : sizes) total += n;
  std::vector<float> scale(total);
  for (std::size_t j = 0; j < total; ++j) scale[j] = 0.25f + 1e-5f * static_cast<float>(j % 100003);
  scale[0] = 0.0f;
  scale[1] = -2.5f;
  for (std::uint64_t seed : {0ULL, 5ULL, 0x9e3779b97f4a7c15ULL, ~0ULL}) {
    for (bool scaled : {false, true}) {
      SCOPED_TRACE(testing::Message() << "seed " << seed << (scaled ? ", scaled" : ""));
      FloatNormalGenerator fast(seed, path), portable(seed, NormalPath::kPortable);
      expect_same_floats(fast, portable, sizes,
                         scaled ? std::span<const float>(scale) : std::span<const float>());
      auto fast_stream = FloatNormalGenerator::for_stream(seed, 3, path);
      auto portable_stream = FloatNormalGenerator::for_stream(seed, 3, NormalPath::kPortable);
      const std::size_t few[] = {4096, 77};
      expect_same_floats(fast_stream, portable_stream, few, {});
    }
  }
}

TEST(FloatNormalGenerator, AutoPathIsBitIdenticalToPortablePath) {
  expect_float_path_matches_portable(NormalPath::kAuto);
}

TEST(FloatNormalGenerator, Avx2PathIsBitIdenticalToPortablePath) {
  if (!float_path_runs(NormalPath::kAvx2)) GTEST_SKIP() << "no AVX2 kernel on this build or CPU";
  expect_float_path_matches_portable(NormalPath::kAvx2);
}

TEST(FloatNormalGenerator, Avx512PathIsBitIdenticalToPortablePath) {
  if (!float_path_runs(NormalPath::kAvx512))
    GTEST_SKIP() << "no AVX-512 kernel on this build or CPU";
  expect_float_path_matches_portable(NormalPath::kAvx512);
}

TEST(FloatNormalGenerator, OutputDoesNotDependOnHowFillIsChunked) {
  FloatNormalGenerator whole(9), pieces(9);
  std::vector<float> a(5000), b(5000);
  whole.fill(a);
  const std::size_t chunks[] = {1, 7, 255, 256, 257, 1000, 3224};
  std::size_t at = 0;
  for (std::size_t c : chunks) {
    pieces.fill(std::span<float>(b).subspan(at, c));
    at += c;
  }
  ASSERT_EQ(at, b.size());
  EXPECT_EQ(a, b);
  EXPECT_EQ(whole.next(), pieces.next());
}

TEST(FloatNormalGenerator, ScaledFillEqualsFillThenScale) {
  std::vector<float> scale(5200);
  for (std::size_t j = 0; j < scale.size(); ++j) scale[j] = 0.5f + 0.001f * static_cast<float>(j);
  FloatNormalGenerator plain(21), scaled(21);
  // Three values first, so the scaled call starts mid-block (buffered values, then whole
  // blocks scaled on the way, then a buffered tail).
  std::vector<float> head_a(3), head_b(3), a(5197), b(5197);
  plain.fill(head_a);
  scaled.fill(head_b);
  plain.fill(a);
  for (std::size_t j = 0; j < a.size(); ++j) a[j] *= scale[j];
  scaled.fill_scaled(b, scale);
  EXPECT_EQ(head_a, head_b);
  EXPECT_EQ(a, b);
}

TEST(FloatNormalGenerator, StreamsAndSeedsDifferAndAreUncorrelated) {
  auto a = FloatNormalGenerator::for_stream(1, 0), b = FloatNormalGenerator::for_stream(1, 1);
  auto c = FloatNormalGenerator::for_stream(2, 0), a2 = FloatNormalGenerator::for_stream(1, 0);
  std::vector<float> xa(256), xb(256), xc(256), xa2(256);
  a.fill(xa);
  b.fill(xb);
  c.fill(xc);
  a2.fill(xa2);
  EXPECT_EQ(xa, xa2);
  EXPECT_NE(xa, xb);
  EXPECT_NE(xa, xc);
  double sab = 0, lag = 0;
  auto p = FloatNormalGenerator::for_stream(1, 10), q = FloatNormalGenerator::for_stream(1, 11);
  constexpr int kN = 200000;
  float prev = 0.0f;
  for (int i = 0; i < kN; ++i) {
    const float x = p.next();
    sab += static_cast<double>(x) * static_cast<double>(q.next());
    // The two halves of one 64-bit word are consecutive values: they must not correlate.
    lag += static_cast<double>(x) * static_cast<double>(prev);
    prev = x;
  }
  const double bound = kSigmas / std::sqrt(static_cast<double>(kN));
  EXPECT_LT(std::fabs(sab / kN), bound);
  EXPECT_LT(std::fabs(lag / kN), bound);
}

}  // namespace
}  // namespace windlog::wind
