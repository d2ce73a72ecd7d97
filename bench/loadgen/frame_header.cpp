#include "bench/loadgen/frame_header.hpp"

#include <bit>
#include <cstring>

namespace windlog::loadgen {
namespace {

static_assert(std::endian::native == std::endian::little, "the frame is little-endian");

template <class T>
T load(std::span<const std::byte> b, std::size_t offset) {
  T v;
  std::memcpy(&v, b.data() + offset, sizeof v);
  return v;
}

constexpr std::size_t kMinHeaderBytes = 64;

}  // namespace

std::optional<FrameInfo> parse_frame(std::span<const std::byte> bytes) {
  if (bytes.size() < kMinHeaderBytes) return std::nullopt;
  if (std::memcmp(bytes.data(), "WLF1", 4) != 0) return std::nullopt;
  if (load<std::uint16_t>(bytes, 4) != 1) return std::nullopt;
  const auto header_bytes = load<std::uint16_t>(bytes, 6);
  if (header_bytes < kMinHeaderBytes) return std::nullopt;
  FrameInfo f;
  f.seq = load<std::uint64_t>(bytes, 8);
  f.server_time_us = load<std::int64_t>(bytes, 16);
  f.nx = load<std::uint16_t>(bytes, 32);
  f.ny = load<std::uint16_t>(bytes, 34);
  f.components = load<std::uint8_t>(bytes, 36);
  f.encoding = load<std::uint8_t>(bytes, 38);
  if (f.encoding > 1) return std::nullopt;
  const std::size_t count = ((f.components & 1u) ? 1u : 0u) + ((f.components & 2u) ? 1u : 0u);
  const std::size_t value_bytes = f.encoding == 1 ? 2 : 4;
  const std::size_t expected = header_bytes + value_bytes * f.nx * f.ny * count;
  if (bytes.size() != expected) return std::nullopt;
  return f;
}

}  // namespace windlog::loadgen
