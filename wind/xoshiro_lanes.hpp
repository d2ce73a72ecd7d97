#pragma once
// Eight xoshiro256++ generators stepped in lockstep, one GCC/Clang vector per state word, and
// the same lanes on AVX-512 and AVX2 registers for the intrinsic fast paths. All three perform
// the same 64-bit integer operations, so they give the same words (wind/rng_test.cpp checks each
// lane against Rng's scalar xoshiro256++). Shared by the double and the float normal generators
// (wind/normal_generator.cpp, wind/float_normal_generator.cpp), with the choice of their
// fast-path kernel (pick_fast_block). Internal.

#include <cstddef>
#include <cstdint>
#include <cstring>

#include "wind/lane_normals.hpp"
#include "wind/simd.hpp"

namespace windlog::wind::detail {

using U64x8 = std::uint64_t __attribute__((vector_size(64)));
inline constexpr std::size_t kXoshiroLanes = 8;

// The four state words of eight lanes; in memory, word w of lane l is state[w * 8 + l].
struct XoshiroLanes {
  U64x8 s0, s1, s2, s3;

  [[gnu::always_inline]] inline void load(const std::uint64_t* state) {
    std::memcpy(&s0, state, sizeof s0);
    std::memcpy(&s1, state + kXoshiroLanes, sizeof s1);
    std::memcpy(&s2, state + 2 * kXoshiroLanes, sizeof s2);
    std::memcpy(&s3, state + 3 * kXoshiroLanes, sizeof s3);
  }
  [[gnu::always_inline]] inline void store(std::uint64_t* state) const {
    std::memcpy(state, &s0, sizeof s0);
    std::memcpy(state + kXoshiroLanes, &s1, sizeof s1);
    std::memcpy(state + 2 * kXoshiroLanes, &s2, sizeof s2);
    std::memcpy(state + 3 * kXoshiroLanes, &s3, sizeof s3);
  }
  // One output word per lane (xoshiro256++), then the state advances. Out-parameter rather than
  // a return value: a returned 64-byte vector would change the calling convention per ISA.
  [[gnu::always_inline]] inline void next(U64x8& result) {
    const U64x8 sum = s0 + s3;
    result = ((sum << 23) | (sum >> 41)) + s0;
    const U64x8 t = s1 << 17;
    s2 ^= s0;
    s3 ^= s1;
    s1 ^= s2;
    s0 ^= s3;
    s2 ^= t;
    s3 = (s3 << 45) | (s3 >> 19);
  }
};

#if WINDLOG_AVX512_INTRINSICS
// The same lanes on AVX-512 registers, for the intrinsic fast paths: load, step and store as
// XoshiroLanes, one __m512i per state word.
// GCC 12's _mm512_rol_epi64 trips -Wuninitialized on its internal undefined vector.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
struct XoshiroLanesAvx512 {
  __m512i s0, s1, s2, s3;

  [[gnu::target("avx512f"), gnu::always_inline]] inline void load(const std::uint64_t* state) {
    s0 = _mm512_loadu_si512(state);
    s1 = _mm512_loadu_si512(state + kXoshiroLanes);
    s2 = _mm512_loadu_si512(state + 2 * kXoshiroLanes);
    s3 = _mm512_loadu_si512(state + 3 * kXoshiroLanes);
  }
  [[gnu::target("avx512f"), gnu::always_inline]] inline void store(std::uint64_t* state) const {
    _mm512_storeu_si512(state, s0);
    _mm512_storeu_si512(state + kXoshiroLanes, s1);
    _mm512_storeu_si512(state + 2 * kXoshiroLanes, s2);
    _mm512_storeu_si512(state + 3 * kXoshiroLanes, s3);
  }
  // One output word per lane, then the state advances.
  [[gnu::target("avx512f"), gnu::always_inline]] inline __m512i next() {
    const __m512i result = _mm512_add_epi64(_mm512_rol_epi64(_mm512_add_epi64(s0, s3), 23), s0);
    const __m512i t = _mm512_slli_epi64(s1, 17);
    s2 = _mm512_xor_si512(s2, s0);
    s3 = _mm512_xor_si512(s3, s1);
    s1 = _mm512_xor_si512(s1, s2);
    s0 = _mm512_xor_si512(s0, s3);
    s2 = _mm512_xor_si512(s2, t);
    s3 = _mm512_rol_epi64(s3, 45);
    return result;
  }
};
#pragma GCC diagnostic pop

// The same lanes on AVX2 registers: two __m256i per state word, lanes 0-3 in [0] and lanes 4-7
// in [1], so that the memory layout is XoshiroLanes'. AVX2 has no 64-bit rotate: two shifts and
// an or, exact as the portable rotate.
struct XoshiroLanesAvx2 {
  __m256i s0[2], s1[2], s2[2], s3[2];

  [[gnu::target("avx2"), gnu::always_inline]] inline void load(const std::uint64_t* state) {
    for (std::size_t h = 0; h < 2; ++h) {
      s0[h] = load_half(state + 4 * h);
      s1[h] = load_half(state + kXoshiroLanes + 4 * h);
      s2[h] = load_half(state + 2 * kXoshiroLanes + 4 * h);
      s3[h] = load_half(state + 3 * kXoshiroLanes + 4 * h);
    }
  }
  [[gnu::target("avx2"), gnu::always_inline]] inline void store(std::uint64_t* state) const {
    for (std::size_t h = 0; h < 2; ++h) {
      store_half(state + 4 * h, s0[h]);
      store_half(state + kXoshiroLanes + 4 * h, s1[h]);
      store_half(state + 2 * kXoshiroLanes + 4 * h, s2[h]);
      store_half(state + 3 * kXoshiroLanes + 4 * h, s3[h]);
    }
  }
  // One output word per lane (result[0]: lanes 0-3, result[1]: lanes 4-7), then the state
  // advances.
  [[gnu::target("avx2"), gnu::always_inline]] inline void next(__m256i (&result)[2]) {
    for (std::size_t h = 0; h < 2; ++h) {
      result[h] = _mm256_add_epi64(rotl<23>(_mm256_add_epi64(s0[h], s3[h])), s0[h]);
      const __m256i t = _mm256_slli_epi64(s1[h], 17);
      s2[h] = _mm256_xor_si256(s2[h], s0[h]);
      s3[h] = _mm256_xor_si256(s3[h], s1[h]);
      s1[h] = _mm256_xor_si256(s1[h], s2[h]);
      s0[h] = _mm256_xor_si256(s0[h], s3[h]);
      s2[h] = _mm256_xor_si256(s2[h], t);
      s3[h] = rotl<45>(s3[h]);
    }
  }

 private:
  template <int K>
  [[gnu::target("avx2"), gnu::always_inline]] static inline __m256i rotl(__m256i x) {
    return _mm256_or_si256(_mm256_slli_epi64(x, K), _mm256_srli_epi64(x, 64 - K));
  }
  [[gnu::target("avx2"), gnu::always_inline]] static inline __m256i load_half(
      const std::uint64_t* p) {
    return _mm256_loadu_si256(reinterpret_cast<const __m256i*>(p));
  }
  [[gnu::target("avx2"), gnu::always_inline]] static inline void store_half(std::uint64_t* p,
                                                                            __m256i x) {
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(p), x);
  }
};
#endif

// The fast-block kernel of a normal generator's next block, by its Path (wind/lane_normals.hpp):
// kAuto takes `avx512` if it was compiled (not null) and the CPU runs it, else `avx2` on the same
// terms, else `generic`; kAvx512 and kAvx2 take that kernel on the same terms, else `generic`;
// kPortable takes `generic`. The kernels give the same bits, so the choice changes speed only.
template <class Kernel>
Kernel pick_fast_block(NormalPath path, Kernel generic, Kernel avx2, Kernel avx512) {
  const bool auto_path = path == NormalPath::kAuto;
  if ((auto_path || path == NormalPath::kAvx512) && avx512 != nullptr && cpu_has_avx512f())
    return avx512;
  if ((auto_path || path == NormalPath::kAvx2) && avx2 != nullptr && cpu_has_avx2()) return avx2;
  return generic;
}

// The same choice for a generator with no AVX2 kernel (NormalGenerator): `avx512` unless
// `portable` (LaneNormals::portable_: its Path is kPortable or kAvx2), on the same terms.
template <class Kernel>
Kernel pick_fast_block(bool portable, Kernel generic, Kernel avx512) {
  return !portable && avx512 != nullptr && cpu_has_avx512f() ? avx512 : generic;
}

}  // namespace windlog::wind::detail
