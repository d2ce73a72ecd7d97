#pragma once
// One framed 16-byte Lutron frame -> a Reading. Pure.
//
// Content checks, in this order (the first failure is the outcome):
//   1. D13 display is '1' (upper) or '2' (lower)            else kBadDisplay
//   2. D12 D11 is a code of the unit table (units.hpp)       else kUnknownUnit
//   3. D10, D9 and D8..D1 are ASCII digits                   else kNonDigit
//   4. D10 is '0' (positive) or '1' (negative)               else kBadPolarity
//   5. D9 is '0'..'3'                                        else kBadDecimals
// The lexer has already checked STX, D14 == '4' and D0 == CR; decode() re-checks them and
// returns kBadFraming so it is safe on any 16 bytes.

#include <cstdint>
#include <string>

#include "common/expected.hpp"
#include "drivers/lutron/frame.hpp"
#include "drivers/lutron/units.hpp"

namespace windlog::lutron {

struct Reading {
  char display = kDisplayUpper;  // raw D13: '1' upper (velocity), '2' lower (temperature)
  std::string unit_code;         // raw D12 D11, e.g. "08"
  UnitInfo unit{};               // the unit table entry for unit_code
  bool negative = false;         // D10 == '1'
  int decimals = 0;              // D9, 0..3
  std::uint32_t digits = 0;      // D8..D1 as an integer (00001234 -> 1234)
  double value = 0;              // displayed value: +-digits / 10^decimals, in unit
  double si = 0;                 // m/s (speed), degC (temperature), unit itself (flow)

  Quantity kind() const { return unit.quantity; }
  bool upper() const { return display == kDisplayUpper; }
};

std::string_view display_name(char display);  // "upper", "lower", "unknown"

Expected<Reading, FrameOutcome> decode(const RawFrame& frame);

}  // namespace windlog::lutron
