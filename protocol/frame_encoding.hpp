#pragma once
// How a field frame carries its values (docs/protocol.md sections 3 and 4): the `encoding` of a
// subscribe and the header's encoding byte. Its own header so that subscriptions can name it
// without the frame codec.

#include <cstdint>
#include <optional>
#include <string_view>

namespace windlog::protocol {

// The numbers are the header byte's values; kF32 = 0 is what every frame carried before
// encodings existed (the byte was reserved, 0).
enum class FrameEncoding : std::uint8_t {
  kF32 = 0,  // IEEE binary32, 4 bytes a value
  kF16 = 1,  // IEEE binary16, 2 bytes a value (protocol/binary16.hpp)
};

// "f32", "f16" as on the wire.
constexpr std::string_view encoding_name(FrameEncoding e) {
  return e == FrameEncoding::kF16 ? "f16" : "f32";
}
constexpr std::optional<FrameEncoding> parse_encoding(std::string_view name) {
  if (name == "f32") return FrameEncoding::kF32;
  if (name == "f16") return FrameEncoding::kF16;
  return std::nullopt;
}

}  // namespace windlog::protocol
