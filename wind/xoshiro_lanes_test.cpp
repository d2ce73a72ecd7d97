// The vector xoshiro256++ lanes (wind/xoshiro_lanes.hpp): every implementation gives Rng's
// words lane by lane, and pick_fast_block takes the forced or widest kernel the CPU runs.
#include "wind/xoshiro_lanes.hpp"

#include <gtest/gtest.h>

#include <cstdint>

#include "wind/lane_normals.hpp"
#include "wind/rng.hpp"
#include "wind/simd.hpp"

namespace windlog::wind {
namespace {

// Lane l of the vector lanes must be Rng (wind/rng.hpp) from the same four state words: each
// lane's state is that of Rng(seed + l) (splitmix64 of the seed, as Rng's constructor fills it).
void lane_states(std::uint64_t seed, std::uint64_t* state) {
  for (std::size_t l = 0; l < detail::kXoshiroLanes; ++l) {
    std::uint64_t sm = seed + l;
    for (std::size_t w = 0; w < 4; ++w) state[w * detail::kXoshiroLanes + l] = splitmix64(sm);
  }
}

constexpr std::size_t kLaneSteps = 1000;

// words[8 * step + l]: lane l's output at that step, from the portable lanes.
void portable_lane_words(std::uint64_t* state, std::uint64_t* words) {
  detail::XoshiroLanes x;
  x.load(state);
  for (std::size_t step = 0; step < kLaneSteps; ++step) {
    detail::U64x8 result;
    x.next(result);
    std::memcpy(words + detail::kXoshiroLanes * step, &result, sizeof result);
  }
  x.store(state);
}

#if WINDLOG_AVX512_INTRINSICS
__attribute__((target("avx2"))) void avx2_lane_words(std::uint64_t* state, std::uint64_t* words) {
  detail::XoshiroLanesAvx2 x;
  x.load(state);
  for (std::size_t step = 0; step < kLaneSteps; ++step) {
    __m256i result[2];
    x.next(result);
    for (std::size_t h = 0; h < 2; ++h)
      _mm256_storeu_si256(reinterpret_cast<__m256i*>(words + detail::kXoshiroLanes * step + 4 * h),
                          result[h]);
  }
  x.store(state);
}

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
__attribute__((target("avx512f"))) void avx512_lane_words(std::uint64_t* state,
                                                          std::uint64_t* words) {
  detail::XoshiroLanesAvx512 x;
  x.load(state);
  for (std::size_t step = 0; step < kLaneSteps; ++step)
    _mm512_storeu_si512(words + detail::kXoshiroLanes * step, x.next());
  x.store(state);
}
#pragma GCC diagnostic pop
#endif

using LaneWords = void (*)(std::uint64_t*, std::uint64_t*);

// `lanes` gives Rng's words in every lane, and leaves the state where the portable lanes do.
void expect_lanes_match_rng(LaneWords lanes) {
  constexpr std::size_t kStateWords = 4 * detail::kXoshiroLanes;
  for (std::uint64_t seed : {0ULL, 42ULL, 0xfedcba9876543210ULL}) {
    std::uint64_t state[kStateWords], portable_state[kStateWords];
    lane_states(seed, state);
    lane_states(seed, portable_state);
    std::vector<std::uint64_t> words(detail::kXoshiroLanes * kLaneSteps);
    std::vector<std::uint64_t> portable_words(words.size());
    lanes(state, words.data());
    portable_lane_words(portable_state, portable_words.data());
    EXPECT_EQ(words, portable_words) << "seed " << seed;
    EXPECT_TRUE(std::equal(state, state + kStateWords, portable_state)) << "seed " << seed;
    for (std::size_t l = 0; l < detail::kXoshiroLanes; ++l) {
      Rng reference(seed + l);
      for (std::size_t step = 0; step < kLaneSteps; ++step)
        ASSERT_EQ(words[detail::kXoshiroLanes * step + l], reference.next_u64())
            << "seed " << seed << ", lane " << l << ", step " << step;
    }
  }
}

TEST(XoshiroLanes, PortableLanesAreRngsXoshiro256PlusPlus) {
  expect_lanes_match_rng(portable_lane_words);
}

TEST(XoshiroLanes, Avx2LanesGiveThePortableWords) {
#if WINDLOG_AVX512_INTRINSICS
  if (!detail::cpu_has_avx2()) GTEST_SKIP() << "no AVX2 on this CPU";
  expect_lanes_match_rng(avx2_lane_words);
#else
  GTEST_SKIP() << "the intrinsic paths are not compiled in this build";
#endif
}

TEST(XoshiroLanes, Avx512LanesGiveThePortableWords) {
#if WINDLOG_AVX512_INTRINSICS
  if (!detail::cpu_has_avx512f()) GTEST_SKIP() << "no AVX-512F on this CPU";
  expect_lanes_match_rng(avx512_lane_words);
#else
  GTEST_SKIP() << "the intrinsic paths are not compiled in this build";
#endif
}

int kernel_generic() {
  return 0;
}
int kernel_avx2() {
  return 2;
}
int kernel_avx512() {
  return 512;
}

TEST(PickFastBlock, TakesTheForcedOrWidestKernelTheCpuRunsElseThePortableOne) {
  using Kernel = int (*)();
  const auto pick = [](NormalPath path, Kernel avx2, Kernel avx512) {
    return detail::pick_fast_block<Kernel>(path, kernel_generic, avx2, avx512)();
  };
  const bool has2 = detail::cpu_has_avx2(), has512 = detail::cpu_has_avx512f();
  EXPECT_EQ(pick(NormalPath::kPortable, kernel_avx2, kernel_avx512), 0);
  EXPECT_EQ(pick(NormalPath::kAvx2, kernel_avx2, kernel_avx512), has2 ? 2 : 0);
  EXPECT_EQ(pick(NormalPath::kAvx512, kernel_avx2, kernel_avx512), has512 ? 512 : 0);
  EXPECT_EQ(pick(NormalPath::kAuto, kernel_avx2, kernel_avx512), has512 ? 512 : has2 ? 2 : 0);
  // A kernel the build lacks (null) is never taken.
  EXPECT_EQ(pick(NormalPath::kAvx2, nullptr, kernel_avx512), 0);
  EXPECT_EQ(pick(NormalPath::kAvx512, kernel_avx2, nullptr), 0);
  EXPECT_EQ(pick(NormalPath::kAuto, kernel_avx2, nullptr), has2 ? 2 : 0);
  EXPECT_EQ(pick(NormalPath::kAuto, nullptr, nullptr), 0);
}

}  // namespace
}  // namespace windlog::wind
