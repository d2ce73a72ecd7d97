#pragma once
// What the bulk normal sources (NormalGenerator, FloatNormalGenerator) share: eight xoshiro256++
// lanes seeded from one splitmix64 chain, a buffered block of kBlock values, the scalar Rng of
// the slow path, sub-streams and next(). Each generator supplies only its block
// (generate_block(dst)). Internal: use the two generators.

#include <cstddef>
#include <cstdint>

#include "wind/rng.hpp"

namespace windlog::wind {

// Which fast-path kernel a generator runs; every kernel gives the same bits, so this changes
// speed only. kAuto takes the widest the build compiled and the CPU runs (AVX-512F, then AVX2,
// then the portable code); the others force one, for tests that compare them bit for bit. A
// forced kernel that the build, the CPU or the generator lacks (NormalGenerator has no AVX2
// kernel) falls back to the portable one: a test first asks detail::cpu_has_avx2() or
// detail::cpu_has_avx512f() (wind/simd.hpp), and skips.
enum class NormalPath { kAuto, kPortable, kAvx2, kAvx512 };

namespace detail {

template <class Generator, class Value>
class LaneNormals {
 public:
  static constexpr std::size_t kLanes = 8;
  static constexpr std::size_t kBlock = 256;
  using Path = NormalPath;

  // As Rng::for_stream: sub-stream `stream` of `seed`.
  static Generator for_stream(std::uint64_t seed, std::uint64_t stream, Path path = Path::kAuto) {
    return Generator(stream_seed(seed, stream), path);
  }

  Value next() {
    if (pos_ == kBlock) {
      static_cast<Generator*>(this)->generate_block(buffer_);
      pos_ = 0;
    }
    return buffer_[pos_++];
  }

 protected:
  // The lanes take successive splitmix64 outputs of `seed` (lane by lane, four words each); the
  // slow path's Rng starts from the seed with a fixed salt, so its stream is not the lanes'.
  LaneNormals(std::uint64_t seed, Path path)
      : path_(path),
        portable_(path == Path::kPortable || path == Path::kAvx2),
        slow_(seed ^ kSlowPathSalt) {
    std::uint64_t sm = seed;
    for (std::size_t l = 0; l < kLanes; ++l)
      for (std::size_t w = 0; w < 4; ++w) state_[w * kLanes + l] = splitmix64(sm);
  }

  static constexpr std::uint64_t kSlowPathSalt = 0x6a09e667f3bcc909ULL;

  alignas(64) std::uint64_t state_[4 * kLanes];  // word w of lane l at [w * kLanes + l]
  alignas(64) Value buffer_[kBlock];
  std::size_t pos_ = kBlock;  // next unread value in buffer_
  Path path_ = Path::kAuto;   // for detail::pick_fast_block's choice among three kernels
  // Whether path_ rules out the AVX-512 kernel: the choice of a generator with no AVX2 kernel
  // (NormalGenerator), for pick_fast_block's two-kernel overload.
  bool portable_ = false;
  Rng slow_;  // extra uniforms of the slow path
};

}  // namespace detail
}  // namespace windlog::wind
