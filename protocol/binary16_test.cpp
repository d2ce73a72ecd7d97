#include "protocol/binary16.hpp"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>

namespace windlog::protocol {
namespace {

struct Case {
  const char* name;
  float x;
  std::uint16_t half;
};

// Values from the IEEE 754 binary16 format, including every rounding boundary that the
// conversion's branches decide.
TEST(Binary16, KnownValues) {
  const float inf = std::numeric_limits<float>::infinity();
  const Case cases[] = {
      {"+0", 0.0f, 0x0000},
      {"-0", -0.0f, 0x8000},
      {"1", 1.0f, 0x3c00},
      {"-2", -2.0f, 0xc000},
      {"0.5", 0.5f, 0x3800},
      {"1/3 rounds down", 1.0f / 3.0f, 0x3555},
      {"0.1 rounds up", 0.1f, 0x2e66},
      {"max", 65504.0f, 0x7bff},
      {"above max, below the midpoint", 65519.0f, 0x7bff},
      {"midpoint above max ties to inf", 65520.0f, 0x7c00},
      {"far above max", 1e6f, 0x7c00},
      {"-far above max", -1e6f, 0xfc00},
      {"inf", inf, 0x7c00},
      {"-inf", -inf, 0xfc00},
      {"smallest normal 2^-14", 0x1p-14f, 0x0400},
      {"largest subnormal", 0x3ffp-24f, 0x03ff},
      {"smallest subnormal 2^-24", 0x1p-24f, 0x0001},
      {"2^-25 ties to even zero", 0x1p-25f, 0x0000},
      {"just above 2^-25 rounds up", 0x1.000002p-25f, 0x0001},
      {"1.5 * 2^-24 ties to even 2", 0x1.8p-24f, 0x0002},
      {"2.5 * 2^-24 ties to even 2", 0x1.4p-23f, 0x0002},
      {"subnormal carry into the smallest normal", 0x1.ffffp-15f, 0x0400},
      {"1 + 2^-11 ties to even 1", 1.0f + 0x1p-11f, 0x3c00},
      {"1 + 3 * 2^-11 ties to even (up)", 1.0f + 0x3p-11f, 0x3c02},
      {"1 + 2^-11 + tiny rounds up", 1.0f + 0x1p-11f + 0x1p-20f, 0x3c01},
      {"mantissa carry bumps the exponent", 2.0f - 0x1p-12f, 0x4000},
      {"wind speed 12.34", 12.34f, 0x4a2c},
  };
  for (const Case& c : cases) {
    EXPECT_EQ(float_to_half(c.x), c.half) << c.name;
  }
}

TEST(Binary16, NanStaysNanWithItsSign) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const std::uint16_t h = float_to_half(nan);
  EXPECT_EQ(h & 0x7c00, 0x7c00);
  EXPECT_NE(h & 0x03ff, 0);
  EXPECT_EQ(h & 0x8000, 0);
  EXPECT_NE(float_to_half(-nan) & 0x8000, 0);
  // A payload that lives only in the low 13 bits must not turn the NaN into an infinity.
  EXPECT_NE(float_to_half(std::bit_cast<float>(0x7f800001u)) & 0x03ff, 0);
  EXPECT_TRUE(std::isnan(half_to_float(h)));
}

// Every half widens to a float that narrows back to the same half (NaNs aside).
TEST(Binary16, EveryHalfRoundTrips) {
  for (std::uint32_t h = 0; h <= 0xffff; ++h) {
    const auto half = static_cast<std::uint16_t>(h);
    const float f = half_to_float(half);
    if ((half & 0x7c00) == 0x7c00 && (half & 0x3ff) != 0) {
      EXPECT_TRUE(std::isnan(f)) << h;
      continue;
    }
    ASSERT_EQ(float_to_half(f), half) << "half 0x" << std::hex << h;
  }
}

// The widening is exact: it agrees with the format's definition, sign * m * 2^(e-25).
TEST(Binary16, WideningMatchesTheDefinition) {
  for (std::uint32_t h = 0; h < 0x7c00; ++h) {
    const int e = static_cast<int>(h >> 10);
    const int m = static_cast<int>(h & 0x3ff);
    const double expect = e == 0 ? std::ldexp(m, -24) : std::ldexp(1024 + m, e - 25);
    ASSERT_EQ(static_cast<double>(half_to_float(static_cast<std::uint16_t>(h))), expect) << h;
    ASSERT_EQ(static_cast<double>(half_to_float(static_cast<std::uint16_t>(h | 0x8000))), -expect);
  }
}

// Round to nearest, ties to even, checked against the neighbouring halves for random floats
// over the whole finite range: a truncating conversion fails on about half of them.
TEST(Binary16, RoundsToTheNearestHalfTiesToEven) {
  std::mt19937 rng(20261218);
  std::uniform_int_distribution<std::uint32_t> bits(0, 0x477fefffu);  // |x| < 65520, finite
  for (int i = 0; i < 200000; ++i) {
    const std::uint32_t b = bits(rng) | ((i & 1) ? 0x80000000u : 0u);
    const float x = std::bit_cast<float>(b);
    const std::uint16_t h = float_to_half(x);
    const auto got = static_cast<double>(half_to_float(h));
    const double mag = std::fabs(static_cast<double>(x));
    const auto up = static_cast<std::uint16_t>((h & 0x7fff) + 1);
    const double err = std::fabs(std::fabs(got) - mag);
    ASSERT_LE(err, std::fabs(static_cast<double>(half_to_float(up)) - mag)) << x;
    if ((h & 0x7fff) != 0) {
      const auto down = static_cast<std::uint16_t>((h & 0x7fff) - 1);
      const double err_down = std::fabs(static_cast<double>(half_to_float(down)) - mag);
      ASSERT_LE(err, err_down) << x;
      if (err == err_down) {
        ASSERT_EQ(h & 1, 0) << "tie not to even: " << x;
      }
    }
    ASSERT_EQ(std::signbit(got), std::signbit(x)) << x;
  }
}

TEST(Binary16, ArraysConvertElementWise) {
  const float in[] = {1.0f, -0.1f, 3.5f};
  std::uint16_t halves[3] = {};
  float back[3] = {};
  floats_to_halves(in, halves);
  halves_to_floats(halves, back);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(halves[i], float_to_half(in[i]));
    EXPECT_EQ(back[i], half_to_float(halves[i]));
  }
}

}  // namespace
}  // namespace windlog::protocol
