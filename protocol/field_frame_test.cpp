#include "protocol/field_frame.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <limits>
#include <numeric>

#include "protocol/binary16.hpp"

namespace windlog::protocol {
namespace {

FieldFrameHeader sample_header() {
  FieldFrameHeader h;
  h.seq = 0x0102030405060708ull;
  h.server_time_us = 1765600000123456;
  h.field_time_s = 12.5;
  h.nx = 3;
  h.ny = 2;
  h.components = kComponentU | kComponentV;
  h.flags = kFlagDefaultModel;
  h.dx_m = 0.25f;
  h.dy_m = 0.5f;
  h.height_m = 0.5f;
  h.mean_speed_ms = 2.75f;
  h.direction_deg = 270.0f;
  h.rate_hz = 60.0f;
  return h;
}

TEST(FieldFrame, LayoutMatchesTheDocumentedOffsets) {
  const FieldFrameHeader h = sample_header();
  std::vector<float> u(6), v(6);
  std::iota(u.begin(), u.end(), 1.0f);
  std::iota(v.begin(), v.end(), -6.0f);
  const auto bytes = encode_field_frame(h, u, v);
  ASSERT_EQ(bytes.size(), 64u + 2 * 6 * 4);
  EXPECT_EQ(std::memcmp(bytes.data(), "WLF1", 4), 0);
  // Little-endian u16 version = 1 at offset 4, header size 64 at 6.
  EXPECT_EQ(std::to_integer<int>(bytes[4]), 1);
  EXPECT_EQ(std::to_integer<int>(bytes[5]), 0);
  EXPECT_EQ(std::to_integer<int>(bytes[6]), 64);
  // seq's least significant byte first.
  EXPECT_EQ(std::to_integer<int>(bytes[8]), 0x08);
  EXPECT_EQ(std::to_integer<int>(bytes[15]), 0x01);
  EXPECT_EQ(std::to_integer<int>(bytes[32]), 3);  // nx
  EXPECT_EQ(std::to_integer<int>(bytes[34]), 2);  // ny
  EXPECT_EQ(std::to_integer<int>(bytes[36]), 3);  // u and v
  EXPECT_EQ(std::to_integer<int>(bytes[37]), 1);  // default model flag
  float first_u = 0, first_v = 0, dir = 0;
  std::memcpy(&first_u, bytes.data() + 64, 4);
  std::memcpy(&first_v, bytes.data() + 64 + 6 * 4, 4);
  std::memcpy(&dir, bytes.data() + 56, 4);
  EXPECT_EQ(first_u, 1.0f);
  EXPECT_EQ(first_v, -6.0f);
  EXPECT_EQ(dir, 270.0f);
}

TEST(FieldFrame, RoundTrips) {
  const FieldFrameHeader h = sample_header();
  std::vector<float> u{1, 2, 3, 4, 5, 6}, v{6, 5, 4, 3, 2, 1};
  const auto bytes = encode_field_frame(h, u, v);
  auto f = decode_field_frame(bytes);
  ASSERT_TRUE(f);
  EXPECT_EQ(f->header.seq, h.seq);
  EXPECT_EQ(f->header.server_time_us, h.server_time_us);
  EXPECT_EQ(f->header.field_time_s, h.field_time_s);
  EXPECT_EQ(f->header.nx, 3);
  EXPECT_EQ(f->header.ny, 2);
  EXPECT_EQ(f->header.mean_speed_ms, h.mean_speed_ms);
  EXPECT_EQ(f->u, u);
  EXPECT_EQ(f->v, v);
}

TEST(FieldFrame, OnlyPresentComponentsAreWritten) {
  FieldFrameHeader h = sample_header();
  h.components = kComponentV;
  std::vector<float> v{6, 5, 4, 3, 2, 1};
  const auto bytes = encode_field_frame(h, {}, v);
  ASSERT_EQ(bytes.size(), field_frame_bytes(3, 2, kComponentV));
  auto f = decode_field_frame(bytes);
  ASSERT_TRUE(f);
  EXPECT_TRUE(f->u.empty());
  EXPECT_EQ(f->v, v);
}

TEST(FieldFrame, ShortArraysAreRefused) {
  const FieldFrameHeader h = sample_header();
  std::vector<float> u(5), v(6);
  EXPECT_TRUE(encode_field_frame(h, u, v).empty());
}

TEST(FieldFrame, DecodeRejectsDamagedFrames) {
  const FieldFrameHeader h = sample_header();
  std::vector<float> u(6), v(6);
  auto bytes = encode_field_frame(h, u, v);

  EXPECT_EQ(decode_field_frame(std::span(bytes).first(63)).error().code,
            FieldFrameError::kTooShort);
  EXPECT_EQ(decode_field_frame(std::span(bytes).first(bytes.size() - 1)).error().code,
            FieldFrameError::kBadSize);
  auto bad_magic = bytes;
  bad_magic[0] = std::byte{'X'};
  EXPECT_EQ(decode_field_frame(bad_magic).error().code, FieldFrameError::kBadMagic);
  auto bad_version = bytes;
  bad_version[4] = std::byte{2};
  EXPECT_EQ(decode_field_frame(bad_version).error().code, FieldFrameError::kBadVersion);
}

TEST(FieldFrame, F32FramesKeepByte38Zero) {
  // Clients written before encodings read byte 38 as reserved: an f32 frame must not change.
  const auto bytes =
      encode_field_frame(sample_header(), std::vector<float>(6, 1.0f), std::vector<float>(6, 2.0f));
  ASSERT_EQ(bytes.size(), 64u + 2 * 6 * 4);
  EXPECT_EQ(std::to_integer<int>(bytes[38]), 0);
  EXPECT_EQ(std::to_integer<int>(bytes[39]), 0);
}

TEST(FieldFrame, F16LayoutIsHalvesAfterTheHeader) {
  FieldFrameHeader h = sample_header();
  h.encoding = FrameEncoding::kF16;
  const std::vector<float> u{1.0f, 0.1f, -2.5f, 12.34f, 1e6f, 0.0f};
  const std::vector<float> v{-0.1f, 3.0f, 4.0f, 5.0f, 6.0f, 7.0f};
  const auto bytes = encode_field_frame(h, u, v);
  ASSERT_EQ(bytes.size(), 64u + 2 * 6 * 2);
  ASSERT_EQ(bytes.size(), field_frame_bytes(3, 2, kComponentU | kComponentV, FrameEncoding::kF16));
  EXPECT_EQ(std::to_integer<int>(bytes[38]), 1);
  EXPECT_EQ(std::to_integer<int>(bytes[39]), 0);
  // u[1] = 0.1 is 0x2e66 (rounded up from 0x2e66.66...), little-endian, at 64 + 2.
  EXPECT_EQ(std::to_integer<int>(bytes[66]), 0x66);
  EXPECT_EQ(std::to_integer<int>(bytes[67]), 0x2e);
  for (std::size_t i = 0; i < 6; ++i) {
    std::uint16_t hu = 0, hv = 0;
    std::memcpy(&hu, bytes.data() + 64 + 2 * i, 2);
    std::memcpy(&hv, bytes.data() + 64 + 12 + 2 * i, 2);
    EXPECT_EQ(hu, float_to_half(u[i])) << i;
    EXPECT_EQ(hv, float_to_half(v[i])) << i;
  }
  auto f = decode_field_frame(bytes);
  ASSERT_TRUE(f) << f.error().message;
  EXPECT_EQ(f->header.encoding, FrameEncoding::kF16);
  EXPECT_EQ(f->header.seq, h.seq);
  EXPECT_EQ(f->u[0], 1.0f);
  EXPECT_EQ(f->u[1], half_to_float(0x2e66));
  EXPECT_EQ(f->u[4], std::numeric_limits<float>::infinity());  // above 65504: documented
  EXPECT_EQ(f->v[1], 3.0f);
}

TEST(FieldFrame, DecodeRejectsAnUnknownEncodingAndAMismatchedSize) {
  FieldFrameHeader h = sample_header();
  h.encoding = FrameEncoding::kF16;
  auto bytes = encode_field_frame(h, std::vector<float>(6, 1.0f), std::vector<float>(6, 2.0f));
  auto unknown = bytes;
  unknown[38] = std::byte{2};
  EXPECT_EQ(decode_field_frame(unknown).error().code, FieldFrameError::kBadEncoding);
  // An f16 payload labelled f32 is half the size the grid needs.
  auto mislabelled = bytes;
  mislabelled[38] = std::byte{0};
  EXPECT_EQ(decode_field_frame(mislabelled).error().code, FieldFrameError::kBadSize);
}

}  // namespace
}  // namespace windlog::protocol
