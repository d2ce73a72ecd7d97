#include "wind/rng.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstring>

#include "wind/rng_ziggurat.hpp"
#include "wind/xoshiro_lanes.hpp"

#if defined(__x86_64__)
#include <immintrin.h>
#endif

namespace windlog::wind {
namespace {

constexpr std::uint64_t rotl(std::uint64_t x, int k) {
  return (x << k) | (x >> (64 - k));
}

// The double Ziggurat: 256 layers (Marsaglia and Tsang 2000's constants). 256 rather than 128
// layers: fewer draws miss the fast path, whose misses cost an exp each.
constexpr int kLayers = 256;
constexpr double kTailStart = 3.6541528853610088;  // R: start of the tail
constexpr double kLayerArea = 4.92867323399e-3;    // V: area of every layer
using detail::kTwoPow53Inv;
using ZigguratTables = detail::ZigguratTables<kLayers>;

const ZigguratTables& tables() {
  static const ZigguratTables t(kTailStart, kLayerArea);
  return t;
}

using detail::ziggurat_slow;

// u in [-1, 1) from the top 52 bits, by filling a double's mantissa: [2, 4) - 3. Vectorises
// without 64-bit integer-to-double conversion instructions.
inline double signed_unit(std::uint64_t bits) {
  return std::bit_cast<double>(0x4000000000000000ULL | (bits >> 12)) - 3.0;
}

}  // namespace

std::uint64_t splitmix64(std::uint64_t& state) {
  std::uint64_t z = (state += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

Rng::Rng(std::uint64_t seed) {
  std::uint64_t sm = seed;
  for (auto& word : s_) word = splitmix64(sm);
}

std::uint64_t detail::stream_seed(std::uint64_t seed, std::uint64_t stream) {
  std::uint64_t sm = seed;
  const std::uint64_t a = splitmix64(sm);
  std::uint64_t mix = a ^ (stream * 0xd1b54a32d192ed03ULL + 0x8cb92ba72f3d8dd7ULL);
  return splitmix64(mix);
}

Rng Rng::for_stream(std::uint64_t seed, std::uint64_t stream) {
  return Rng(detail::stream_seed(seed, stream));
}

std::uint64_t Rng::next_u64() {
  const std::uint64_t result = rotl(s_[0] + s_[3], 23) + s_[0];
  const std::uint64_t t = s_[1] << 17;
  s_[2] ^= s_[0];
  s_[3] ^= s_[1];
  s_[1] ^= s_[2];
  s_[0] ^= s_[3];
  s_[2] ^= t;
  s_[3] = rotl(s_[3], 45);
  return result;
}

double Rng::uniform01() {
  return static_cast<double>(next_u64() >> 11) * kTwoPow53Inv;
}

double Rng::uniform_open01() {
  return (static_cast<double>(next_u64() >> 11) + 0.5) * kTwoPow53Inv;
}

double Rng::normal() {
  const ZigguratTables& t = tables();
  const std::uint64_t bits = next_u64();
  const int i = static_cast<int>(bits & (kLayers - 1));
  // The uniform in (-1, 1) comes from the top 53 bits, disjoint from the 8 index bits.
  const double u = 2.0 * ((static_cast<double>(bits >> 11) + 0.5) * kTwoPow53Inv) - 1.0;
  if (std::fabs(u) < t.r[i]) return u * t.x[i];
  return ziggurat_slow(t, i, u, *this);
}

void Rng::fill_normal(std::span<double> out) {
  for (double& v : out) v = normal();
}

void Rng::fill_normal(std::span<float> out) {
  for (float& v : out) v = static_cast<float>(normal());
}

NormalGenerator::NormalGenerator(std::uint64_t seed, Path path)
    : portable_(path == Path::kPortable), slow_(seed ^ 0x6a09e667f3bcc909ULL) {
  std::uint64_t sm = seed;
  for (std::size_t l = 0; l < kLanes; ++l)
    for (std::size_t w = 0; w < 4; ++w) state_[w * kLanes + l] = splitmix64(sm);
}

NormalGenerator NormalGenerator::for_stream(std::uint64_t seed, std::uint64_t stream, Path path) {
  return NormalGenerator(detail::stream_seed(seed, stream), path);
}

namespace {

using detail::U64x8;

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

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define WINDLOG_HAVE_AVX512_PATH 1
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
  __m512i s0 = _mm512_loadu_si512(state);
  __m512i s1 = _mm512_loadu_si512(state + lanes);
  __m512i s2 = _mm512_loadu_si512(state + 2 * lanes);
  __m512i s3 = _mm512_loadu_si512(state + 3 * lanes);
  const __m512i index_mask = _mm512_set1_epi64(kLayers - 1);
  const __m512i exponent = _mm512_set1_epi64(0x4000000000000000LL);
  const __m512d three = _mm512_set1_pd(3.0);
  const __m512i abs_mask = _mm512_set1_epi64(0x7fffffffffffffffLL);
  for (std::size_t j = 0; j < NormalGenerator::kBlock; j += lanes) {
    const __m512i result = detail::xoshiro_next_avx512(s0, s1, s2, s3);
    _mm512_storeu_si512(bits + j, result);
    const __m512i index = _mm512_and_si512(result, index_mask);
    const __m512d u = _mm512_sub_pd(
        _mm512_castsi512_pd(_mm512_or_si512(exponent, _mm512_srli_epi64(result, 12))), three);
    const __m512d x = _mm512_i64gather_pd(index, layer_x, 8);
    const __m512d r = _mm512_i64gather_pd(index, layer_r, 8);
    _mm512_storeu_pd(out + j, _mm512_mul_pd(u, x));
    const __m512d abs_u = _mm512_castsi512_pd(_mm512_and_si512(_mm512_castpd_si512(u), abs_mask));
    reject[j / lanes] = static_cast<std::uint8_t>(_mm512_cmp_pd_mask(abs_u, r, _CMP_NLT_UQ));
  }
  _mm512_storeu_si512(state, s0);
  _mm512_storeu_si512(state + lanes, s1);
  _mm512_storeu_si512(state + 2 * lanes, s2);
  _mm512_storeu_si512(state + 3 * lanes, s3);
}
#pragma GCC diagnostic pop
#endif

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && \
    !defined(__SANITIZE_ADDRESS__)
#define WINDLOG_RNG_CLONES __attribute__((target_clones("default", "avx2", "avx512f")))
#else
#define WINDLOG_RNG_CLONES
#endif

// x[2k] and x[2k+1] times scale[k]: single IEEE multiplications, so every clone agrees.
WINDLOG_RNG_CLONES
void scale_pairs(double* __restrict x, const double* __restrict scale, std::size_t pairs) {
  for (std::size_t k = 0; k < pairs; ++k) {
    x[2 * k] *= scale[k];
    x[2 * k + 1] *= scale[k];
  }
}

using FastBlock = void (*)(std::uint64_t*, const double*, const double*, std::uint64_t*, double*,
                           std::uint8_t*);

FastBlock pick_fast_block() {
#ifdef WINDLOG_HAVE_AVX512_PATH
  if (__builtin_cpu_supports("avx512f")) return fast_block_avx512;
#endif
  return fast_block_generic;
}

}  // namespace

void NormalGenerator::generate_block(double* dst) {
  static const FastBlock best = pick_fast_block();
  const FastBlock fast_block = portable_ ? fast_block_generic : best;
  const ZigguratTables& t = tables();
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

double NormalGenerator::next() {
  if (pos_ == kBlock) {
    generate_block(buffer_);
    pos_ = 0;
  }
  return buffer_[pos_++];
}

}  // namespace windlog::wind
