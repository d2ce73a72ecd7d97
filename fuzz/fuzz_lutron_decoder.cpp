// Fuzz target: decode() of any 16 bytes. Inputs shorter than a frame are padded into a frame
// skeleton (STX '4' ... CR) so most executions reach the content checks.
// Properties of every accepted frame:
//   - value and si are finite; value == +-digits / 10^decimals; the unit is the table's entry
//     for the frame's code;
//   - encode_fields() of the decoded fields gives back the same 16 bytes (decode is injective);
//   - encode_value() of the decoded value re-decodes to the same value.
// A rejected frame is rejected with a single, documented outcome (never kOk, kBadLength).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "drivers/lutron/decoder.hpp"
#include "drivers/lutron/encoder.hpp"
#include "fuzz/check.hpp"

using namespace windlog::lutron;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  RawFrame frame{};
  if (size >= kFrameSize) {
    std::memcpy(frame.data(), data, kFrameSize);
  } else {
    frame[kPosStx] = kStx;
    frame[kPosConstant] = kConstant;
    frame[kPosCr] = kCr;
    std::memcpy(frame.data() + kPosDisplay, data, std::min(size, kPosCr - kPosDisplay));
  }
  const auto reading = decode(frame);
  if (!reading) {
    const FrameOutcome o = reading.error();
    FUZZ_CHECK(o != FrameOutcome::kOk && o != FrameOutcome::kBadLength,
               "decoder returned a lexer-only outcome");
    return 0;
  }
  const Reading& r = *reading;
  FUZZ_CHECK(std::isfinite(r.value) && std::isfinite(r.si), "decoded value is not finite");
  FUZZ_CHECK(r.decimals >= 0 && r.decimals <= kMaxDecimals, "decimals out of range");
  FUZZ_CHECK(r.digits < 100000000u, "more than eight digits");
  const double magnitude = static_cast<double>(r.digits) / std::pow(10.0, r.decimals);
  FUZZ_CHECK(std::fabs(r.value) == magnitude, "value is not digits / 10^decimals");
  FUZZ_CHECK(r.value <= 0 || !r.negative, "negative flag with a positive value");
  FUZZ_CHECK(r.value >= 0 || r.negative, "negative value without the flag");
  const auto unit = unit_by_code(r.unit_code);
  FUZZ_CHECK(unit && unit->code == r.unit.code, "unit is not the table's entry for the code");

  const auto again = encode_fields(r.display, r.unit_code, r.negative, r.decimals, r.digits);
  FUZZ_CHECK(again.has_value(), "encode_fields rejects decoded fields");
  FUZZ_CHECK(*again == frame, "encode_fields(decode(frame)) != frame");

  const auto by_value = encode_value(r.display, r.unit, r.value, r.decimals);
  FUZZ_CHECK(by_value.has_value(), "encode_value rejects a decoded value");
  FUZZ_CHECK(by_value->value == r.value, "encode_value changed the value");
  const auto redecoded = decode(by_value->frame);
  FUZZ_CHECK(redecoded && redecoded->value == r.value && redecoded->si == r.si,
             "decode(encode_value(value)) != value");
  return 0;
}
