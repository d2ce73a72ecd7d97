#pragma once
// The part of a protocol-v1 binary frame (docs/protocol.md section 4) the load generator needs:
// header fields for sequence and latency, and a size check against the grid. Written from the
// document, independently of the daemon's encoder, so the load test also checks the contract.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>

namespace windlog::loadgen {

struct FrameInfo {
  std::uint64_t seq = 0;
  std::int64_t server_time_us = 0;  // Unix time (host clock) when the server encoded the frame
  std::uint16_t nx = 0, ny = 0;
  std::uint8_t components = 0;  // bit 0 u, bit 1 v
  std::uint8_t encoding = 0;    // byte 38: 0 float32, 1 binary16
};

// nullopt unless bytes start with "WLF1", version 1, header_bytes >= 64, encoding 0 or 1, and the
// length is exactly header_bytes + (4 or 2) * nx * ny * (number of components).
std::optional<FrameInfo> parse_frame(std::span<const std::byte> bytes);

}  // namespace windlog::loadgen
