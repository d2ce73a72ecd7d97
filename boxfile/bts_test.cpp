#include "boxfile/bts.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "boxfile/test_support.hpp"

namespace windlog::boxfile {
namespace {

namespace fs = std::filesystem;
using testing::fill_normal;
using testing::read_bytes;
using testing::ScratchDir;
using testing::write_bytes;
using wind::Box;
using wind::BoxPlane;

template <class T>
T field(const std::string& bytes, std::size_t offset) {
  T value;
  std::memcpy(&value, bytes.data() + offset, sizeof(T));
  return value;
}

template <class T>
void set_field(std::string& bytes, std::size_t offset, T value) {
  std::memcpy(bytes.data() + offset, &value, sizeof(T));
}

// A vertical box of normal fluctuations (sigma 1.2, 0.9, 0.6 m/s) over a power-law profile.
Box random_box(std::size_t ny, std::size_t nz, std::size_t nt, unsigned seed) {
  Box box(BoxPlane::kVertical, ny, nz, nt, 3);
  box.d1_m = 4.0;
  box.d2_m = 3.5;
  box.dt_s = 0.05;
  box.hub_height_m = 90.0;
  box.hub_speed_ms = 11.4;
  box.z_bottom_m = 90.0 - 3.5 * static_cast<double>(nz - 1) / 2.0;
  box.periodic_time = false;
  for (std::size_t iz = 0; iz < nz; ++iz)
    box.mean_u_ms[iz] = 11.4 * std::pow(box.height_m(iz) / 90.0, 0.2);
  fill_normal(box, seed, {1.2f, 0.9f, 0.6f});
  return box;
}

TEST(Bts, HeaderHasEveryFieldAtItsOffset) {
  ScratchDir dir("bts");
  Box box = random_box(5, 4, 6, 1);
  auto written = write_bts(dir.file("a.bts"), box, {"hello"});
  ASSERT_TRUE(written) << written.error().message;
  const std::string bytes = read_bytes(dir.file("a.bts"));
  ASSERT_EQ(bytes.size(), 70u + 5u + 6u * 5u * 4u * 6u);
  EXPECT_EQ(written->bytes, bytes.size());
  EXPECT_EQ(field<std::int16_t>(bytes, 0), 7);
  EXPECT_EQ(field<std::int32_t>(bytes, 2), 4);   // nz
  EXPECT_EQ(field<std::int32_t>(bytes, 6), 5);   // ny
  EXPECT_EQ(field<std::int32_t>(bytes, 10), 0);  // n_tower
  EXPECT_EQ(field<std::int32_t>(bytes, 14), 6);  // nt
  EXPECT_EQ(field<float>(bytes, 18), 3.5f);      // dz
  EXPECT_EQ(field<float>(bytes, 22), 4.0f);      // dy
  EXPECT_EQ(field<float>(bytes, 26), 0.05f);     // dt
  EXPECT_EQ(field<float>(bytes, 30), 11.4f);     // u_hub
  EXPECT_EQ(field<float>(bytes, 34), 90.0f);     // z_hub
  EXPECT_EQ(field<float>(bytes, 38), static_cast<float>(box.z_bottom_m));
  for (std::size_t c = 0; c < 3; ++c) {
    EXPECT_EQ(field<float>(bytes, 42 + 8 * c), written->header.scaling[c].slope) << c;
    EXPECT_EQ(field<float>(bytes, 46 + 8 * c), written->header.scaling[c].offset) << c;
    EXPECT_DOUBLE_EQ(written->step_ms[c],
                     1.0 / static_cast<double>(written->header.scaling[c].slope));
  }
  EXPECT_EQ(field<std::int32_t>(bytes, 66), 5);  // LenDesc
  EXPECT_EQ(bytes.substr(70, 5), "hello");
}

TEST(Bts, IdSaysWhetherTheBoxIsPeriodic) {
  const std::pair<bool, std::int16_t> cases[] = {{false, 7}, {true, 8}};
  for (const auto& [periodic, id] : cases) {
    ScratchDir dir("bts");
    Box box = random_box(3, 3, 4, 2);
    box.periodic_time = periodic;
    ASSERT_TRUE(write_bts(dir.file("p.bts"), box));
    EXPECT_EQ(field<std::int16_t>(read_bytes(dir.file("p.bts")), 0), id);
    auto read = read_bts(dir.file("p.bts"));
    ASSERT_TRUE(read) << read.error().message;
    EXPECT_EQ(read->header.periodic(), periodic);
    EXPECT_EQ(read->box.periodic_time, periodic);
  }
}

// Every value an integer code 1000 c + 100 iz + 10 iy + t, with each component pinned to the
// range 0 .. 65535 at its last step, so that slope = 1, offset = -32768 and stored = code - 32768
// exactly; u's code is the mean plus the fluctuation.
TEST(Bts, DataIsTimeThenZThenYThenComponent) {
  const std::size_t ny = 3, nz = 2, nt = 5;
  Box box(BoxPlane::kVertical, ny, nz, nt, 3);
  box.d1_m = box.d2_m = 1.0;
  box.dt_s = 0.1;
  for (std::size_t iz = 0; iz < nz; ++iz) box.mean_u_ms[iz] = 8.0 + static_cast<double>(iz);
  const auto code = [](int c, std::size_t iy, std::size_t iz, std::size_t t) {
    return 1000.0 * c + 100.0 * static_cast<double>(iz) + 10.0 * static_cast<double>(iy) +
           static_cast<double>(t);
  };
  for (int c = 0; c < 3; ++c)
    for (std::size_t iz = 0; iz < nz; ++iz)
      for (std::size_t iy = 0; iy < ny; ++iy)
        for (std::size_t t = 0; t < nt; ++t) {
          double v = t + 1 < nt ? code(c, iy, iz, t) : 100.0 * c + 10.0;  // mid-range pad
          if (t + 1 == nt && iy == 0 && iz == 0) v = 0.0;
          if (t + 1 == nt && iy == ny - 1 && iz == nz - 1) v = 65535.0;
          box.series(c, iy, iz)[t] = static_cast<float>(v - (c == 0 ? box.mean_u_ms[iz] : 0.0));
        }
  ScratchDir dir("bts");
  auto written = write_bts(dir.file("order.bts"), box, {"xy"});
  ASSERT_TRUE(written) << written.error().message;
  for (const auto& s : written->header.scaling) {
    EXPECT_EQ(s.slope, 1.0f);
    EXPECT_EQ(s.offset, -32768.0f);
  }
  const std::string bytes = read_bytes(dir.file("order.bts"));
  const auto at = [&](std::size_t t, std::size_t iz, std::size_t iy, int c) {
    const std::size_t offset =
        70 + 2 + ((t * nz + iz) * ny + iy) * 6 + 2 * static_cast<std::size_t>(c);
    return field<std::int16_t>(bytes, offset) + 32768;
  };
  struct Case {
    std::size_t t, iz, iy;
    int c;
  };
  const Case known[] = {{0, 0, 0, 0}, {0, 0, 1, 0}, {0, 0, 0, 1}, {0, 1, 0, 2},
                        {1, 0, 0, 0}, {2, 1, 2, 1}, {3, 1, 1, 2}, {3, 0, 2, 0}};
  for (const auto& k : known)
    EXPECT_EQ(at(k.t, k.iz, k.iy, k.c), code(k.c, k.iy, k.iz, k.t))
        << "t " << k.t << " iz " << k.iz << " iy " << k.iy << " c " << k.c;
  EXPECT_EQ(at(0, 0, 1, 0), 10);   // the second value of the file is the next y, same z
  EXPECT_EQ(at(0, 1, 0, 0), 100);  // after a row of y comes the next z
  EXPECT_EQ(at(4, 0, 0, 1), 0);    // the pins
  EXPECT_EQ(at(4, 1, 2, 2), 65535);
}

TEST(Bts, RoundTripsWithinTheQuantisationStep) {
  ScratchDir dir("bts");
  const Box box = random_box(7, 6, 300, 3);  // more steps than one write block
  auto written = write_bts(dir.file("r.bts"), box, {"round trip"});
  ASSERT_TRUE(written) << written.error().message;
  auto read = read_bts(dir.file("r.bts"));
  ASSERT_TRUE(read) << read.error().message;
  const BtsHeader& h = read->header;
  EXPECT_EQ(h.id, 7);
  EXPECT_EQ(h.ny, 7);
  EXPECT_EQ(h.nz, 6);
  EXPECT_EQ(h.nt, 300);
  EXPECT_EQ(h.n_tower, 0);
  EXPECT_EQ(h.description, "round trip");
  const Box& b = read->box;
  ASSERT_TRUE(b.ok());
  EXPECT_EQ(b.plane, BoxPlane::kVertical);
  EXPECT_EQ(b.n1, 7u);
  EXPECT_EQ(b.n2, 6u);
  EXPECT_EQ(b.nt, 300u);
  EXPECT_FLOAT_EQ(static_cast<float>(b.d1_m), 4.0f);
  EXPECT_FLOAT_EQ(static_cast<float>(b.d2_m), 3.5f);
  EXPECT_FLOAT_EQ(static_cast<float>(b.dt_s), 0.05f);
  EXPECT_FLOAT_EQ(static_cast<float>(b.hub_speed_ms), 11.4f);
  EXPECT_FLOAT_EQ(static_cast<float>(b.z_bottom_m), static_cast<float>(box.z_bottom_m));
  EXPECT_EQ(b.mean_u_ms, std::vector<double>(6, 0.0));
  for (int c = 0; c < 3; ++c) {
    const double step = 1.0 / static_cast<double>(h.scaling[static_cast<std::size_t>(c)].slope);
    double worst = 0.0;
    for (std::size_t iz = 0; iz < 6; ++iz)
      for (std::size_t iy = 0; iy < 7; ++iy)
        for (std::size_t t = 0; t < 300; ++t) {
          const double want =
              (c == 0 ? box.mean_u_ms[iz] : 0.0) + static_cast<double>(box.series(c, iy, iz)[t]);
          const double err = std::abs(static_cast<double>(b.series(c, iy, iz)[t]) - want);
          worst = std::max(worst, err - 1e-6 * std::abs(want));  // float storage
        }
    EXPECT_LE(worst, 0.5 * step + 1e-6) << "component " << c;
  }
}

TEST(Bts, MinimumAndMaximumUseTheWholeInt16Range) {
  ScratchDir dir("bts");
  const Box box = random_box(4, 5, 64, 4);
  auto written = write_bts(dir.file("m.bts"), box);
  ASSERT_TRUE(written);
  const std::string bytes = read_bytes(dir.file("m.bts"));
  const std::size_t values = 4 * 5 * 64;
  for (int c = 0; c < 3; ++c) {
    int lo = 1 << 20, hi = -lo;
    for (std::size_t i = 0; i < values; ++i) {
      const int v = field<std::int16_t>(bytes, 70 + 6 * i + 2 * static_cast<std::size_t>(c));
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
    EXPECT_EQ(lo, -32768) << c;
    EXPECT_EQ(hi, 32767) << c;
    const auto s = written->header.scaling[static_cast<std::size_t>(c)];
    EXPECT_EQ(bts_quantise(written->min_ms[static_cast<std::size_t>(c)], s), -32768);
    EXPECT_EQ(bts_quantise(written->max_ms[static_cast<std::size_t>(c)], s), 32767);
  }
}

TEST(Bts, ConstantComponentHasSlopeOne) {
  ScratchDir dir("bts");
  Box box = random_box(3, 3, 8, 5);
  for (std::size_t iz = 0; iz < 3; ++iz)
    for (std::size_t iy = 0; iy < 3; ++iy)
      for (std::size_t t = 0; t < 8; ++t) {
        box.series(1, iy, iz)[t] = 2.5f;
        box.series(2, iy, iz)[t] = 0.0f;
      }
  auto written = write_bts(dir.file("c.bts"), box);
  ASSERT_TRUE(written);
  EXPECT_EQ(written->header.scaling[1].slope, 1.0f);
  EXPECT_EQ(written->header.scaling[1].offset, -32768.0f - 2.5f);
  EXPECT_EQ(written->header.scaling[2].slope, 1.0f);
  EXPECT_EQ(written->header.scaling[2].offset, -32768.0f);
  auto read = read_bts(dir.file("c.bts"));
  ASSERT_TRUE(read);
  EXPECT_EQ(read->box.series(1, 2, 1)[5], 2.5f);
  EXPECT_EQ(read->box.series(2, 0, 2)[7], 0.0f);
}

TEST(Bts, QuantiseRoundsToNearestTiesAwayFromZeroAndClamps) {
  const BtsScaling unit{1.0f, 0.0f};
  const std::pair<double, int> cases[] = {
      {0.49, 0},  {0.5, 1},     {-0.5, -1},     {-0.49, 0},       {2.5, 3},
      {-2.5, -3}, {1e9, 32767}, {-1e9, -32768}, {32767.4, 32767}, {-32768.6, -32768}};
  for (const auto& [value, stored] : cases) EXPECT_EQ(bts_quantise(value, unit), stored) << value;
  const BtsScaling s = bts_scaling(-3.0, 5.0);
  EXPECT_FLOAT_EQ(s.slope, 65535.0f / 8.0f);
  EXPECT_FLOAT_EQ(s.offset, -32768.0f + 3.0f * 65535.0f / 8.0f);
}

TEST(Bts, ReadsPastTowerPointsAndCountsThem) {
  ScratchDir dir("bts");
  const Box box = random_box(3, 2, 4, 6);
  ASSERT_TRUE(write_bts(dir.file("g.bts"), box, {"d"}));
  const std::string grid = read_bytes(dir.file("g.bts"));
  // The same grid with two tower points (3 int16 each) after every step's grid points.
  std::string with_tower = grid.substr(0, 71);
  set_field<std::int32_t>(with_tower, 10, 2);
  const std::size_t step_bytes = 3 * 2 * 6;
  for (std::size_t t = 0; t < 4; ++t) {
    with_tower += grid.substr(71 + t * step_bytes, step_bytes);
    with_tower += std::string(12, '\x11');
  }
  write_bytes(dir.file("t.bts"), with_tower);
  auto a = read_bts(dir.file("g.bts"));
  auto b = read_bts(dir.file("t.bts"));
  ASSERT_TRUE(a) << a.error().message;
  ASSERT_TRUE(b) << b.error().message;
  EXPECT_EQ(b->header.n_tower, 2);
  for (int c = 0; c < 3; ++c)
    for (std::size_t iz = 0; iz < 2; ++iz)
      for (std::size_t iy = 0; iy < 3; ++iy)
        for (std::size_t t = 0; t < 4; ++t)
          EXPECT_EQ(a->box.series(c, iy, iz)[t], b->box.series(c, iy, iz)[t]);
}

TEST(Bts, ReaderErrorsNameTheCause) {
  ScratchDir dir("bts");
  ASSERT_TRUE(write_bts(dir.file("good.bts"), random_box(3, 3, 4, 7), {"abc"}));
  const std::string good = read_bytes(dir.file("good.bts"));
  struct Case {
    const char* name;
    std::string bytes;
    BoxFileErrc code;
    std::string cause;
  };
  std::string bad_id = good, zero_nz = good, negative_desc = good;
  set_field<std::int16_t>(bad_id, 0, 9);
  set_field<std::int32_t>(zero_nz, 2, 0);
  set_field<std::int32_t>(negative_desc, 66, -1);
  const Case cases[] = {
      {"empty", "", BoxFileErrc::kFormat, "too short"},
      {"truncated header", good.substr(0, 40), BoxFileErrc::kFormat, "40 bytes"},
      {"truncated data", good.substr(0, good.size() - 6), BoxFileErrc::kFormat,
       "implies " + std::to_string(good.size()) + " bytes, the file has " +
           std::to_string(good.size() - 6)},
      {"trailing bytes", good + "xx", BoxFileErrc::kFormat,
       "the file has " + std::to_string(good.size() + 2)},
      {"wrong id", bad_id, BoxFileErrc::kFormat, "ID 9"},
      {"zero nz", zero_nz, BoxFileErrc::kFormat, "nz = 0"},
      {"negative LenDesc", negative_desc, BoxFileErrc::kFormat, "LenDesc = -1"},
  };
  for (const auto& c : cases) {
    const std::string path = dir.file(std::string(c.name) + ".bts");
    write_bytes(path, c.bytes);
    auto read = read_bts(path);
    ASSERT_FALSE(read) << c.name;
    EXPECT_EQ(read.error().code, c.code) << c.name;
    EXPECT_NE(read.error().message.find(path), std::string::npos) << read.error().message;
    EXPECT_NE(read.error().message.find(c.cause), std::string::npos)
        << c.name << ": " << read.error().message;
  }
  auto missing = read_bts(dir.file("missing.bts"));
  ASSERT_FALSE(missing);
  EXPECT_EQ(missing.error().code, BoxFileErrc::kIo);
  EXPECT_NE(missing.error().message.find("No such file"), std::string::npos);
}

TEST(Bts, WriterRefusesBoxesTheFormatCannotHold) {
  ScratchDir dir("bts");
  Box horizontal(BoxPlane::kHorizontal, 3, 3, 4, 2);
  horizontal.d1_m = horizontal.d2_m = horizontal.dt_s = 1.0;
  Box nan_box = random_box(3, 3, 4, 8);
  nan_box.series(2, 1, 1)[2] = std::nanf("");
  Box inf_box = random_box(3, 3, 4, 8);
  inf_box.series(0, 0, 0)[0] = INFINITY;
  Box no_dt = random_box(3, 3, 4, 8);
  no_dt.dt_s = 0.0;
  struct Case {
    const char* name;
    const Box* box;
    std::string cause;
  };
  const Case cases[] = {{"horizontal", &horizontal, "horizontal"},
                        {"nan", &nan_box, "NaN"},
                        {"inf", &inf_box, "infinite"},
                        {"dt", &no_dt, "dt"}};
  for (const auto& c : cases) {
    auto written = write_bts(dir.file("x.bts"), *c.box);
    ASSERT_FALSE(written) << c.name;
    EXPECT_EQ(written.error().code, BoxFileErrc::kInvalidArgument) << c.name;
    EXPECT_NE(written.error().message.find(c.cause), std::string::npos) << written.error().message;
    EXPECT_FALSE(fs::exists(dir.file("x.bts")));
  }
  EXPECT_TRUE(fs::is_empty(dir.path()));
}

TEST(Bts, DescriptionIsPrintableAsciiAndBounded) {
  EXPECT_EQ(sanitize_bts_description("a\tb\nc\x01\xc3\xa9"), "a b c???");
  EXPECT_EQ(sanitize_bts_description(std::string(2000, 'x')).size(), kBtsMaxDescription);
}

TEST(Bts, SummaryJsonHasTheHeaderStatisticsAndHubPoint) {
  ScratchDir dir("bts");
  const Box box = random_box(5, 5, 200, 9);  // hub at the middle row and column
  ASSERT_TRUE(write_bts(dir.file("s.bts"), box, {"summary"}));
  auto read = read_bts(dir.file("s.bts"));
  ASSERT_TRUE(read);
  const auto j = bts_summary_json(read->header, read->box);
  for (const char* key :
       {"id", "periodic", "nz", "ny", "n_tower", "nt", "dz_m", "dy_m", "dt_s", "u_hub_ms",
        "z_hub_m", "z_bottom_m", "description", "scaling", "statistics", "hub"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_EQ(j["nt"], 200);
  EXPECT_EQ(j["dt_s"], 0.05);  // the float as its shortest decimal
  EXPECT_EQ(j["description"], "summary");
  // Shortest decimals of the stored floats: they read back as exactly those floats.
  EXPECT_EQ(static_cast<float>(j["scaling"]["v"]["slope"].get<double>()),
            read->header.scaling[1].slope);
  EXPECT_EQ(static_cast<float>(j["scaling"]["w"]["offset"].get<double>()),
            read->header.scaling[2].offset);
  EXPECT_EQ(j["hub"]["iy"], 2);
  EXPECT_EQ(j["hub"]["iz"], 2);
  EXPECT_NEAR(j["hub"]["z_m"].get<double>(), 90.0, 1e-4);
  EXPECT_DOUBLE_EQ(j["hub"]["y_m"].get<double>(), 0.0);
  // Direct sums over the written box (the mean added to u) agree within quantisation.
  for (int c = 0; c < 3; ++c) {
    double sum = 0, sum2 = 0, hub = 0, hub2 = 0;
    for (std::size_t iz = 0; iz < 5; ++iz)
      for (std::size_t iy = 0; iy < 5; ++iy)
        for (std::size_t t = 0; t < 200; ++t) {
          const double v =
              (c == 0 ? box.mean_u_ms[iz] : 0.0) + static_cast<double>(box.series(c, iy, iz)[t]);
          sum += v;
          sum2 += v * v;
          if (iy == 2 && iz == 2) hub += v, hub2 += v * v;
        }
    const double mean = sum / 5000.0, sigma = std::sqrt(sum2 / 5000.0 - mean * mean);
    const double hub_mean = hub / 200.0, hub_sigma = std::sqrt(hub2 / 200.0 - hub_mean * hub_mean);
    const char* name = c == 0 ? "u" : c == 1 ? "v" : "w";
    const auto& s = j["statistics"][name];
    EXPECT_NEAR(s["mean"].get<double>(), mean, 1e-3) << name;
    EXPECT_NEAR(s["sigma"].get<double>(), sigma, 1e-3) << name;
    EXPECT_LE(s["min"].get<double>(), s["mean"].get<double>());
    EXPECT_GE(s["max"].get<double>(), s["mean"].get<double>());
    EXPECT_NEAR(j["hub"][name]["mean"].get<double>(), hub_mean, 1e-3) << name;
    EXPECT_NEAR(j["hub"][name]["sigma"].get<double>(), hub_sigma, 1e-3) << name;
  }
}

}  // namespace
}  // namespace windlog::boxfile
