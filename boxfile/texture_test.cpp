#include "boxfile/texture.hpp"

#include <gtest/gtest.h>
#include <png.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <set>
#include <string>

#include "boxfile/test_support.hpp"

namespace windlog::boxfile {
namespace {

namespace fs = std::filesystem;
using testing::fill_normal;
using testing::limit_file_size;
using testing::read_bytes;
using testing::ScratchDir;
using testing::write_bytes;
using wind::Box;
using wind::BoxPlane;

// A horizontal box: n1 = 6 rows of y, n2 = 8 columns of x, 3 frames; u about a 7.5 m/s mean.
Box random_box(std::size_t n1 = 6, std::size_t n2 = 8, std::size_t nt = 3, unsigned seed = 1) {
  Box box(BoxPlane::kHorizontal, n1, n2, nt, 2);
  box.d1_m = 2.0;  // dy
  box.d2_m = 1.5;  // dx
  box.dt_s = 0.25;
  box.hub_height_m = 10.0;
  box.hub_speed_ms = 7.5;
  box.mean_u_ms.assign(n2, 7.5);
  fill_normal(box, seed);
  return box;
}

TEST(Texture, FrameNamesHaveAtLeastFiveDigits) {
  const std::pair<std::size_t, const char*> cases[] = {{0, "frame_00000.png"},
                                                       {42, "frame_00042.png"},
                                                       {99999, "frame_99999.png"},
                                                       {123456, "frame_123456.png"}};
  for (const auto& [index, name] : cases) EXPECT_EQ(texture_frame_name(index), name);
}

TEST(Texture, WritesSixteenBitGrayAlphaFramesAndTheSidecar) {
  ScratchDir dir("texture");
  auto written = write_texture(dir.file("tex"), random_box());
  ASSERT_TRUE(written) << written.error().message;
  EXPECT_EQ(dir.entries(), std::set<std::string>{"tex"});  // no temporary sibling left
  EXPECT_EQ(dir.entries("tex"), (std::set<std::string>{"frame_00000.png", "frame_00001.png",
                                                       "frame_00002.png", "texture.json"}));
  for (std::size_t k = 0; k < 3; ++k) {
    auto frame = read_texture_frame(dir.file("tex/" + texture_frame_name(k)));
    ASSERT_TRUE(frame) << frame.error().message;
    EXPECT_EQ(frame->bit_depth, 16);
    EXPECT_EQ(frame->channels, 2);
    EXPECT_EQ(frame->color_type, PNG_COLOR_TYPE_GRAY_ALPHA);
    EXPECT_EQ(frame->width, 8u);   // x
    EXPECT_EQ(frame->height, 6u);  // y
  }
  EXPECT_EQ(written->frames, 3u);
  EXPECT_EQ(written->width, 8u);
  EXPECT_EQ(written->height, 6u);
}

TEST(Texture, SidecarDescribesScalesSpacingsAndPeriods) {
  ScratchDir dir("texture");
  auto written = write_texture(dir.file("tex"), random_box());
  ASSERT_TRUE(written) << written.error().message;
  const auto j = nlohmann::json::parse(read_bytes(dir.file("tex/texture.json")));
  EXPECT_EQ(j["format"], "windlog-wind-texture");
  EXPECT_EQ(j["version"], 1);
  EXPECT_EQ(j["frames"]["count"], 3);
  EXPECT_EQ(j["frames"]["pattern"], "frame_%05d.png");
  EXPECT_EQ(j["frames"]["width"], 8);
  EXPECT_EQ(j["frames"]["height"], 6);
  ASSERT_EQ(j["channels"].size(), 2u);
  EXPECT_EQ(j["channels"][0]["name"], "u");
  EXPECT_EQ(j["channels"][0]["channel"], 0);
  EXPECT_EQ(j["channels"][1]["name"], "v");
  EXPECT_EQ(j["channels"][1]["channel"], 1);
  EXPECT_DOUBLE_EQ(j["channels"][0]["offset_ms"].get<double>(), written->channels[0].offset_ms);
  EXPECT_DOUBLE_EQ(j["channels"][1]["scale_ms"].get<double>(), written->channels[1].scale_ms);
  EXPECT_TRUE(j["formula"].get<std::string>().find("offset_ms + scale_ms * texel / 65535") !=
              std::string::npos);
  EXPECT_DOUBLE_EQ(j["dx_m"].get<double>(), 1.5);
  EXPECT_DOUBLE_EQ(j["dy_m"].get<double>(), 2.0);
  EXPECT_DOUBLE_EQ(j["dt_s"].get<double>(), 0.25);
  EXPECT_DOUBLE_EQ(j["period_s"].get<double>(), 0.75);
  EXPECT_DOUBLE_EQ(j["period_x_m"].get<double>(), 12.0);
  EXPECT_DOUBLE_EQ(j["period_y_m"].get<double>(), 12.0);
  EXPECT_DOUBLE_EQ(j["height_m"].get<double>(), 10.0);
  EXPECT_DOUBLE_EQ(j["mean_wind"]["speed_ms"].get<double>(), 7.5);
  EXPECT_EQ(j["mean_wind"]["direction"], "+x");
  EXPECT_TRUE(j["orientation"].is_string());
}

// Every texel decodes, with the sidecar's scale and offset, to the box value at row
// r = y index n1 - 1 - r and column i = x index i, within half a quantisation step.
TEST(Texture, DecodesToTheBoxWithYUpAndXRight) {
  ScratchDir dir("texture");
  const std::size_t n1 = 6, n2 = 8, nt = 3;
  Box box = random_box(n1, n2, nt, 2);
  box.series(0, n1 - 1, 0)[0] = 9.0f;   // u's maximum: top-left texel of frame 0
  box.series(0, 0, n2 - 1)[1] = -9.0f;  // u's minimum: bottom-right texel of frame 1
  ASSERT_TRUE(write_texture(dir.file("tex"), box));
  const auto j = nlohmann::json::parse(read_bytes(dir.file("tex/texture.json")));
  double offset[2], scale[2];
  for (int c = 0; c < 2; ++c) {
    offset[c] = j["channels"][c]["offset_ms"].get<double>();
    scale[c] = j["channels"][c]["scale_ms"].get<double>();
  }
  EXPECT_NEAR(offset[0], 7.5 - 9.0, 1e-9);
  EXPECT_NEAR(scale[0], 18.0, 1e-9);
  double worst[2] = {0, 0};
  for (std::size_t k = 0; k < nt; ++k) {
    auto frame = read_texture_frame(dir.file("tex/" + texture_frame_name(k)));
    ASSERT_TRUE(frame) << frame.error().message;
    if (k == 0) {
      EXPECT_EQ(frame->at(0, 0, 0), 65535);
    }
    if (k == 1) {
      EXPECT_EQ(frame->at(static_cast<std::uint32_t>(n1 - 1), n2 - 1, 0), 0);
    }
    for (std::uint32_t r = 0; r < n1; ++r)
      for (std::uint32_t i = 0; i < n2; ++i)
        for (int c = 0; c < 2; ++c) {
          const double decoded = offset[c] + scale[c] * frame->at(r, i, c) / 65535.0;
          const double want =
              (c == 0 ? 7.5 : 0.0) + static_cast<double>(box.series(c, n1 - 1 - r, i)[k]);
          worst[c] = std::max(worst[c], std::abs(decoded - want));
        }
  }
  for (int c = 0; c < 2; ++c) EXPECT_LE(worst[c], scale[c] / 65535.0 / 2.0 + 1e-9) << c;
}

TEST(Texture, FlatChannelHasScaleOne) {
  ScratchDir dir("texture");
  Box box = random_box();
  for (std::size_t i2 = 0; i2 < box.n2; ++i2)
    for (std::size_t i1 = 0; i1 < box.n1; ++i1)
      for (std::size_t t = 0; t < box.nt; ++t) box.series(1, i1, i2)[t] = 0.25f;
  auto written = write_texture(dir.file("tex"), box);
  ASSERT_TRUE(written);
  EXPECT_DOUBLE_EQ(written->channels[1].offset_ms, 0.25);
  EXPECT_DOUBLE_EQ(written->channels[1].scale_ms, 1.0);
  auto frame = read_texture_frame(dir.file("tex/frame_00001.png"));
  ASSERT_TRUE(frame);
  EXPECT_EQ(frame->at(3, 4, 1), 0);
}

TEST(Texture, RefusesAnExistingDirectoryAndLeavesItAlone) {
  ScratchDir dir("texture");
  fs::create_directory(dir.file("tex"));
  write_bytes(dir.file("tex/mine.txt"), "keep");
  auto written = write_texture(dir.file("tex"), random_box());
  ASSERT_FALSE(written);
  EXPECT_EQ(written.error().code, BoxFileErrc::kExists);
  EXPECT_NE(written.error().message.find(dir.file("tex")), std::string::npos);
  EXPECT_NE(written.error().message.find("already exists"), std::string::npos);
  EXPECT_EQ(dir.entries("tex"), std::set<std::string>{"mine.txt"});
  EXPECT_EQ(dir.entries(), std::set<std::string>{"tex"});
}

TEST(Texture, UnwritableParentLeavesNothing) {
  ScratchDir dir("texture");
  write_bytes(dir.file("plain"), "a regular file, so even root cannot make a child");
  auto written = write_texture(dir.file("plain/tex"), random_box());
  ASSERT_FALSE(written);
  EXPECT_EQ(written.error().code, BoxFileErrc::kIo);
  EXPECT_NE(written.error().message.find(dir.file("plain/tex")), std::string::npos);
  EXPECT_NE(written.error().message.find("Not a directory"), std::string::npos);
  EXPECT_EQ(dir.entries(), std::set<std::string>{"plain"});
}

TEST(Texture, RefusesBoxesThatAreNotTextures) {
  ScratchDir dir("texture");
  Box vertical(BoxPlane::kVertical, 4, 4, 4, 3);
  vertical.d1_m = vertical.d2_m = vertical.dt_s = 1.0;
  Box one(BoxPlane::kHorizontal, 4, 4, 4, 1);
  one.d1_m = one.d2_m = one.dt_s = 1.0;
  Box nan_box = random_box();
  nan_box.series(1, 0, 0)[2] = std::nanf("");
  struct Case {
    const char* name;
    const Box* box;
    std::string cause;
  };
  const Case cases[] = {{"vertical", &vertical, "vertical"},
                        {"one component", &one, "1 component"},
                        {"nan", &nan_box, "NaN"}};
  for (const auto& c : cases) {
    auto written = write_texture(dir.file("tex"), *c.box);
    ASSERT_FALSE(written) << c.name;
    EXPECT_EQ(written.error().code, BoxFileErrc::kInvalidArgument) << c.name;
    EXPECT_NE(written.error().message.find(c.cause), std::string::npos) << written.error().message;
  }
  EXPECT_TRUE(dir.entries().empty());
}

TEST(Texture, ReadingANonPngSaysSo) {
  ScratchDir dir("texture");
  write_bytes(dir.file("x.png"), "not a png at all");
  auto frame = read_texture_frame(dir.file("x.png"));
  ASSERT_FALSE(frame);
  EXPECT_EQ(frame.error().code, BoxFileErrc::kFormat);
  EXPECT_NE(frame.error().message.find(dir.file("x.png")), std::string::npos);
}

// The child of the death test below: 0 if a frame refused half way through the sequence (the
// file size limit) is reported with its cause and no directory or temporary is left.
int write_past_the_size_limit(const ScratchDir& dir) {
  limit_file_size(4 << 10);  // a 64 x 64 noise frame is about 16 KiB
  auto written = write_texture(dir.file("tex"), random_box(64, 64, 4, 3));
  const bool said_why = !written && written.error().code == BoxFileErrc::kIo &&
                        written.error().message.find("frame_00000.png") != std::string::npos &&
                        written.error().message.find("File too large") != std::string::npos;
  return said_why && dir.entries().empty() ? 0 : 1;
}

TEST(TextureDeathTest, AFrameRefusedByTheOsLeavesNothing) {
  ScratchDir dir("texture");
  EXPECT_EXIT(std::_Exit(write_past_the_size_limit(dir)), ::testing::ExitedWithCode(0), "");
  EXPECT_TRUE(dir.entries().empty());
}

}  // namespace
}  // namespace windlog::boxfile
