#pragma once
// Reading -> 16-byte Lutron frame, the inverse of decode(). Used by am4204-sim and the tests.
// Pure.

#include <cstdint>
#include <string_view>

#include "common/expected.hpp"
#include "drivers/lutron/frame.hpp"
#include "drivers/lutron/units.hpp"

namespace windlog::lutron {

enum class EncodeError {
  kBadDisplay,   // display is not '1' or '2'
  kBadUnitCode,  // the code is not exactly two characters
  kBadDecimals,  // outside 0..3
  kOutOfRange,   // |value| * 10^decimals does not fit in 8 digits, or is not finite
};

// The raw fields: digits must be < 10^8.
Expected<RawFrame, EncodeError> encode_fields(char display, std::string_view unit_code,
                                              bool negative, int decimals, std::uint32_t digits);

// A displayed value, rounded half away from zero to `decimals`. `value` is what decode() of the
// returned frame yields as Reading::value (exactly, as a double).
struct EncodedValue {
  RawFrame frame{};
  double value = 0;
  std::uint32_t digits = 0;
  bool negative = false;
};
Expected<EncodedValue, EncodeError> encode_value(char display, const UnitInfo& unit, double value,
                                                 int decimals);

}  // namespace windlog::lutron
