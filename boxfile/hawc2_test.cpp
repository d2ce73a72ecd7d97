#include "boxfile/hawc2.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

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

std::vector<float> floats(const std::string& path) {
  const std::string bytes = read_bytes(path);
  std::vector<float> out(bytes.size() / 4);
  std::memcpy(out.data(), bytes.data(), out.size() * 4);
  return out;
}

// ny = 5 across, nz = 4 up, nt = 300 steps (more than one write block), distinct per component.
Box random_box(unsigned seed) {
  Box box(BoxPlane::kVertical, 5, 4, 300, 3);
  box.d1_m = 4.0;
  box.d2_m = 3.0;
  box.dt_s = 0.1;
  box.hub_speed_ms = 10.0;
  box.hub_height_m = 80.0;
  box.z_bottom_m = 74.0;  // rows at 74, 77, 80, 83: centre 78.5, hub on row 2
  for (std::size_t iz = 0; iz < 4; ++iz) box.mean_u_ms[iz] = 10.0 + 0.1 * static_cast<double>(iz);
  fill_normal(box, seed);
  return box;
}

TEST(Hawc2, FilesAreNxNyNzFloatsXThenYReversedThenZ) {
  ScratchDir dir("hawc2");
  const Box box = random_box(1);
  auto written = write_hawc2(dir.file("box"), box);
  ASSERT_TRUE(written) << written.error().message;
  const std::string paths[3] = {dir.file("box_u.bin"), dir.file("box_v.bin"),
                                dir.file("box_w.bin")};
  const std::size_t nx = 300, ny = 5, nz = 4;
  for (int c = 0; c < 3; ++c) {
    ASSERT_EQ(fs::file_size(paths[c]), nx * ny * nz * 4) << paths[c];
    const std::vector<float> v = floats(paths[c]);
    std::size_t mismatches = 0;
    for (std::size_t ix = 0; ix < nx; ++ix)
      for (std::size_t jy = 0; jy < ny; ++jy)
        for (std::size_t kz = 0; kz < nz; ++kz)
          mismatches += v[(ix * ny + jy) * nz + kz] != box.series(c, ny - 1 - jy, kz)[ix];
    EXPECT_EQ(mismatches, 0u) << "component " << c;
    // The first values: plane 0, the +y column (box index ny - 1), bottom to top. No mean.
    EXPECT_EQ(v[0], box.series(c, 4, 0)[0]);
    EXPECT_EQ(v[1], box.series(c, 4, 1)[0]);
    EXPECT_EQ(v[nz], box.series(c, 3, 0)[0]);
    EXPECT_EQ(v[ny * nz], box.series(c, 4, 0)[1]);
  }
  EXPECT_EQ(written->bytes, 3 * nx * ny * nz * 4);
  EXPECT_EQ(dir.count(), 6u);  // three binaries, JSON, htc, InflowWind lines; no temporaries
}

TEST(Hawc2, JsonHasTheDimensionsSpacingsAndNames) {
  ScratchDir dir("hawc2");
  const Box box = random_box(2);
  auto written = write_hawc2(dir.file("turb"), box, {0.14, 0.03});
  ASSERT_TRUE(written) << written.error().message;
  const auto j = nlohmann::json::parse(read_bytes(dir.file("turb_hawc2.json")));
  EXPECT_EQ(j["nx"], 300);
  EXPECT_EQ(j["ny"], 5);
  EXPECT_EQ(j["nz"], 4);
  EXPECT_EQ(j["dims"], nlohmann::json({300, 5, 4}));
  EXPECT_DOUBLE_EQ(j["dx_m"].get<double>(), 1.0);  // 10 m/s * 0.1 s
  EXPECT_DOUBLE_EQ(j["dy_m"].get<double>(), 4.0);
  EXPECT_DOUBLE_EQ(j["dz_m"].get<double>(), 3.0);
  EXPECT_DOUBLE_EQ(j["ref_height_m"].get<double>(), 78.5);
  EXPECT_DOUBLE_EQ(j["z_bottom_m"].get<double>(), 74.0);
  EXPECT_DOUBLE_EQ(j["u_ref_ms"].get<double>(), 10.0 * std::pow(78.5 / 80.0, 0.14));
  EXPECT_DOUBLE_EQ(j["u_ref_ms"].get<double>(), written->u_ref_ms);
  EXPECT_EQ(j["files"]["u"], "turb_u.bin");
  EXPECT_EQ(j["files"]["w"], "turb_w.bin");
  EXPECT_EQ(j["files"]["htc"], "turb_hawc2.htc");
  EXPECT_EQ(j["files"]["inflowwind"], "turb_inflowwind.dat");
  EXPECT_EQ(j["dims_in_name"]["u"], "turb_300x5x4.u");
  EXPECT_TRUE(j["axis_order"].is_string());
  for (const char* c : {"u", "v", "w"}) {
    EXPECT_GT(j["sigma_ms"][c].get<double>(), 0.9) << c;
    EXPECT_LT(j["sigma_ms"][c].get<double>(), 1.1) << c;
  }
}

TEST(Hawc2, HtcBlockNamesTheFilesAndTheBoxDimensions) {
  ScratchDir dir("hawc2");
  ASSERT_TRUE(write_hawc2(dir.file("turb"), random_box(3)));
  const std::string htc = read_bytes(dir.file("turb_hawc2.htc"));
  for (const char* want : {"begin mann;", "filename_u ./turb_u.bin;", "filename_v ./turb_v.bin;",
                           "filename_w ./turb_w.bin;", "box_dim_u 300 1;", "box_dim_v 5 4;",
                           "box_dim_w 4 3;", "dont_scale 1;", "end mann;"})
    EXPECT_NE(htc.find(want), std::string::npos) << want << "\n" << htc;
}

TEST(Hawc2, InflowWindLinesAreInTheOrderInflowWindReadsThem) {
  ScratchDir dir("hawc2");
  auto written = write_hawc2(dir.file("turb"), random_box(4), {0.14, 0.03});
  ASSERT_TRUE(written);
  // Value first, then the key, as InflowWind's input files have them.
  std::istringstream in(read_bytes(dir.file("turb_inflowwind.dat")));
  std::vector<std::string> keys;
  std::map<std::string, std::string> values;
  for (std::string line; std::getline(in, line);) {
    std::istringstream words(line);
    std::string value, key;
    if (!(words >> value >> key) || value.front() == '=' || value.front() == '-') continue;
    keys.push_back(key);
    values[key] = value;
  }
  const std::vector<std::string> order = {
      "FileName_u",  "FileName_v", "FileName_w", "nx",         "ny",          "nz",
      "dx",          "dy",         "dz",         "RefHt_HAWC", "ScaleMethod", "SFx",
      "SFy",         "SFz",        "SigmaFx",    "SigmaFy",    "SigmaFz",     "URef",
      "WindProfile", "PLExp_HAWC", "Z0",         "XOffset"};
  EXPECT_EQ(keys, order);
  const std::map<std::string, std::string> want = {
      {"FileName_u", "\"turb_u.bin\""},
      {"FileName_w", "\"turb_w.bin\""},
      {"nx", "300"},
      {"ny", "5"},
      {"nz", "4"},
      {"dx", "1"},
      {"dy", "4"},
      {"dz", "3"},
      {"RefHt_HAWC", "78.5"},
      {"ScaleMethod", "0"},
      {"WindProfile", "2"},
      {"PLExp_HAWC", "0.14"},
      {"XOffset", "0"},
  };
  for (const auto& [key, value] : want) EXPECT_EQ(values[key], value) << key;
  EXPECT_NEAR(std::stod(values["URef"]), written->u_ref_ms, 1e-11);  // 12 digits
  EXPECT_NEAR(std::stod(values["SigmaFy"]), written->sigma_ms[1], 1e-11);
}

TEST(Hawc2, ReadsBackExactly) {
  ScratchDir dir("hawc2");
  Box box = random_box(5);
  box.periodic_time = false;
  ASSERT_TRUE(write_hawc2(dir.file("b"), box));
  auto read = read_hawc2(dir.file("b"));
  ASSERT_TRUE(read) << read.error().message;
  ASSERT_EQ(read->n1, 5u);
  ASSERT_EQ(read->n2, 4u);
  ASSERT_EQ(read->nt, 300u);
  EXPECT_DOUBLE_EQ(read->dt_s, 0.1);
  EXPECT_DOUBLE_EQ(read->z_bottom_m, 74.0);
  EXPECT_FALSE(read->periodic_time);
  for (int c = 0; c < 3; ++c)
    for (std::size_t iz = 0; iz < 4; ++iz)
      for (std::size_t iy = 0; iy < 5; ++iy)
        ASSERT_EQ(std::memcmp(read->series(c, iy, iz), box.series(c, iy, iz), 300 * 4), 0);
}

TEST(Hawc2, RefusesWhatTheFormatCannotHoldAndLeavesNothing) {
  ScratchDir dir("hawc2");
  write_bytes(dir.file("plain"), "a regular file");
  Box no_speed = random_box(6);
  no_speed.hub_speed_ms = 0.0;
  Box nan_box = random_box(6);
  nan_box.series(1, 2, 3)[299] = std::nanf("");
  Box horizontal(BoxPlane::kHorizontal, 4, 4, 4, 2);
  const Box good = random_box(6);
  struct Case {
    const char* name;
    std::string prefix;
    const Box* box;
    BoxFileErrc code;
    std::string cause;
  };
  const Case cases[] = {
      {"no speed", dir.file("a"), &no_speed, BoxFileErrc::kInvalidArgument, "hub speed"},
      {"nan", dir.file("a"), &nan_box, BoxFileErrc::kInvalidArgument, "v component"},
      {"horizontal", dir.file("a"), &horizontal, BoxFileErrc::kInvalidArgument, "horizontal"},
      {"unwritable", dir.file("plain/a"), &good, BoxFileErrc::kIo, "Not a directory"},
  };
  for (const auto& c : cases) {
    auto written = write_hawc2(c.prefix, *c.box);
    ASSERT_FALSE(written) << c.name;
    EXPECT_EQ(written.error().code, c.code) << c.name;
    EXPECT_NE(written.error().message.find(c.cause), std::string::npos)
        << c.name << ": " << written.error().message;
    EXPECT_EQ(dir.count(), 1u) << c.name;  // only "plain"
  }
}

// The child of the death test below: 0 if the write fails with its cause, leaving no file.
int write_past_the_size_limit(const ScratchDir& dir) {
  // Each binary is 24000 bytes, buffered until commit(): the refusal comes when the first one
  // is flushed there, after all six temporaries exist.
  limit_file_size(8 << 10);
  auto written = write_hawc2(dir.file("big"), random_box(7));
  const bool said_why =
      !written && written.error().message.find("File too large") != std::string::npos;
  return said_why && dir.count() == 0 ? 0 : 1;
}

TEST(Hawc2DeathTest, AFailedFileLeavesNoneOfTheSet) {
  ScratchDir dir("hawc2");
  EXPECT_EXIT(std::_Exit(write_past_the_size_limit(dir)), ::testing::ExitedWithCode(0), "");
  EXPECT_EQ(dir.count(), 0u);
}

}  // namespace
}  // namespace windlog::boxfile
