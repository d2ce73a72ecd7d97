// The single-precision Ziggurat of the float field path.
#include "wind/float_normal_generator.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstring>

#include "wind/rng_ziggurat.hpp"
#include "wind/simd.hpp"
#include "wind/xoshiro_lanes.hpp"

namespace windlog::wind {
namespace {

// 2048 layers: R and V solve the Ziggurat's closing condition (the top layer's area equals V)
// for this layer count, computed in double with scipy's brentq (for 256 layers the same solver
// gives Marsaglia and Tsang's R = 3.6541528853610088). The fast-path tables take 16 KB, which
// stays in L1 while a spectrum is filled.
constexpr int kLayers = 2048;
constexpr double kTailStart = 4.216370409511896;
constexpr double kLayerArea = 0.0006126065176240484;
constexpr unsigned kIndexBits = 11;
static_assert((1 << kIndexBits) == kLayers);

struct FloatTables {
  detail::ZigguratTables<kLayers> exact{kTailStart, kLayerArea};  // double: the slow path
  // The fast path's x[i] and r[i] rounded to float, side by side so that one 64-bit gather
  // fetches both: pair[i] = bits(x[i]) | bits(r[i]) << 32.
  alignas(64) std::array<std::uint64_t, kLayers> pair{};
  std::array<float, kLayers> x{}, r{};
  FloatTables() {
    for (int i = 0; i < kLayers; ++i) {
      x[i] = static_cast<float>(exact.x[i]);
      r[i] = static_cast<float>(exact.r[i]);
      pair[i] = std::bit_cast<std::uint32_t>(x[i]) |
                (static_cast<std::uint64_t>(std::bit_cast<std::uint32_t>(r[i])) << 32);
    }
  }
};

const FloatTables& tables() {
  static const FloatTables t;
  return t;
}

// u in (-1, 1) from the top 32 - kIndexBits bits (disjoint from the index bits): a float in
// [2, 4) whose mantissa is those bits followed by binary 1 0 .. 0, minus 3. The set of values is
// symmetric about 0 and excludes it.
constexpr unsigned kUniformShift = kIndexBits - 9;  // 23 mantissa bits - (32 - kIndexBits)
constexpr std::uint32_t kUniformBase = 0x40000000u | (1u << (kUniformShift - 1));
inline float signed_unit(std::uint32_t bits) {
  return std::bit_cast<float>(kUniformBase | ((bits >> kIndexBits) << kUniformShift)) - 3.0f;
}

using detail::U64x8;
constexpr std::size_t kLanes = FloatNormalGenerator::kLanes;
constexpr std::size_t kBlock = FloatNormalGenerator::kBlock;
constexpr std::size_t kWordsPerBlock = kBlock / 2;
constexpr std::size_t kPerVector = 16;  // values per lane step (8 words)

// One block's raw 32-bit draws: value 2m is the low half of word m, 2m + 1 its high half, word m
// coming from lane m % 8.
void draw_words(std::uint64_t* __restrict state, std::uint32_t* __restrict bits) {
  static_assert(kLanes == detail::kXoshiroLanes);
  detail::XoshiroLanes x;
  x.load(state);
  for (std::size_t m = 0; m < kWordsPerBlock; m += kLanes) {
    U64x8 result;
    x.next(result);
    for (std::size_t l = 0; l < kLanes; ++l) {
      bits[2 * (m + l)] = static_cast<std::uint32_t>(result[l]);
      bits[2 * (m + l) + 1] = static_cast<std::uint32_t>(result[l] >> 32);
    }
  }
  x.store(state);
}

// The fast path of one block, portable version. reject[j / 16] gets bit j % 16 set where value j
// needs the slow path. scale may be null.
void fast_block_generic(std::uint64_t* __restrict state, const FloatTables& t,
                        const float* __restrict scale, std::uint32_t* __restrict bits,
                        float* __restrict out, std::uint16_t* __restrict reject) {
  draw_words(state, bits);
  for (std::size_t j = 0; j < kBlock; j += kPerVector) {
    unsigned mask = 0;
    for (std::size_t l = 0; l < kPerVector; ++l) {
      const std::uint32_t i = bits[j + l] & (kLayers - 1);
      const float u = signed_unit(bits[j + l]);
      const float v = u * t.x[i];
      out[j + l] = scale != nullptr ? v * scale[j + l] : v;
      mask |= (std::fabs(u) < t.r[i] ? 0u : 1u) << l;
    }
    reject[j / kPerVector] = static_cast<std::uint16_t>(mask);
  }
}

#if WINDLOG_AVX512_INTRINSICS
// The same computation with AVX-512: the layer's (x, r) pair comes from one 64-bit gather per
// value, then two permutes split the pairs. The float ops (subtract, multiply, multiply by the
// scale, compare) are the portable version's single IEEE operations, so the bits agree.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
template <bool Scaled>
__attribute__((target("avx512f"))) void fast_block_avx512_impl(
    std::uint64_t* __restrict state, const FloatTables& t, const float* __restrict scale,
    std::uint32_t* __restrict bits, float* __restrict out, std::uint16_t* __restrict reject) {
  detail::XoshiroLanesAvx512 lanes;
  lanes.load(state);
  const __m512i index_mask = _mm512_set1_epi32(kLayers - 1);
  const __m512i exponent = _mm512_set1_epi32(static_cast<int>(kUniformBase));
  const __m512 three = _mm512_set1_ps(3.0f);
  const __m512i abs_mask = _mm512_set1_epi32(0x7fffffff);
  // Element e of a gathered pair vector: x of value e / 2 at even e, r at odd e.
  const __m512i even = _mm512_setr_epi32(0, 2, 4, 6, 8, 10, 12, 14, 16, 18, 20, 22, 24, 26, 28, 30);
  const __m512i odd = _mm512_add_epi32(even, _mm512_set1_epi32(1));
  const auto* pairs = reinterpret_cast<const long long*>(t.pair.data());
  for (std::size_t j = 0; j < kBlock; j += kPerVector) {
    const __m512i result = lanes.next();
    _mm512_storeu_si512(bits + j, result);
    const __m512i index = _mm512_and_si512(result, index_mask);
    const __m512i lo = _mm512_i32gather_epi64(_mm512_castsi512_si256(index), pairs, 8);
    const __m512i hi = _mm512_i32gather_epi64(_mm512_extracti64x4_epi64(index, 1), pairs, 8);
    const __m512 x = _mm512_castsi512_ps(_mm512_permutex2var_epi32(lo, even, hi));
    const __m512 r = _mm512_castsi512_ps(_mm512_permutex2var_epi32(lo, odd, hi));
    const __m512 u = _mm512_sub_ps(
        _mm512_castsi512_ps(_mm512_or_si512(
            exponent, _mm512_slli_epi32(_mm512_srli_epi32(result, kIndexBits), kUniformShift))),
        three);
    __m512 v = _mm512_mul_ps(u, x);
    if constexpr (Scaled) v = _mm512_mul_ps(v, _mm512_loadu_ps(scale + j));
    _mm512_storeu_ps(out + j, v);
    const __m512 abs_u = _mm512_castsi512_ps(_mm512_and_si512(_mm512_castps_si512(u), abs_mask));
    reject[j / kPerVector] = static_cast<std::uint16_t>(_mm512_cmp_ps_mask(abs_u, r, _CMP_NLT_UQ));
  }
  lanes.store(state);
}
#pragma GCC diagnostic pop

void fast_block_avx512(std::uint64_t* state, const FloatTables& t, const float* scale,
                       std::uint32_t* bits, float* out, std::uint16_t* reject) {
  if (scale != nullptr)
    fast_block_avx512_impl<true>(state, t, scale, bits, out, reject);
  else
    fast_block_avx512_impl<false>(state, t, scale, bits, out, reject);
}

// The same computation with AVX2 (no FMA: there is nothing to fuse, and the float ops stay the
// portable version's single IEEE subtract, multiply, multiply by the scale and compare). One
// lane step gives 16 values as two vectors of 8 (lanes 0-3, then 4-7). The (x, r) pairs are
// fetched by scalar 64-bit loads rather than gathers: on Zen 3 that measured 0.70 ns per value
// against 0.89 with four-element _mm256_i32gather_epi64 (and Intel's microcode mitigation of
// Gather Data Sampling slows gathers further). Each index word gives two indices in a general
// register, pair vectors lo and hi hold the pairs of values 0, 1, 4, 5 and 2, 3, 6, 7, and one
// in-lane shuffle per table then puts x, and r, in value order.
template <bool Scaled>
__attribute__((target("avx2"))) void fast_block_avx2_impl(
    std::uint64_t* __restrict state, const FloatTables& t, const float* __restrict scale,
    std::uint32_t* __restrict bits, float* __restrict out, std::uint16_t* __restrict reject) {
  detail::XoshiroLanesAvx2 lanes;
  lanes.load(state);
  const __m256i index_mask = _mm256_set1_epi32(kLayers - 1);
  const __m256i exponent = _mm256_set1_epi32(static_cast<int>(kUniformBase));
  const __m256 three = _mm256_set1_ps(3.0f);
  const __m256i abs_mask = _mm256_set1_epi32(0x7fffffff);
  const auto* pairs = reinterpret_cast<const long long*>(t.pair.data());
  for (std::size_t j = 0; j < kBlock; j += kPerVector) {
    __m256i result[2];
    lanes.next(result);
    unsigned mask = 0;
    for (std::size_t h = 0; h < 2; ++h) {
      const std::size_t k = j + 8 * h;  // this vector's first value
      _mm256_storeu_si256(reinterpret_cast<__m256i*>(bits + k), result[h]);
      // 64-bit element m of the index vector: the indices of values 2m (low half), 2m + 1.
      const __m256i index = _mm256_and_si256(result[h], index_mask);
      const __m128i index_lo = _mm256_castsi256_si128(index);
      const __m128i index_hi = _mm256_extracti128_si256(index, 1);
      const auto pair_of = [pairs](long long indices) {
        const auto q = static_cast<std::uint64_t>(indices);
        return _mm_set_epi64x(pairs[q >> 32], pairs[static_cast<std::uint32_t>(q)]);
      };
      const __m256 lo = _mm256_castsi256_ps(_mm256_set_m128i(pair_of(_mm_cvtsi128_si64(index_hi)),
                                                             pair_of(_mm_cvtsi128_si64(index_lo))));
      const __m256 hi = _mm256_castsi256_ps(_mm256_set_m128i(
          pair_of(_mm_extract_epi64(index_hi, 1)), pair_of(_mm_extract_epi64(index_lo, 1))));
      const __m256 x = _mm256_shuffle_ps(lo, hi, _MM_SHUFFLE(2, 0, 2, 0));
      const __m256 r = _mm256_shuffle_ps(lo, hi, _MM_SHUFFLE(3, 1, 3, 1));
      const __m256 u = _mm256_sub_ps(
          _mm256_castsi256_ps(_mm256_or_si256(
              exponent,
              _mm256_slli_epi32(_mm256_srli_epi32(result[h], kIndexBits), kUniformShift))),
          three);
      __m256 v = _mm256_mul_ps(u, x);
      if constexpr (Scaled) v = _mm256_mul_ps(v, _mm256_loadu_ps(scale + k));
      _mm256_storeu_ps(out + k, v);
      const __m256 abs_u = _mm256_and_ps(u, _mm256_castsi256_ps(abs_mask));
      mask |= static_cast<unsigned>(_mm256_movemask_ps(_mm256_cmp_ps(abs_u, r, _CMP_NLT_UQ)))
              << (8 * h);
    }
    reject[j / kPerVector] = static_cast<std::uint16_t>(mask);
  }
  lanes.store(state);
}

void fast_block_avx2(std::uint64_t* state, const FloatTables& t, const float* scale,
                     std::uint32_t* bits, float* out, std::uint16_t* reject) {
  if (scale != nullptr)
    fast_block_avx2_impl<true>(state, t, scale, bits, out, reject);
  else
    fast_block_avx2_impl<false>(state, t, scale, bits, out, reject);
}
#endif

using FastBlock = void (*)(std::uint64_t*, const FloatTables&, const float*, std::uint32_t*, float*,
                           std::uint16_t*);

}  // namespace

void FloatNormalGenerator::generate_block(float* dst, const float* scale) {
  const FastBlock fast_block = detail::pick_fast_block<FastBlock>(
      path_, fast_block_generic, WINDLOG_AVX2_KERNEL(fast_block_avx2),
      WINDLOG_AVX512_KERNEL(fast_block_avx512));
  const FloatTables& t = tables();
  alignas(64) std::uint32_t bits[kBlock];
  alignas(64) std::uint16_t reject[kBlock / kPerVector];
  fast_block(state_, t, scale, bits, dst, reject);
  // About 1 value in 440 needs the slow path, finished in order from the scalar stream. The
  // masks are scanned 64 values at a time: fewer, better predicted branches.
  for (std::size_t w = 0; w < kBlock / 64; ++w) {
    std::uint64_t m = 0;
    for (std::size_t q = 0; q < 4; ++q)
      m |= static_cast<std::uint64_t>(reject[4 * w + q]) << (kPerVector * q);
    for (; m != 0; m &= m - 1) {
      const std::size_t j = 64 * w + static_cast<std::size_t>(std::countr_zero(m));
      const int i = static_cast<int>(bits[j] & (kLayers - 1));
      const auto v = static_cast<float>(
          detail::ziggurat_slow(t.exact, i, static_cast<double>(signed_unit(bits[j])), slow_));
      dst[j] = scale != nullptr ? v * scale[j] : v;
    }
  }
}

void FloatNormalGenerator::fill(std::span<float> out) {
  fill_scaled(out, {});
}

void FloatNormalGenerator::fill_scaled(std::span<float> out, std::span<const float> scale) {
  const bool scaled = !scale.empty();
  std::size_t done = 0;
  while (done < out.size()) {
    const std::size_t left = out.size() - done;
    float* dst = out.data() + done;
    const float* s = scaled ? scale.data() + done : nullptr;
    if (pos_ == kBlock && left >= kBlock) {
      generate_block(dst, s);  // straight into the output, scaled on the way: no copy
      done += kBlock;
      continue;
    }
    if (pos_ == kBlock) {
      generate_block(buffer_, nullptr);
      pos_ = 0;
    }
    const std::size_t n = std::min(left, kBlock - pos_);
    if (scaled) {
      for (std::size_t j = 0; j < n; ++j) dst[j] = buffer_[pos_ + j] * s[j];
    } else {
      std::copy_n(buffer_ + pos_, n, dst);
    }
    pos_ += n;
    done += n;
  }
}

}  // namespace windlog::wind
