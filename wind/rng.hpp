#pragma once
// A fast, seeded, platform-independent random source for synthesis: xoshiro256++ (Blackman and
// Vigna 2019) seeded through splitmix64, with a 256-layer Ziggurat for standard normals
// (Marsaglia and Tsang 2000, in Doornik's 2005 ZIGNOR form, with the layer index and the uniform
// drawn from disjoint bits of one 64-bit word).
//
// Why not <random>: std::normal_distribution's algorithm is implementation-defined, so the same
// seed gives different series under libstdc++, libc++ and MSVC. Here the integer stream is exact
// everywhere; the normals are bit-identical wherever double is IEEE-754 and std::exp/std::log
// return the same values as glibc's (they build the Ziggurat tables and serve its rare slow
// path). Thread-compatible: one instance per thread.

#include <cstddef>
#include <cstdint>
#include <span>

namespace windlog::wind {

class Rng {
 public:
  // Any seed is fine, including 0: splitmix64 spreads it over the 256-bit state.
  explicit Rng(std::uint64_t seed);

  // A generator for sub-stream `stream` of `seed` (e.g. one per field point and component), so a
  // point's series depends only on (seed, stream), never on how many other points are drawn.
  static Rng for_stream(std::uint64_t seed, std::uint64_t stream);

  std::uint64_t next_u64();
  double uniform01();       // [0, 1), 53 random bits
  double uniform_open01();  // (0, 1): safe for log()
  double normal();          // standard normal N(0, 1)

  void fill_normal(std::span<double> out);
  void fill_normal(std::span<float> out);

 private:
  std::uint64_t s_[4];
};

// The bulk normal source for synthesis: eight interleaved xoshiro256++ lanes (seeded from one
// splitmix64 chain) feeding a Ziggurat whose fast path (98.5 % of draws) runs branch-free over a
// block of 256 values, so the compiler vectorises both the generator and the fast path; the rare
// slow-path draws are then finished in order with their own layer index and uniform, taking any
// extra uniforms from a scalar Rng. The output is therefore exactly Ziggurat-distributed, and
// bit-identical on every platform and instruction set (integer ops, one IEEE subtraction and one
// multiplication per value; the runtime dispatch to an AVX-512 path changes speed only).
// Values are buffered, so the sequence depends only on the seed and the number of values drawn,
// never on how fill() calls are sized.
// Thread-compatible.
class NormalGenerator {
 public:
  static constexpr std::size_t kLanes = 8;
  static constexpr std::size_t kBlock = 256;

  // kPortable forces the generic code path (tests compare it bit for bit with kAuto).
  enum class Path { kAuto, kPortable };

  explicit NormalGenerator(std::uint64_t seed, Path path = Path::kAuto);
  // As Rng::for_stream: sub-stream `stream` of `seed`.
  static NormalGenerator for_stream(std::uint64_t seed, std::uint64_t stream,
                                    Path path = Path::kAuto);

  void fill(std::span<double> out);
  // fill(out), then out[j] *= pair_scale[j / 2] while each block is still in L1 (the spectrum
  // fill of the synthesizers: re and im of bin k share bin k's amplitude). Same values as
  // fill() followed by the multiplication. Requires pair_scale.size() * 2 >= out.size().
  void fill_scaled_pairs(std::span<double> out, std::span<const double> pair_scale);
  double next();

 private:
  void generate_block(double* dst);  // the next kBlock values

  alignas(64) std::uint64_t state_[4 * kLanes];  // word w of lane l at [w * kLanes + l]
  alignas(64) double buffer_[kBlock];
  std::size_t pos_ = kBlock;  // next unread value in buffer_
  bool portable_ = false;
  Rng slow_;  // extra uniforms of the slow path
};

// The single-precision bulk normal source of the float field path (wind/field.hpp). Same
// structure as NormalGenerator (eight interleaved xoshiro256++ lanes, a branch-free fast path
// over blocks of 256 values, the rare slow-path draws finished in order from a scalar Rng), but
// every 64-bit word yields two normals (its low, then its high 32 bits), and the Ziggurat has
// 2048 layers: the low 11 bits pick the layer, the top 21 bits the uniform. So the generator
// does half the integer work per value and ~0.23 % of draws (against ~1.5 % with 256 layers)
// take the slow path, which is computed in double and rounded to float once.
// The fast path is one IEEE float subtraction and one multiplication (two with a scale), so the
// AVX-512 path is bit-identical to the portable one, and, as for NormalGenerator, the sequence
// depends only on the seed and the number of values drawn. Its values differ from
// NormalGenerator's for the same seed. Thread-compatible.
class FloatNormalGenerator {
 public:
  static constexpr std::size_t kLanes = 8;
  static constexpr std::size_t kBlock = 256;
  using Path = NormalGenerator::Path;

  explicit FloatNormalGenerator(std::uint64_t seed, Path path = Path::kAuto);
  // As Rng::for_stream: sub-stream `stream` of `seed`.
  static FloatNormalGenerator for_stream(std::uint64_t seed, std::uint64_t stream,
                                         Path path = Path::kAuto);

  void fill(std::span<float> out);
  // out[j] = (next normal) * scale[j], the multiplication done while each block is in L1. Same
  // values as fill() followed by the multiplication. Requires scale.size() >= out.size().
  void fill_scaled(std::span<float> out, std::span<const float> scale);
  float next();

 private:
  void generate_block(float* dst, const float* scale);  // the next kBlock values (times scale)

  alignas(64) std::uint64_t state_[4 * kLanes];  // word w of lane l at [w * kLanes + l]
  alignas(64) float buffer_[kBlock];
  std::size_t pos_ = kBlock;  // next unread value in buffer_
  bool portable_ = false;
  Rng slow_;  // extra uniforms of the slow path
};

// splitmix64 step (Steele, Lea and Flood 2014): the seeding and sub-stream hash.
std::uint64_t splitmix64(std::uint64_t& state);

}  // namespace windlog::wind
