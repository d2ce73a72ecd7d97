#include "wind/normal_generator.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>

#include "wind/rng_ziggurat.hpp"
#include "wind/simd.hpp"
#include "wind/xoshiro_lanes.hpp"

namespace windlog::wind {
namespace {

constexpr int kLayers = detail::kDoubleLayers;
using detail::U64x8;
using detail::ziggurat_slow;
using ZigguratTables = detail::DoubleZigguratTables;

// u in [-1, 1) from the top 52 bits, by filling a double's mantissa: [2, 4) - 3. Vectorises
// without 64-bit integer-to-double conversion instructions.
inline double signed_unit(std::uint64_t bits) {
  return std::bit_cast<double>(0x4000000000000000ULL | (bits >> 12)) - 3.0;
}

// The fast path of one block, portable version: kBlock raw words from the lanes (lane l makes
// values l, l + 8, ...), then u * x[i] and the fast-path test |u| < r[i]. reject[j / 8] gets bit
// j % 8 set where value j needs the slow path.
void fast_block_generic(std::uint64_t* __restrict state, const double* __restrict layer_x,
                        const double* __restrict layer_r, std::uint64_t* __restrict bits,
                        double* __restrict out, std::uint8_t* __restrict reject) {
  constexpr std::size_t lanes = NormalGenerator::kLanes;
  static_assert(sizeof(U64x8) == lanes * sizeof(std::uint64_t));
  static_assert(lanes == detail::kXoshiroLanes);
  detail::XoshiroLanes x;
  x.load(state);
  for (std::size_t j = 0; j < NormalGenerator::kBlock; j += lanes) {
    U64x8 result;
    x.next(result);
    std::memcpy(bits + j, &result, sizeof result);
  }
  x.store(state);
  for (std::size_t j = 0; j < NormalGenerator::kBlock; j += lanes) {
    std::uint8_t mask = 0;
    for (std::size_t l = 0; l < lanes; ++l) {
      const std::uint64_t i = bits[j + l] & (kLayers - 1);
      const double u = signed_unit(bits[j + l]);
      out[j + l] = u * layer_x[i];
      mask = static_cast<std::uint8_t>(mask | ((std::fabs(u) < layer_r[i] ? 0u : 1u) << l));
    }
    reject[j / lanes] = mask;
  }
}

#if WINDLOG_AVX512_INTRINSICS
// The same computation with AVX-512 gathers (GCC does not emit gathers for the generic loop).
// Integer ops are exact, and the double ops (one subtraction, one multiplication, a compare)
// are single IEEE operations, so both versions give identical bits.
// GCC 12's _mm512_rol_epi64 and friends trip -Wuninitialized on their internal undefined vector.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
__attribute__((target("avx512f"))) void fast_block_avx512(std::uint64_t* __restrict state,
                                                          const double* __restrict layer_x,
                                                          const double* __restrict layer_r,
                                                          std::uint64_t* __restrict bits,
                                                          double* __restrict out,
                                                          std::uint8_t* __restrict reject) {
  constexpr std::size_t lanes = NormalGenerator::kLanes;
  detail::XoshiroLanesAvx512 x;
  x.load(state);
  const __m512i index_mask = _mm512_set1_epi64(kLayers - 1);
  const __m512i exponent = _mm512_set1_epi64(0x4000000000000000LL);
  const __m512d three = _mm512_set1_pd(3.0);
  const __m512i abs_mask = _mm512_set1_epi64(0x7fffffffffffffffLL);
  for (std::size_t j = 0; j < NormalGenerator::kBlock; j += lanes) {
    const __m512i result = x.next();
    _mm512_storeu_si512(bits + j, result);
    const __m512i index = _mm512_and_si512(result, index_mask);
    const __m512d u = _mm512_sub_pd(
        _mm512_castsi512_pd(_mm512_or_si512(exponent, _mm512_srli_epi64(result, 12))), three);
    const __m512d layer = _mm512_i64gather_pd(index, layer_x, 8);
    const __m512d r = _mm512_i64gather_pd(index, layer_r, 8);
    _mm512_storeu_pd(out + j, _mm512_mul_pd(u, layer));
    const __m512d abs_u = _mm512_castsi512_pd(_mm512_and_si512(_mm512_castpd_si512(u), abs_mask));
    reject[j / lanes] = static_cast<std::uint8_t>(_mm512_cmp_pd_mask(abs_u, r, _CMP_NLT_UQ));
  }
  x.store(state);
}
#pragma GCC diagnostic pop

__attribute__((target("avx2"))) void fast_block_avx2(std::uint64_t* __restrict state,
                                                     const double* __restrict layer_x,
                                                     const double* __restrict layer_r,
                                                     std::uint64_t* __restrict bits,
                                                     double* __restrict out,
                                                     std::uint8_t* __restrict reject) {
  constexpr std::size_t lanes = NormalGenerator::kLanes;
  detail::XoshiroLanesAvx2 x;
  x.load(state);
  const __m256i exponent = _mm256_set1_epi64x(0x4000000000000000LL);
  const __m256d three = _mm256_set1_pd(3.0);
  const __m256d abs_mask = _mm256_castsi256_pd(_mm256_set1_epi64x(0x7fffffffffffffffLL));
  for (std::size_t j = 0; j < NormalGenerator::kBlock; j += lanes) {
    __m256i result[2];
    x.next(result);
    unsigned mask = 0;
    for (std::size_t h = 0; h < 2; ++h) {
      const std::size_t k = j + 4 * h;
      _mm256_storeu_si256(reinterpret_cast<__m256i*>(bits + k), result[h]);
      const std::uint64_t* b = bits + k;
      const std::size_t i0 = b[0] & (kLayers - 1), i1 = b[1] & (kLayers - 1),
                        i2 = b[2] & (kLayers - 1), i3 = b[3] & (kLayers - 1);
      const __m256d layer = _mm256_set_pd(layer_x[i3], layer_x[i2], layer_x[i1], layer_x[i0]);
      const __m256d r = _mm256_set_pd(layer_r[i3], layer_r[i2], layer_r[i1], layer_r[i0]);
      const __m256d u = _mm256_sub_pd(
          _mm256_castsi256_pd(_mm256_or_si256(exponent, _mm256_srli_epi64(result[h], 12))), three);
      _mm256_storeu_pd(out + k, _mm256_mul_pd(u, layer));
      const __m256d abs_u = _mm256_and_pd(u, abs_mask);
      mask |= static_cast<unsigned>(_mm256_movemask_pd(_mm256_cmp_pd(abs_u, r, _CMP_NLT_UQ)))
              << (4 * h);
    }
    reject[j / lanes] = static_cast<std::uint8_t>(mask);
  }
  x.store(state);
}
#endif

// x[2k] and x[2k+1] times scale[k]: single IEEE multiplications, so every clone agrees.
WINDLOG_TARGET_CLONES
void scale_pairs(double* __restrict x, const double* __restrict scale, std::size_t pairs) {
  for (std::size_t k = 0; k < pairs; ++k) {
    x[2 * k] *= scale[k];
    x[2 * k + 1] *= scale[k];
  }
}

using FastBlock = void (*)(std::uint64_t*, const double*, const double*, std::uint64_t*, double*,
                           std::uint8_t*);

}  // namespace

void NormalGenerator::generate_block(double* dst) {
  const FastBlock fast_block = detail::pick_fast_block<FastBlock>(
      path_, fast_block_generic, WINDLOG_AVX2_KERNEL(fast_block_avx2),
      WINDLOG_AVX512_KERNEL(fast_block_avx512));
  const ZigguratTables& t = detail::double_ziggurat_tables();
  alignas(64) std::uint64_t bits[kBlock];
  alignas(64) std::uint8_t reject[kBlock / kLanes];
  fast_block(state_, t.x.data(), t.r.data(), bits, dst, reject);
  // About 4 of 256 values (1 - mean r = 1.5 %) need the slow path, finished in order.
  for (std::size_t w = 0; w < kBlock / kLanes; ++w) {
    for (unsigned m = reject[w]; m != 0; m &= m - 1) {
      const std::size_t j = w * kLanes + static_cast<std::size_t>(std::countr_zero(m));
      const int i = static_cast<int>(bits[j] & (kLayers - 1));
      dst[j] = ziggurat_slow(t, i, signed_unit(bits[j]), slow_);
    }
  }
}

void NormalGenerator::fill(std::span<double> out) {
  fill_scaled_pairs(out, {});
}

void NormalGenerator::fill_scaled_pairs(std::span<double> out, std::span<const double> pair_scale) {
  std::size_t done = 0;
  while (done < out.size()) {
    const std::size_t left = out.size() - done;
    std::size_t n = 0;
    if (pos_ == kBlock && left >= kBlock) {
      generate_block(out.data() + done);  // straight into the output: no copy
      n = kBlock;
    } else {
      if (pos_ == kBlock) {
        generate_block(buffer_);
        pos_ = 0;
      }
      n = std::min(left, kBlock - pos_);
      std::copy_n(buffer_ + pos_, n, out.data() + done);
      pos_ += n;
    }
    if (!pair_scale.empty()) {
      double* chunk = out.data() + done;
      std::size_t j = 0;
      if (done % 2 == 1) {  // finish the pair a previous chunk started
        chunk[0] *= pair_scale[done / 2];
        j = 1;
      }
      const std::size_t pairs = (n - j) / 2;
      scale_pairs(chunk + j, pair_scale.data() + (done + j) / 2, pairs);
      if (j + 2 * pairs < n) chunk[n - 1] *= pair_scale[(done + n - 1) / 2];
    }
    done += n;
  }
}

}  // namespace windlog::wind
