#include "bench/loadgen/frame_header.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <vector>

namespace windlog::loadgen {
namespace {

// A frame laid out byte by byte from docs/protocol.md section 4 (not with the daemon's encoder).
std::vector<std::byte> frame(std::uint16_t nx, std::uint16_t ny, std::uint8_t components,
                             std::uint64_t seq, std::int64_t server_time_us,
                             std::uint8_t encoding = 0) {
  const std::size_t count = (components & 1u ? 1u : 0u) + (components & 2u ? 1u : 0u);
  const std::size_t value_bytes = encoding == 1 ? 2 : 4;
  std::vector<std::byte> b(64 + value_bytes * std::size_t{nx} * ny * count);
  auto put = [&](std::size_t offset, auto v) { std::memcpy(b.data() + offset, &v, sizeof v); };
  std::memcpy(b.data(), "WLF1", 4);
  put(4, std::uint16_t{1});
  put(6, std::uint16_t{64});
  put(8, seq);
  put(16, server_time_us);
  put(32, nx);
  put(34, ny);
  put(36, components);
  put(38, encoding);
  return b;
}

TEST(FrameHeader, ReadsSeqTimeAndGridFromTheDocumentedOffsets) {
  const auto b = frame(64, 32, 3, 0x0102030405060708ULL, 1'765'600'000'123'456LL);
  const auto f = parse_frame(b);
  ASSERT_TRUE(f.has_value());
  EXPECT_EQ(f->seq, 0x0102030405060708ULL);
  EXPECT_EQ(f->server_time_us, 1'765'600'000'123'456LL);
  EXPECT_EQ(f->nx, 64);
  EXPECT_EQ(f->ny, 32);
  EXPECT_EQ(f->components, 3);
}

TEST(FrameHeader, SizeMustMatchTheGridAndComponents) {
  auto u_only = frame(8, 8, 1, 0, 0);
  EXPECT_TRUE(parse_frame(u_only).has_value());
  u_only.push_back(std::byte{0});
  EXPECT_FALSE(parse_frame(u_only).has_value());
  const auto uv = frame(8, 8, 3, 0, 0);
  EXPECT_FALSE(parse_frame(std::span(uv).first(uv.size() - 4)).has_value());
}

TEST(FrameHeader, RejectsBadMagicVersionAndShortInput) {
  auto bad_magic = frame(4, 4, 3, 0, 0);
  bad_magic[3] = std::byte{'2'};
  EXPECT_FALSE(parse_frame(bad_magic).has_value());
  auto bad_version = frame(4, 4, 3, 0, 0);
  bad_version[4] = std::byte{2};
  EXPECT_FALSE(parse_frame(bad_version).has_value());
  const auto b = frame(4, 4, 3, 0, 0);
  EXPECT_FALSE(parse_frame(std::span(b).first(63)).has_value());
}

TEST(FrameHeader, F16FramesAreHalfTheArrayBytes) {
  const auto half = frame(8, 8, 3, 0, 0, 1);
  ASSERT_EQ(half.size(), 64u + 2 * 64 * 2);
  const auto f = parse_frame(half);
  ASSERT_TRUE(f.has_value());
  EXPECT_EQ(f->encoding, 1);
  auto labelled_f32 = half;
  labelled_f32[38] = std::byte{0};
  EXPECT_FALSE(parse_frame(labelled_f32).has_value());
  auto unknown = half;
  unknown[38] = std::byte{2};
  EXPECT_FALSE(parse_frame(unknown).has_value());
}

}  // namespace
}  // namespace windlog::loadgen
