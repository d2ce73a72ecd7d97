#include "drivers/lutron/decoder.hpp"

namespace windlog::lutron {
namespace {

bool is_digit(std::uint8_t c) {
  return c >= '0' && c <= '9';
}

constexpr double kPow10[kMaxDecimals + 1] = {1.0, 10.0, 100.0, 1000.0};

}  // namespace

std::string_view display_name(char display) {
  if (display == kDisplayUpper) return "upper";
  if (display == kDisplayLower) return "lower";
  return "unknown";
}

Expected<Reading, FrameOutcome> decode(const RawFrame& frame) {
  if (frame[kPosStx] != kStx || frame[kPosConstant] != kConstant || frame[kPosCr] != kCr) {
    return unexpected(FrameOutcome::kBadFraming);
  }
  Reading r;
  r.display = static_cast<char>(frame[kPosDisplay]);
  if (r.display != kDisplayUpper && r.display != kDisplayLower) {
    return unexpected(FrameOutcome::kBadDisplay);
  }
  r.unit_code = {static_cast<char>(frame[kPosUnit]), static_cast<char>(frame[kPosUnit + 1])};
  const auto unit = unit_by_code(r.unit_code);
  if (!unit) return unexpected(FrameOutcome::kUnknownUnit);
  r.unit = *unit;

  if (!is_digit(frame[kPosPolarity]) || !is_digit(frame[kPosDecimals])) {
    return unexpected(FrameOutcome::kNonDigit);
  }
  for (std::size_t i = 0; i < kReadingDigits; ++i) {
    const std::uint8_t c = frame[kPosReading + i];
    if (!is_digit(c)) return unexpected(FrameOutcome::kNonDigit);
    r.digits = r.digits * 10 + static_cast<std::uint32_t>(c - '0');
  }
  const int polarity = frame[kPosPolarity] - '0';
  if (polarity > 1) return unexpected(FrameOutcome::kBadPolarity);
  r.decimals = frame[kPosDecimals] - '0';
  if (r.decimals > kMaxDecimals) return unexpected(FrameOutcome::kBadDecimals);

  // digits / 10^d is one correctly rounded division, so it equals the parse of the decimal
  // string ("3.81") exactly; a negative zero is shown as 0.
  r.negative = polarity == 1;
  const double magnitude = static_cast<double>(r.digits) / kPow10[r.decimals];
  r.value = (r.negative && r.digits != 0) ? -magnitude : magnitude;
  r.si = r.unit.to_si(r.value);
  return r;
}

}  // namespace windlog::lutron
