#pragma once
// Field frames, protocol v1 (docs/protocol.md section 4): one snapshot of the streamed wind field,
// sent as the payload of one WebSocket binary message. A 64-byte little-endian header followed by
// the arrays (u, then v), row-major, as float32 or IEEE binary16 (the header's encoding byte).
// Named "field frame" to keep it apart from the Lutron meter's serial frame
// (drivers/lutron/frame.hpp) and from the WebSocket frame that carries it. Pure functions, no I/O:
// the daemon encodes with encode_field_frame, clients and tests decode with decode_field_frame.

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "common/expected.hpp"
#include "protocol/frame_encoding.hpp"

namespace windlog::protocol {

inline constexpr std::uint8_t kFieldFrameMagic[4] = {'W', 'L', 'F', '1'};
inline constexpr std::uint16_t kFieldFrameVersion = 1;
inline constexpr std::size_t kFieldFrameHeaderBytes = 64;

inline constexpr std::uint8_t kComponentU = 1u << 0;
inline constexpr std::uint8_t kComponentV = 1u << 1;
inline constexpr std::uint8_t kFlagDefaultModel = 1u << 0;
inline constexpr std::uint8_t kFlagDeviceOffline = 1u << 1;

// The header byte that holds the FrameEncoding (reserved and 0 before encodings existed, so f32
// frames are byte for byte what they were).
inline constexpr std::size_t kEncodingOffset = 38;
std::size_t value_bytes(FrameEncoding encoding);  // 4 or 2

struct FieldFrameHeader {
  std::uint64_t seq = 0;
  std::int64_t server_time_us = 0;  // Unix time, microseconds
  double field_time_s = 0;
  std::uint16_t nx = 0, ny = 0;
  std::uint8_t components = kComponentU | kComponentV;
  std::uint8_t flags = 0;
  FrameEncoding encoding = FrameEncoding::kF32;
  float dx_m = 0, dy_m = 0, height_m = 0;
  float mean_speed_ms = 0, direction_deg = 0, rate_hz = 0;
};

int component_count(std::uint8_t components);
// 64 + value_bytes(encoding) * nx * ny * component_count(components).
std::size_t field_frame_bytes(std::uint16_t nx, std::uint16_t ny, std::uint8_t components,
                              FrameEncoding encoding = FrameEncoding::kF32);

// Encode header and arrays into one buffer, in h.encoding (f16: protocol/binary16.hpp rounding).
// u (and v) must hold nx*ny values when their component bit is set; an absent component's span
// is ignored. Requires the spans to be large enough (checked; a mismatch is a programming error
// and yields an empty buffer).
std::vector<std::byte> encode_field_frame(const FieldFrameHeader& h, std::span<const float> u,
                                          std::span<const float> v);

enum class FieldFrameError { kTooShort, kBadMagic, kBadVersion, kBadSize, kBadEncoding };
struct FieldFrameDecodeError {
  FieldFrameError code;
  std::string message;
};

// A decoded field frame: the header and copies of its arrays, as floats whatever the encoding
// (an f16 value widens exactly).
struct FieldFrame {
  FieldFrameHeader header;
  std::vector<float> u;  // empty when absent
  std::vector<float> v;
};

// Parse a frame; checks magic, version, header size, encoding and that the length matches the
// grid.
Expected<FieldFrame, FieldFrameDecodeError> decode_field_frame(std::span<const std::byte> bytes);

}  // namespace windlog::protocol
