#pragma once
// IEEE 754 binary16 ("half", f16) conversion for the f16 frame encoding (docs/protocol.md
// section 4). float -> half rounds to nearest, ties to even, as IEEE's default rounding and
// WebGL2's RG16F upload expect. Out-of-range and special values follow IEEE exactly:
//   |x| >= 65520 (the midpoint above the largest half, 65504) -> +-inf; 65504 < |x| < 65520 ->
//   +-65504;
//   +-inf -> +-inf; NaN -> a quiet NaN of the same sign, the top 9 mantissa bits kept
//   (the same bits x86's F16C vcvtps2ph produces); magnitudes below 2^-14 become subnormal
//   halves, and those <= 2^-25 become +-0.
// half -> float is exact (every half is a float). Pure, portable bit manipulation; no FPU mode
// dependence.

#include <cstdint>
#include <span>

namespace windlog::protocol {

inline constexpr float kHalfMax = 65504.0f;

std::uint16_t float_to_half(float x);
float half_to_float(std::uint16_t h);

// Element-wise; out.size() must be >= in.size() (only in.size() values are written).
void floats_to_halves(std::span<const float> in, std::span<std::uint16_t> out);
void halves_to_floats(std::span<const std::uint16_t> in, std::span<float> out);

}  // namespace windlog::protocol
