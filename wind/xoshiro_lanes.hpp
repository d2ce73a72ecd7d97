#pragma once
// Eight xoshiro256++ generators stepped in lockstep, one GCC/Clang vector per state word. The
// vector operations are lowered to whatever ISA the calling function is compiled for (the
// portable or the AVX-512 clone), so the same code serves every path bit for bit. Shared by the
// double and the float normal generators (wind/rng.cpp, wind/rng_float.cpp). Internal.

#include <cstddef>
#include <cstdint>
#include <cstring>
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#include <immintrin.h>
#endif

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

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
// The same step on AVX-512 registers, for the intrinsic fast paths (GCC only, as they are).
// GCC 12's _mm512_rol_epi64 trips -Wuninitialized on its internal undefined vector.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
[[gnu::target("avx512f"), gnu::always_inline]] inline __m512i xoshiro_next_avx512(__m512i& s0,
                                                                                  __m512i& s1,
                                                                                  __m512i& s2,
                                                                                  __m512i& s3) {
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
#pragma GCC diagnostic pop
#endif

}  // namespace windlog::wind::detail
