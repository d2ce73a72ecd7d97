#include "protocol/field_frame.hpp"

#include <bit>
#include <cstring>

#include "protocol/binary16.hpp"

namespace windlog::protocol {
namespace {

static_assert(std::endian::native == std::endian::little,
              "frame encoding assumes a little-endian host (byte-swap here to port)");

template <class T>
void put(std::vector<std::byte>& out, std::size_t offset, T value) {
  std::memcpy(out.data() + offset, &value, sizeof(T));
}

template <class T>
T get(std::span<const std::byte> in, std::size_t offset) {
  T value;
  std::memcpy(&value, in.data() + offset, sizeof(T));
  return value;
}

}  // namespace

int component_count(std::uint8_t components) {
  return ((components & kComponentU) ? 1 : 0) + ((components & kComponentV) ? 1 : 0);
}

std::size_t value_bytes(FrameEncoding encoding) {
  return encoding == FrameEncoding::kF16 ? sizeof(std::uint16_t) : sizeof(float);
}

std::size_t field_frame_bytes(std::uint16_t nx, std::uint16_t ny, std::uint8_t components,
                              FrameEncoding encoding) {
  return kFieldFrameHeaderBytes + value_bytes(encoding) * std::size_t{nx} * ny *
                                      static_cast<std::size_t>(component_count(components));
}

std::vector<std::byte> encode_field_frame(const FieldFrameHeader& h, std::span<const float> u,
                                          std::span<const float> v) {
  const std::size_t cells = std::size_t{h.nx} * h.ny;
  const bool has_u = (h.components & kComponentU) != 0;
  const bool has_v = (h.components & kComponentV) != 0;
  if ((has_u && u.size() < cells) || (has_v && v.size() < cells)) return {};

  std::vector<std::byte> out(field_frame_bytes(h.nx, h.ny, h.components, h.encoding));
  std::memcpy(out.data(), kFieldFrameMagic, 4);
  put<std::uint16_t>(out, 4, kFieldFrameVersion);
  put<std::uint16_t>(out, 6, static_cast<std::uint16_t>(kFieldFrameHeaderBytes));
  put<std::uint64_t>(out, 8, h.seq);
  put<std::int64_t>(out, 16, h.server_time_us);
  put<double>(out, 24, h.field_time_s);
  put<std::uint16_t>(out, 32, h.nx);
  put<std::uint16_t>(out, 34, h.ny);
  put<std::uint8_t>(out, 36, h.components & (kComponentU | kComponentV));
  put<std::uint8_t>(out, 37, h.flags);
  put<std::uint8_t>(out, kEncodingOffset, static_cast<std::uint8_t>(h.encoding));
  put<std::uint8_t>(out, 39, 0);
  put<float>(out, 40, h.dx_m);
  put<float>(out, 44, h.dy_m);
  put<float>(out, 48, h.height_m);
  put<float>(out, 52, h.mean_speed_ms);
  put<float>(out, 56, h.direction_deg);
  put<float>(out, 60, h.rate_hz);
  std::size_t offset = kFieldFrameHeaderBytes;
  auto write_array = [&](std::span<const float> values) {
    if (h.encoding == FrameEncoding::kF16) {
      for (std::size_t i = 0; i < cells; ++i) {
        put<std::uint16_t>(out, offset + 2 * i, float_to_half(values[i]));
      }
    } else {
      std::memcpy(out.data() + offset, values.data(), cells * sizeof(float));
    }
    offset += cells * value_bytes(h.encoding);
  };
  if (has_u) write_array(u);
  if (has_v) write_array(v);
  return out;
}

Expected<FieldFrame, FieldFrameDecodeError> decode_field_frame(std::span<const std::byte> bytes) {
  if (bytes.size() < kFieldFrameHeaderBytes) {
    return unexpected(
        FieldFrameDecodeError{FieldFrameError::kTooShort, "shorter than the 64-byte header"});
  }
  if (std::memcmp(bytes.data(), kFieldFrameMagic, 4) != 0) {
    return unexpected(FieldFrameDecodeError{FieldFrameError::kBadMagic, "magic is not WLF1"});
  }
  if (get<std::uint16_t>(bytes, 4) != kFieldFrameVersion) {
    return unexpected(
        FieldFrameDecodeError{FieldFrameError::kBadVersion, "unsupported frame version"});
  }
  const auto header_bytes = get<std::uint16_t>(bytes, 6);
  if (header_bytes < kFieldFrameHeaderBytes) {
    return unexpected(FieldFrameDecodeError{FieldFrameError::kBadSize, "header_bytes below 64"});
  }
  FieldFrame f;
  FieldFrameHeader& h = f.header;
  h.seq = get<std::uint64_t>(bytes, 8);
  h.server_time_us = get<std::int64_t>(bytes, 16);
  h.field_time_s = get<double>(bytes, 24);
  h.nx = get<std::uint16_t>(bytes, 32);
  h.ny = get<std::uint16_t>(bytes, 34);
  h.components = get<std::uint8_t>(bytes, 36);
  h.flags = get<std::uint8_t>(bytes, 37);
  const auto encoding = get<std::uint8_t>(bytes, kEncodingOffset);
  if (encoding > static_cast<std::uint8_t>(FrameEncoding::kF16)) {
    return unexpected(FieldFrameDecodeError{
        FieldFrameError::kBadEncoding,
        "unknown encoding " + std::to_string(encoding) + " (0 = f32, 1 = f16)"});
  }
  h.encoding = static_cast<FrameEncoding>(encoding);
  h.dx_m = get<float>(bytes, 40);
  h.dy_m = get<float>(bytes, 44);
  h.height_m = get<float>(bytes, 48);
  h.mean_speed_ms = get<float>(bytes, 52);
  h.direction_deg = get<float>(bytes, 56);
  h.rate_hz = get<float>(bytes, 60);

  const std::size_t cells = std::size_t{h.nx} * h.ny;
  const std::size_t expected_size =
      header_bytes +
      value_bytes(h.encoding) * cells * static_cast<std::size_t>(component_count(h.components));
  if (bytes.size() != expected_size) {
    return unexpected(FieldFrameDecodeError{
        FieldFrameError::kBadSize, "length " + std::to_string(bytes.size()) +
                                       " != " + std::to_string(expected_size) + " for the grid"});
  }
  std::size_t offset = header_bytes;
  auto read_array = [&](std::vector<float>& dst) {
    dst.resize(cells);
    if (h.encoding == FrameEncoding::kF16) {
      for (std::size_t i = 0; i < cells; ++i) {
        dst[i] = half_to_float(get<std::uint16_t>(bytes, offset + 2 * i));
      }
    } else {
      std::memcpy(dst.data(), bytes.data() + offset, cells * sizeof(float));
    }
    offset += cells * value_bytes(h.encoding);
  };
  if (h.components & kComponentU) read_array(f.u);
  if (h.components & kComponentV) read_array(f.v);
  return f;
}

}  // namespace windlog::protocol
