// The replay input: loading and checking files (replay_file.hpp) and playing them on a loop
// (replay_source.hpp): stamps, pacing, the hold, the end.
#include <gtest/gtest.h>

#include <boost/asio/io_context.hpp>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>

#include "daemon/replay_file.hpp"
#include "daemon/replay_source.hpp"
#include "tests/paths.hpp"

namespace windlog::daemon {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

const fs::path kCaptures = fs::path(tests::kSourceDir) / "tests" / "data" / "captures";
constexpr std::int64_t kStartMs = 1765596360000;  // 2025-12-13T03:26:00Z
constexpr std::int64_t kNowMs = 1800000000123;

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

class ReplayFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("windlog-replay-" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
            "-" + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string write(const std::string& name, const std::string& content) {
    const fs::path p = dir_ / name;
    std::ofstream(p, std::ios::binary) << content;
    return p.string();
  }
  Expected<std::shared_ptr<const ReplayData>, std::string> load(const std::string& path,
                                                                std::string start = "") {
    ReplayOptions o;
    o.path = path;
    o.start = std::move(start);
    return load_replay(o, kNowMs);
  }
  fs::path dir_;
};

TEST(ReplayFormat, CsvByItsNameElseCapture) {
  const struct {
    const char* path;
    ReplayFormat want;
  } cases[] = {{"a.csv", ReplayFormat::kCsv},     {"/x/B.CSV", ReplayFormat::kCsv},
               {"a.Csv", ReplayFormat::kCsv},     {"a.bin", ReplayFormat::kCapture},
               {"csv", ReplayFormat::kCapture},   {"a.csv.bin", ReplayFormat::kCapture},
               {"a.tsv", ReplayFormat::kCapture}, {"", ReplayFormat::kCapture}};
  for (const auto& c : cases) EXPECT_EQ(replay_format_of(c.path), c.want) << c.path;
}

// The load pass finds what the golden expectations say, for every golden capture.
TEST_F(ReplayFileTest, GoldenCapturesLoadWithTheirExpectedCounters) {
  int checked = 0;
  for (const auto& entry : fs::directory_iterator(kCaptures)) {
    if (entry.path().extension() != ".bin") continue;
    SCOPED_TRACE(entry.path().string());
    const auto expected = nlohmann::json::parse(
        slurp(fs::path(entry.path()).replace_extension("").string() + ".expected.json"));
    std::uint64_t speeds = 0;
    for (const auto& r : expected.at("readings")) speeds += r.at("kind") == "speed";
    auto data = load(entry.path().string());
    if (speeds == 0) {
      ASSERT_FALSE(data);
      continue;
    }
    ASSERT_TRUE(data) << data.error();
    EXPECT_EQ((*data)->format, ReplayFormat::kCapture);
    EXPECT_EQ((*data)->speed_readings, speeds);
    EXPECT_EQ((*data)->readings, expected.at("readings").size());
    EXPECT_EQ(nlohmann::json((*data)->counters), expected.at("counters"));
    EXPECT_EQ((*data)->start_ms, 1800000000000) << "the start-up time, whole second";
    ++checked;
  }
  EXPECT_GE(checked, 4);
}

TEST_F(ReplayFileTest, AGarbagePrefixIsCountedAsTheLexerCountsIt) {
  const std::string capture = slurp(kCaptures / "sim-case1-ms.bin");
  const std::string prefix = "hello\xff\x7f 1234";  // no STX, no CR: garbage only
  auto clean = load(write("clean.bin", capture));
  auto dirty = load(write("dirty.bin", prefix + capture));
  ASSERT_TRUE(clean && dirty);
  EXPECT_EQ((*dirty)->readings, (*clean)->readings);
  EXPECT_EQ((*dirty)->speed_readings, (*clean)->speed_readings);
  EXPECT_EQ((*dirty)->counters.garbage_bytes, (*clean)->counters.garbage_bytes + prefix.size());
  EXPECT_EQ((*dirty)->counters.ok(), (*clean)->counters.ok());
  // A cut frame in front: one bad_length candidate, detected at the next frame's STX.
  auto cut = load(write("cut.bin", capture.substr(0, 7) + capture));
  ASSERT_TRUE(cut);
  EXPECT_EQ((*cut)->counters.get(lutron::FrameOutcome::kBadLength),
            (*clean)->counters.get(lutron::FrameOutcome::kBadLength) + 1);
  EXPECT_EQ((*cut)->first_reject_offset, 7);
  EXPECT_NE(describe_replay(**cut).find("the first at byte 7"), std::string::npos)
      << describe_replay(**cut);
}

TEST_F(ReplayFileTest, BadFilesAreRefusedWithTheFileAndTheLine) {
  const std::string header = "t_ms,speed_ms,temp_c,unit,flags\n";
  const struct {
    const char* name;
    std::string content;
    std::string want;  // after "PATH"
  } cases[] = {
      {"empty.bin", "", ": no speed reading in 0 bytes"},
      {"text.bin", header + "1,2,3,08,0\n", ": no speed reading in "},
      {"garbage.csv", header + "1765596360000,3.5,,08,0\nhello world\n",
       ":3: expected 5 fields, found 1"},
      {"speed.csv", header + "1765596360000,fast,,08,0\n", ":2: speed_ms 'fast'"},
      {"order.csv", header + "1765596361000,3,,08,0\n# c\n1765596361000,3,,08,0\n",
       ":4: t_ms 1765596361000 is not after the previous row's 1765596361000"},
      {"unit.csv", header + "1765596360000,3,,0 8,0\n", ":2: unit '0 8' must be printable"},
      {"rows.csv", header, ": no data rows after the header"},
      {"nothing.csv", "# only a comment\n", ": no header line"},
  };
  for (const auto& c : cases) {
    const std::string path = write(c.name, c.content);
    auto data = load(path);
    ASSERT_FALSE(data) << c.name;
    EXPECT_EQ(data.error().rfind(path + c.want, 0), 0u) << c.name << ": " << data.error();
  }
  for (const char* missing : {"missing.bin", "missing.csv"}) {
    auto data = load((dir_ / missing).string());
    ASSERT_FALSE(data);
    EXPECT_EQ(data.error(), (dir_ / missing).string() + ": cannot open: No such file or directory");
  }
  auto bad_start = load(write("ok.csv", header + "1,1,,,0\n"), "yesterday");
  ASSERT_FALSE(bad_start);
  EXPECT_NE(bad_start.error().find("--replay-start: 'yesterday'"), std::string::npos);
}

TEST_F(ReplayFileTest, CsvRowsKeepTheirValuesAndTimeColumnsFollowTheImportRules) {
  auto exported = load(write("e.csv",
                             "t_ms,speed_ms,temp_c,unit,flags\n"
                             "1765596360000,3.81,20.5,08,0\n"
                             "1765596361000,0.1,,08,3\n"));
  ASSERT_TRUE(exported) << exported.error();
  const auto& rows = (*exported)->rows;
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].t_ms, 1765596360000);
  EXPECT_EQ(rows[0].speed_ms, 3.81);
  EXPECT_EQ(rows[0].temp_c, 20.5);
  EXPECT_EQ(rows[0].unit_code, "08");
  EXPECT_TRUE(std::isnan(rows[1].temp_c));
  EXPECT_EQ(rows[1].flags, 3u);
  EXPECT_EQ((*exported)->first_t_ms(), 1765596360000);

  // No time column: one second apart from the replay clock's origin; t_s: seconds from it.
  auto plain = load(write("p.csv", "speed_ms\n1\n2\n3\n"), "2025-12-13T03:26:00Z");
  ASSERT_TRUE(plain) << plain.error();
  ASSERT_EQ((*plain)->rows.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ((*plain)->rows[i].t_ms, kStartMs + 1000 * static_cast<std::int64_t>(i));
  }
  auto ts = load(write("s.csv", "t_s,speed_ms\n0.5,1\n2.25,2\n"), std::to_string(kStartMs));
  ASSERT_TRUE(ts) << ts.error();
  EXPECT_EQ((*ts)->rows[1].t_ms, kStartMs + 2250);
}

// Plays data on a loop until the end (bounded), recording what comes out.
struct Played {
  std::vector<std::pair<lutron::Reading, std::int64_t>> readings;
  std::vector<lutron::Sample> samples;
  std::vector<std::chrono::steady_clock::time_point> at;
  bool drained = false, ended = false;
  nlohmann::json status;
};

void play_into(Played& p, std::shared_ptr<const ReplayData> data, double speed,
               std::function<bool()> hold = {}) {
  boost::asio::io_context io;
  ReplaySinks sinks;
  sinks.on_reading = [&](const lutron::Reading& r, std::int64_t t) {
    p.readings.emplace_back(r, t);
    p.at.push_back(std::chrono::steady_clock::now());
  };
  sinks.on_sample = [&](const lutron::Sample& s) {
    p.samples.push_back(s);
    p.at.push_back(std::chrono::steady_clock::now());
  };
  sinks.hold = std::move(hold);
  sinks.on_drained = [&] { p.drained = true; };
  sinks.on_end = [&] {
    p.ended = true;
    io.stop();
  };
  ReplaySource source(io, std::move(data), speed, std::move(sinks));
  source.start();
  io.run_for(10s);
  p.status = source.status_json();
}

Played play(std::shared_ptr<const ReplayData> data, double speed) {
  Played p;
  play_into(p, std::move(data), speed);
  return p;
}

TEST_F(ReplayFileTest, ACaptureIsStampedByTheReplayClock) {
  auto data = load((kCaptures / "sim-case1-ms.bin").string(), std::to_string(kStartMs));
  ASSERT_TRUE(data) << data.error();
  const Played p = play(*data, 0);
  ASSERT_TRUE(p.ended && p.drained);
  ASSERT_EQ(p.readings.size(), (*data)->readings);
  std::int64_t k = 0;
  for (const auto& [r, t] : p.readings) {
    if (r.kind() == lutron::Quantity::kSpeed) {
      EXPECT_EQ(t, kStartMs + 1000 * k++);
    } else {
      EXPECT_EQ(t, kStartMs + 1000 * std::max<std::int64_t>(k - 1, 0));
    }
  }
  EXPECT_EQ(static_cast<std::uint64_t>(k), (*data)->speed_readings);
  EXPECT_EQ(p.status.at("done"), true);
  EXPECT_EQ(p.status.at("position"), (*data)->bytes.size());
  EXPECT_EQ(p.status.at("total"), (*data)->bytes.size());
  EXPECT_EQ(p.status.at("format"), "capture");
}

TEST_F(ReplayFileTest, PacingFollowsTheRecordedSpacingScaledBySpeed) {
  // Rows 0, 1, 3 s apart at speed 20: delivered 50 ms and 100 ms apart.
  auto data = load(write("pace.csv", "t_ms,speed_ms\n1000,1\n2000,2\n4000,3\n"));
  ASSERT_TRUE(data) << data.error();
  const Played p = play(*data, 20);
  ASSERT_TRUE(p.ended);
  ASSERT_EQ(p.samples.size(), 3u);
  const auto gap1 = p.at[1] - p.at[0], gap2 = p.at[2] - p.at[1];
  EXPECT_GE(gap1, 49ms);
  EXPECT_LT(gap1, 500ms);
  EXPECT_GE(gap2, 99ms);
  EXPECT_LT(gap2, 600ms);
  EXPECT_EQ(p.samples[2].t_ms, 4000);
  EXPECT_EQ(p.samples[2].speed_ms, 3.0);
}

TEST_F(ReplayFileTest, AHeldReplayWaitsAndEndsOnlyOnceReleased) {
  auto data = load(write("hold.csv", "t_ms,speed_ms\n1000,1\n2000,2\n"));
  ASSERT_TRUE(data) << data.error();
  int polls = 0;
  std::size_t delivered_while_held = 0;
  Played p;
  play_into(p, *data, 0, [&] {
    // Held for the first 10 looks: nothing may come out meanwhile.
    if (polls < 10) delivered_while_held += p.samples.size();
    return ++polls <= 10;
  });
  ASSERT_TRUE(p.ended);
  EXPECT_EQ(p.samples.size(), 2u);
  EXPECT_GT(polls, 10);
  EXPECT_EQ(delivered_while_held, 0u);
}

}  // namespace
}  // namespace windlog::daemon
