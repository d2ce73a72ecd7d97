// `windlog box`, run as the built binary: the formats it writes read back through the
// project's readers, the session path, and every bad input exits 2 leaving no file behind.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "boxfile/bts.hpp"
#include "boxfile/hawc2.hpp"
#include "cli/cli_test_support.hpp"

namespace windlog::cli::testing {
namespace {

namespace fs = std::filesystem;

constexpr std::int64_t kStart_ms = 1765596360000;
// A small, quick box: 8 x 6 points at 4 m, 256 steps of 0.1 s.
const std::string kSmall = "--grid 8x6 --spacing 4 --hub-height 40 --duration 25.6 --dt 0.1 ";

class CliBox : public CliDbTest {
 protected:
  RunResult import_session(bool refit) {
    std::ofstream(file("s.csv")) << speeds_csv(case1_speeds(2048));
    return windlog("import '" + file("s.csv") + "' --site hill --height 3 --roughness 0.3 " +
                   "--start " + std::to_string(kStart_ms) + (refit ? " --refit" : ""));
  }
  // Every entry of the scratch directory except the test's own files.
  std::vector<std::string> outputs() const {
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(fs::path(db()).parent_path())) {
      const std::string n = e.path().filename().string();
      if (n != "stdout" && n != "stderr" && n != "s.csv" && n.rfind("w.db", 0) != 0)
        names.push_back(n);
    }
    return names;
  }
};

TEST_F(CliBox, BtsRoundTripsThroughTheReader) {
  const RunResult r = windlog("box --model iec-kaimal --class A --uhub 12 " + kSmall +
                              "--format bts --out '" + file("a.bts") + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("8x6 points"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("clipped variance"), std::string::npos) << r.err;
  const RunResult read = windlog("box --read '" + file("a.bts") + "' --json");
  ASSERT_EQ(read.exit_code, 0) << read.err;
  const auto j = nlohmann::json::parse(read.out);
  EXPECT_EQ(j["ny"], 8);
  EXPECT_EQ(j["nz"], 6);
  EXPECT_EQ(j["nt"], 256);
  EXPECT_EQ(j["id"], 8);  // periodic
  EXPECT_NEAR(j["dt_s"].get<double>(), 0.1, 1e-6);
  EXPECT_NEAR(j["u_hub_ms"].get<double>(), 12.0, 1e-5);
  // TurbSim's geometry: a square grid is centred on the hub.
  EXPECT_NEAR(j["z_bottom_m"].get<double>(), 40.0 - 0.5 * 4.0 * 5, 1e-5);
  EXPECT_NE(j["description"].get<std::string>().find("class A"), std::string::npos);
  auto file_box = boxfile::read_bts(file("a.bts"));
  ASSERT_TRUE(file_box) << file_box.error().message;
  EXPECT_EQ(file_box->box.n1, 8u);
}

TEST_F(CliBox, Hawc2WritesThreeComponentFiles) {
  const RunResult r =
      windlog("box --model iec-kaimal " + kSmall + "--format hawc2 --out '" + file("h") + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* c : {"u", "v", "w"}) {
    const fs::path p = file(std::string("h_") + c + ".bin");
    ASSERT_TRUE(fs::exists(p)) << p;
    EXPECT_EQ(fs::file_size(p), 256u * 8u * 6u * 4u);
  }
  auto back = boxfile::read_hawc2(file("h"));
  ASSERT_TRUE(back) << back.error().message;
  EXPECT_EQ(back->nt, 256u);
}

TEST_F(CliBox, TextureWritesFramesAndASidecar) {
  const RunResult r = windlog(
      "box --model iec-kaimal --grid 8x16 --spacing 2 --hub-height 10 --duration 4 --dt 0.5 "
      "--format texture --out '" +
      file("tex") + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  ASSERT_TRUE(fs::exists(file("tex/texture.json")));
  const auto j = nlohmann::json::parse(store::testing::read_bytes(file("tex/texture.json")));
  EXPECT_NEAR(j["period_s"].get<double>(), 4.0, 1e-9);
  std::size_t frames = 0;
  for (const auto& e : fs::directory_iterator(file("tex")))
    frames += e.path().extension() == ".png" ? 1 : 0;
  EXPECT_EQ(frames, 8u);
  // The directory exists now: a second run is refused and leaves it as it was.
  EXPECT_NE(windlog("box --model iec-kaimal --grid 8x16 --spacing 2 --duration 4 --dt 0.5 "
                    "--format texture --out '" +
                    file("tex") + "'")
                .exit_code,
            0);
  EXPECT_TRUE(fs::exists(file("tex/texture.json")));
}

TEST_F(CliBox, SessionFitMakesABoxAndCanConstrainTheLowBand) {
  ASSERT_EQ(import_session(true).exit_code, 0);
  const RunResult r = windlog("box --session 1 --constrain-low-band " + kSmall +
                              "--format bts --out '" + file("s.bts") + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(windlog("box --read '" + file("s.bts") + "' --json").out);
  EXPECT_NE(j["description"].get<std::string>().find("session 1 fit"), std::string::npos);
  EXPECT_GT(j["u_hub_ms"].get<double>(), 0.0);
}

struct BadCase {
  const char* name;
  std::string args;
  const char* message;  // a substring of the error
};

TEST_F(CliBox, BadInputExitsTwoAndLeavesNoFile) {
  ASSERT_EQ(import_session(false).exit_code, 0);  // session 1, without fits
  const std::string out = "--format bts --out '" + file("bad.bts") + "'";
  const std::vector<BadCase> cases = {
      {"grid", "--model iec-kaimal --grid 8by6 " + out, "--grid"},
      {"grid zero", "--model iec-kaimal --grid 0x6 " + out, "--grid"},
      {"spacing", "--model iec-kaimal --spacing -2 " + out, "--spacing"},
      {"dt", "--model iec-kaimal --dt 0 " + out, "--dt"},
      {"duration", "--model iec-kaimal --duration -5 " + out, "--duration"},
      {"too short", "--model iec-kaimal --duration 0.1 --dt 0.05 " + out, "under 4 steps"},
      {"below ground", "--model iec-kaimal --hub-height 20 " + out, "ground"},
      {"class", "--model iec-kaimal --class D " + out, "--class"},
      {"model", "--model mann " + out, "--model"},
      {"both", "--model iec-kaimal --session 1 " + out, "exactly one"},
      {"format", "--model iec-kaimal --format vtk --out x", "--format"},
      {"coherence", "--model iec-kaimal --coherence mann " + out, "coherence"},
      {"no session", "--session 9 " + out, "9"},
      {"no fit", "--session 1 " + out, "has no fit"},
      {"low band without session", "--model iec-kaimal --constrain-low-band " + out, "--session"},
      {"odd texture", "--model iec-kaimal --grid 7x8 --format texture --out '" + file("t") + "'",
       "even"},
      {"huge", "--model iec-kaimal --grid 4096x4096 --spacing 0.01 --duration 100000 " + out,
       "MiB"},
      {"unreadable bts", "--read '" + file("s.csv") + "' --json", "s.csv"},
  };
  for (const auto& c : cases) {
    const RunResult r = windlog("box " + c.args);
    EXPECT_EQ(r.exit_code, 2) << c.name << ": " << r.err;
    EXPECT_NE(r.err.find(c.message), std::string::npos) << c.name << ": " << r.err;
    EXPECT_TRUE(outputs().empty()) << c.name << ": left " << outputs().front();
  }
}

}  // namespace
}  // namespace windlog::cli::testing
