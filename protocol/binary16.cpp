#include "protocol/binary16.hpp"

#include <bit>

namespace windlog::protocol {
namespace {

// Shift right by `shift` bits, rounding to nearest with ties to even.
constexpr std::uint32_t shift_round_even(std::uint32_t value, int shift) {
  const std::uint32_t kept = value >> shift;
  const std::uint32_t rest = value & ((1u << shift) - 1u);
  const std::uint32_t half = 1u << (shift - 1);
  return kept + ((rest > half || (rest == half && (kept & 1u))) ? 1u : 0u);
}

}  // namespace

std::uint16_t float_to_half(float x) {
  const auto bits = std::bit_cast<std::uint32_t>(x);
  const auto sign = static_cast<std::uint16_t>((bits >> 16) & 0x8000u);
  const std::uint32_t mag = bits & 0x7fffffffu;
  if (mag >= 0x7f800000u) {  // inf, NaN
    if (mag == 0x7f800000u) return static_cast<std::uint16_t>(sign | 0x7c00u);
    return static_cast<std::uint16_t>(sign | 0x7e00u | ((mag >> 13) & 0x3ffu));
  }
  if (mag >= 0x477ff000u) return static_cast<std::uint16_t>(sign | 0x7c00u);  // >= 65520
  if (mag >= 0x38800000u) {  // >= 2^-14: a normal half
    // Rebias the exponent (127 -> 15) in place; a mantissa carry correctly bumps the exponent.
    return static_cast<std::uint16_t>(sign | shift_round_even(mag - (112u << 23), 13));
  }
  if (mag <= 0x33000000u) return sign;  // <= 2^-25 (ties to the even zero)
  // Subnormal half, in units of 2^-24: x = significand * 2^(exponent - 150), so the half's
  // mantissa is significand * 2^(exponent - 126), a right shift by 14 to 24 bits.
  const std::uint32_t exponent = mag >> 23;
  const std::uint32_t significand = (mag & 0x7fffffu) | 0x800000u;
  return static_cast<std::uint16_t>(
      sign | shift_round_even(significand, static_cast<int>(126u - exponent)));
}

float half_to_float(std::uint16_t h) {
  const std::uint32_t sign = static_cast<std::uint32_t>(h & 0x8000u) << 16;
  const std::uint32_t exponent = (h >> 10) & 0x1fu;
  std::uint32_t mantissa = h & 0x3ffu;
  if (exponent == 0x1fu) return std::bit_cast<float>(sign | 0x7f800000u | (mantissa << 13));
  if (exponent != 0)
    return std::bit_cast<float>(sign | ((exponent + 112u) << 23) | (mantissa << 13));
  if (mantissa == 0) return std::bit_cast<float>(sign);
  // Subnormal: normalise into a float exponent.
  std::uint32_t e = 113;
  while ((mantissa & 0x400u) == 0) {
    mantissa <<= 1;
    --e;
  }
  return std::bit_cast<float>(sign | (e << 23) | ((mantissa & 0x3ffu) << 13));
}

void floats_to_halves(std::span<const float> in, std::span<std::uint16_t> out) {
  const std::size_t n = in.size() < out.size() ? in.size() : out.size();
  for (std::size_t i = 0; i < n; ++i) out[i] = float_to_half(in[i]);
}

void halves_to_floats(std::span<const std::uint16_t> in, std::span<float> out) {
  const std::size_t n = in.size() < out.size() ? in.size() : out.size();
  for (std::size_t i = 0; i < n; ++i) out[i] = half_to_float(in[i]);
}

}  // namespace windlog::protocol
