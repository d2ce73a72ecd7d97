// windlog collect: the archive rules of collect_archive.hpp against a scratch store (stations,
// the state a sample waits for, remote session changes, duplicates, garbage, exact values). The
// command line itself: cli_collect_command_test.cpp.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "cli/cli_test_support.hpp"
#include "cli/collect_archive.hpp"
#include "mqtt/payload.hpp"
#include "store/store.hpp"

namespace windlog::cli {
namespace {

constexpr std::int64_t kStart_ms = 1765596360000;  // 2025-12-13T03:26:00Z
const std::string kBroker = "mqtt://127.0.0.1:1883";

std::string state_json(const std::string& station, std::int64_t session, std::int64_t started_ms,
                       const std::string& site = "Roof", double height_m = 10,
                       double roughness_m = 0.3, const std::string& terrain = "suburban") {
  nlohmann::json j = mqtt::origin_json({station, session});
  j["session_started_ms"] = started_ms;
  j["site"] = {
      {"name", site}, {"height_m", height_m}, {"roughness_m", roughness_m}, {"terrain", terrain}};
  return j.dump();
}

std::string sample_json(const std::string& station, std::int64_t session, std::int64_t t_ms,
                        double speed_m_s = 2.5, std::optional<double> temp_c = 12.5,
                        const std::string& unit = "08", std::uint32_t flags = 0) {
  return mqtt::to_json({{station, session}, t_ms, speed_m_s, temp_c, unit, flags}).dump();
}

class CliCollect : public testing::CliDbTest {
 protected:
  void SetUp() override {
    auto s = store::Store::open(db());
    ASSERT_TRUE(s) << s.error().describe();
    store_.emplace(std::move(*s));
    remake({});
  }
  // A fresh archive (new counters) on the same store.
  void remake(CollectArchiveOptions o) {
    log_.clear();
    archive_.emplace(
        *store_, kBroker, [this](const std::string& l) { log_.push_back(l); }, o);
  }
  CollectArchive& archive() { return *archive_; }
  std::vector<store::SessionRow> sessions() {
    auto s = store_->list_sessions();
    EXPECT_TRUE(s) << s.error().describe();
    return s ? *s : std::vector<store::SessionRow>{};
  }
  std::vector<store::SampleRow> samples(store::SessionId id) {
    std::vector<store::SampleRow> rows;
    auto n = store_->scan_samples(id, {}, [&](const store::SampleRow& r) {
      rows.push_back(r);
      return true;
    });
    EXPECT_TRUE(n) << n.error().describe();
    return rows;
  }
  std::vector<std::int64_t> times(store::SessionId id) {
    std::vector<std::int64_t> t;
    for (const auto& r : samples(id)) t.push_back(r.t_ms);
    return t;
  }

  std::optional<store::Store> store_;
  std::optional<CollectArchive> archive_;
  std::vector<std::string> log_;
};

TEST_F(CliCollect, TwoInterleavedStationsGetOneSessionEachWithTheirSite) {
  archive().on_message("windlog/roof/state", state_json("roof", 3, kStart_ms));
  archive().on_message("windlog/mast/state",
                       state_json("mast", 7, kStart_ms + 500, "Mast", 30, 0.03, "open"));
  for (int i = 0; i < 5; ++i) {
    archive().on_message("windlog/roof/sample", sample_json("roof", 3, kStart_ms + 1000 * i));
    archive().on_message("windlog/mast/sample",
                         sample_json("mast", 7, kStart_ms + 500 + 1000 * i, 6.0));
  }
  ASSERT_TRUE(archive().close_all());
  const auto s = sessions();
  ASSERT_EQ(s.size(), 2u);
  EXPECT_EQ(s[0].info.started_ms, kStart_ms);
  EXPECT_EQ(s[0].info.device_path, "mqtt://127.0.0.1:1883/windlog/roof");
  EXPECT_EQ(s[0].info.site, "Roof");
  EXPECT_EQ(s[0].info.height_m, 10);
  EXPECT_EQ(s[0].info.roughness_m, 0.3);
  EXPECT_EQ(s[0].info.terrain, "suburban");
  EXPECT_EQ(s[0].info.notes, "windlog collect: station roof, remote session 3, topic windlog/roof");
  EXPECT_EQ(s[1].info.started_ms, kStart_ms + 500);
  EXPECT_EQ(s[1].info.device_path, "mqtt://127.0.0.1:1883/windlog/mast");
  EXPECT_EQ(s[1].info.site, "Mast");
  EXPECT_EQ(s[1].info.height_m, 30);
  EXPECT_EQ(s[1].info.terrain, "open");
  EXPECT_EQ(s[0].sample_count, 5);
  EXPECT_EQ(s[1].sample_count, 5);
  EXPECT_EQ(s[0].ended_ms.value_or(-1), kStart_ms + 4000);  // closed at its last sample
  EXPECT_EQ(s[1].ended_ms.value_or(-1), kStart_ms + 4500);
  EXPECT_EQ(*s[1].mean_speed_ms, 6.0);
  const auto& c = archive().counters();
  EXPECT_EQ(c.stations, 2u);
  EXPECT_EQ(c.sessions, 2u);
  EXPECT_EQ(c.samples, 10u);
  EXPECT_EQ(c.duplicates + c.refused + c.buffer_dropped + c.ignored, 0u);
  EXPECT_TRUE(log_.empty());
}

TEST_F(CliCollect, SamplesBeforeTheirStateWaitAndAreStoredInOrderWhenItComes) {
  for (int i = 0; i < 4; ++i) {
    archive().on_message("windlog/roof/sample", sample_json("roof", 3, kStart_ms + 1000 * i));
  }
  // A sample of a remote session whose state never comes.
  archive().on_message("windlog/roof/sample", sample_json("roof", 2, kStart_ms - 5000));
  ASSERT_TRUE(archive().flush());
  EXPECT_TRUE(sessions().empty());
  EXPECT_EQ(archive().counters().samples, 0u);

  archive().on_message("windlog/roof/state", state_json("roof", 3, kStart_ms - 100));
  archive().on_message("windlog/roof/sample", sample_json("roof", 3, kStart_ms + 4000));
  ASSERT_TRUE(archive().close_all());
  const auto s = sessions();
  ASSERT_EQ(s.size(), 1u);
  EXPECT_EQ(s[0].info.started_ms, kStart_ms - 100);
  EXPECT_EQ(times(s[0].id),
            (std::vector<std::int64_t>{kStart_ms, kStart_ms + 1000, kStart_ms + 2000,
                                       kStart_ms + 3000, kStart_ms + 4000}));
  EXPECT_EQ(archive().counters().samples, 5u);
  EXPECT_EQ(archive().counters().buffer_dropped, 1u);  // session 2's sample, at exit
}

TEST_F(CliCollect, TheWaitingBufferIsBoundedAndDropsTheOldest) {
  CollectArchiveOptions o;
  o.max_buffered_samples = 5;
  remake(o);
  for (int i = 0; i < 8; ++i) {
    archive().on_message("windlog/roof/sample", sample_json("roof", 3, kStart_ms + 1000 * i));
  }
  EXPECT_EQ(archive().counters().buffer_dropped, 3u);
  archive().on_message("windlog/roof/state", state_json("roof", 3, kStart_ms));
  ASSERT_TRUE(archive().close_all());
  const auto s = sessions();
  ASSERT_EQ(s.size(), 1u);
  EXPECT_EQ(times(s[0].id).front(), kStart_ms + 3000);
  EXPECT_EQ(s[0].sample_count, 5);
  ASSERT_EQ(log_.size(), 1u);  // one line, not one per dropped sample
  EXPECT_NE(log_[0].find("windlog/roof"), std::string::npos) << log_[0];
}

TEST_F(CliCollect, ANewRemoteSessionClosesTheCentralOneAndOpensAnother) {
  archive().on_message("windlog/roof/state", state_json("roof", 3, kStart_ms));
  for (int i = 0; i < 3; ++i) {
    archive().on_message("windlog/roof/sample", sample_json("roof", 3, kStart_ms + 1000 * i));
  }
  // The daemon restarted: a new state and session, then a late QoS 1 redelivery of session 3.
  archive().on_message("windlog/roof/state", state_json("roof", 4, kStart_ms + 60000));
  archive().on_message("windlog/roof/sample", sample_json("roof", 4, kStart_ms + 61000));
  archive().on_message("windlog/roof/sample", sample_json("roof", 3, kStart_ms + 2000));
  archive().on_message("windlog/roof/sample", sample_json("roof", 4, kStart_ms + 62000));
  ASSERT_TRUE(archive().flush());
  auto s = sessions();
  ASSERT_EQ(s.size(), 2u);
  EXPECT_EQ(s[0].ended_ms.value_or(-1), kStart_ms + 2000);  // the old one, at its last sample
  EXPECT_FALSE(s[1].ended_ms.has_value());                  // the new one is open
  EXPECT_EQ(s[1].info.started_ms, kStart_ms + 60000);
  EXPECT_NE(s[1].info.notes.find("remote session 4"), std::string::npos);
  ASSERT_TRUE(archive().close_all());
  s = sessions();
  EXPECT_EQ(s[1].ended_ms.value_or(-1), kStart_ms + 62000);
  EXPECT_EQ(times(s[1].id), (std::vector<std::int64_t>{kStart_ms + 61000, kStart_ms + 62000}));
  EXPECT_EQ(archive().counters().sessions, 2u);
  EXPECT_EQ(archive().counters().stations, 1u);
  EXPECT_EQ(archive().counters().duplicates, 1u);
}

TEST_F(CliCollect, TheSameRemoteSessionIdWithAnotherStartIsAnotherSession) {
  archive().on_message("windlog/roof/state", state_json("roof", 1, kStart_ms));
  archive().on_message("windlog/roof/sample", sample_json("roof", 1, kStart_ms + 1000));
  archive().on_message("windlog/roof/state", state_json("roof", 1, kStart_ms));  // a repeat
  archive().on_message("windlog/roof/sample", sample_json("roof", 1, kStart_ms + 2000));
  // The station's database was replaced: its session ids start again at 1.
  archive().on_message("windlog/roof/state", state_json("roof", 1, kStart_ms + 9000));
  archive().on_message("windlog/roof/sample", sample_json("roof", 1, kStart_ms + 10000));
  ASSERT_TRUE(archive().close_all());
  const auto s = sessions();
  ASSERT_EQ(s.size(), 2u);
  EXPECT_EQ(s[0].sample_count, 2);
  EXPECT_EQ(s[0].ended_ms.value_or(-1), kStart_ms + 2000);
  EXPECT_EQ(s[1].info.started_ms, kStart_ms + 9000);
  EXPECT_EQ(times(s[1].id), std::vector<std::int64_t>{kStart_ms + 10000});
}

TEST_F(CliCollect, DuplicatesAndOutOfOrderSamplesAreCountedAndSkipped) {
  archive().on_message("windlog/roof/state", state_json("roof", 3, kStart_ms));
  const std::int64_t t[] = {1000, 2000, 2000, 3000, 2500, 3000, 4000};
  for (std::int64_t dt : t) {
    archive().on_message("windlog/roof/sample", sample_json("roof", 3, kStart_ms + dt));
  }
  ASSERT_TRUE(archive().close_all());
  const auto s = sessions();
  ASSERT_EQ(s.size(), 1u);
  EXPECT_EQ(times(s[0].id), (std::vector<std::int64_t>{kStart_ms + 1000, kStart_ms + 2000,
                                                       kStart_ms + 3000, kStart_ms + 4000}));
  EXPECT_EQ(archive().counters().duplicates, 3u);
  EXPECT_EQ(archive().counters().samples, 4u);
  EXPECT_EQ(archive().counters().refused, 0u);
  EXPECT_TRUE(log_.empty());  // duplicates are expected with QoS 1, not worth a line
}

// Which counter a message must land in.
enum class Counter { kNotJson, kForeign, kMalformed, kIgnored };

std::uint64_t counter(const CollectCounters& c, Counter which) {
  switch (which) {
    case Counter::kNotJson:
      return c.not_json;
    case Counter::kForeign:
      return c.foreign;
    case Counter::kMalformed:
      return c.malformed;
    case Counter::kIgnored:
      return c.ignored;
  }
  return 0;
}

TEST_F(CliCollect, GarbageIsCountedByKindAndNeverStored) {
  const std::string ok_prefix = R"({"windlog":1,"station":"roof","session":3,)";
  const std::string sample = "windlog/roof/sample", state = "windlog/roof/state";
  struct Case {
    const char* what;
    std::string topic, payload;
    Counter counter;
  };
  const std::vector<Case> cases = {
      {"empty", sample, "", Counter::kNotJson},
      {"text", sample, "hello", Counter::kNotJson},
      {"binary", sample, std::string("\x00\xff\xfe\x01", 4), Counter::kNotJson},
      {"truncated", sample, sample_json("roof", 3, kStart_ms).substr(0, 20), Counter::kNotJson},
      {"empty state", state, "", Counter::kNotJson},
      {"foreign object", sample, R"({"temperature":20})", Counter::kForeign},
      {"array", sample, "[1,2,3]", Counter::kForeign},
      {"number", sample, "42", Counter::kForeign},
      {"version 2", sample, R"({"windlog":2,"station":"roof","session":3})", Counter::kForeign},
      {"version as text", sample, R"({"windlog":"1"})", Counter::kForeign},
      {"foreign state", state, R"({"state":"on"})", Counter::kForeign},
      {"no t_ms", sample, ok_prefix + R"("wind_speed_m_s":1})", Counter::kMalformed},
      {"no speed", sample, ok_prefix + R"("t_ms":5})", Counter::kMalformed},
      {"negative speed", sample, ok_prefix + R"("t_ms":5,"wind_speed_m_s":-1})",
       Counter::kMalformed},
      {"speed as text", sample, ok_prefix + R"("t_ms":5,"wind_speed_m_s":"1"})",
       Counter::kMalformed},
      {"t_ms fractional", sample, ok_prefix + R"("t_ms":5.5,"wind_speed_m_s":1})",
       Counter::kMalformed},
      {"flags too big", sample, ok_prefix + R"("t_ms":5,"wind_speed_m_s":1,"flags":4294967296})",
       Counter::kMalformed},
      {"no station", sample, R"({"windlog":1,"session":3,"t_ms":5,"wind_speed_m_s":1})",
       Counter::kMalformed},
      {"no session", sample, R"({"windlog":1,"station":"roof","t_ms":5,"wind_speed_m_s":1})",
       Counter::kMalformed},
      {"state without site", state, ok_prefix + R"("session_started_ms":1000})",
       Counter::kMalformed},
      {"state height 0", state,
       ok_prefix + R"("session_started_ms":1,"site":{"height_m":0,"roughness_m":0.3}})",
       Counter::kMalformed},
      {"fit topic", "windlog/roof/fit", sample_json("roof", 3, kStart_ms), Counter::kIgnored},
      {"status topic", "windlog/roof/status", "online", Counter::kIgnored},
      {"no station key", "sample", sample_json("roof", 3, kStart_ms), Counter::kIgnored},
      {"empty station key", "/sample", sample_json("roof", 3, kStart_ms), Counter::kIgnored},
      {"empty topic", "", "", Counter::kIgnored},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.what);
    remake({});
    // A valid state first, so that an accepted sample would be stored.
    archive().on_message("windlog/roof/state", state_json("roof", 3, kStart_ms));
    for (int i = 0; i < 3; ++i) archive().on_message(c.topic, c.payload);
    ASSERT_TRUE(archive().close_all());
    const auto& n = archive().counters();
    EXPECT_EQ(counter(n, c.counter), 3u);
    EXPECT_EQ(n.not_json + n.foreign + n.malformed + n.ignored, 3u);
    EXPECT_EQ(n.samples + n.sessions + n.stations + n.duplicates + n.refused, 0u);
    EXPECT_TRUE(sessions().empty());
    // At most one line per station and kind; ignored topics are not problems.
    EXPECT_EQ(log_.size(), c.counter == Counter::kIgnored ? 0u : 1u);
  }
}

TEST_F(CliCollect, ProblemLinesAreBoundedAcrossStations) {
  CollectArchiveOptions o;
  o.max_problem_lines = 4;
  remake(o);
  for (int i = 0; i < 50; ++i) {
    archive().on_message("windlog/s" + std::to_string(i) + "/sample", "garbage");
  }
  EXPECT_EQ(archive().counters().not_json, 50u);
  EXPECT_EQ(log_.size(), 4u);
}

TEST_F(CliCollect, SampleValuesAreStoredExactly) {
  struct Case {
    double speed_m_s;
    std::optional<double> temp_c;
    std::string unit;
    std::uint32_t flags;
  };
  const std::vector<Case> cases = {
      {0.0, std::nullopt, "08", 0},
      {0.1 + 0.2, 12.345678901234567, "08", 1},
      {1e-300, -40.5, "0A", 0xffffffffu},
      {std::numeric_limits<double>::max(), 0.0, "", 6},
      {3.0000000000000004, -0.0, "C1", 0x80000000u},
  };
  archive().on_message("windlog/roof/state", state_json("roof", 3, kStart_ms));
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const auto& c = cases[i];
    archive().on_message("windlog/roof/sample",
                         sample_json("roof", 3, kStart_ms + static_cast<std::int64_t>(i) * 997,
                                     c.speed_m_s, c.temp_c, c.unit, c.flags));
  }
  ASSERT_TRUE(archive().close_all());
  const auto s = sessions();
  ASSERT_EQ(s.size(), 1u);
  const auto rows = samples(s[0].id);
  ASSERT_EQ(rows.size(), cases.size());
  for (std::size_t i = 0; i < cases.size(); ++i) {
    SCOPED_TRACE(i);
    EXPECT_EQ(rows[i].t_ms, kStart_ms + static_cast<std::int64_t>(i) * 997);
    EXPECT_EQ(rows[i].speed_ms, cases[i].speed_m_s);
    if (cases[i].temp_c) {
      EXPECT_EQ(rows[i].temp_c, *cases[i].temp_c);
    } else {
      EXPECT_TRUE(std::isnan(rows[i].temp_c));
    }
    EXPECT_EQ(rows[i].unit_code, cases[i].unit);
    EXPECT_EQ(rows[i].flags, cases[i].flags);
  }
}

TEST_F(CliCollect, AStoreRefusalIsCountedAndLogged) {
  archive().on_message("windlog/roof/state", state_json("roof", 3, kStart_ms));
  archive().on_message("windlog/roof/sample",
                       sample_json("roof", 3, kStart_ms, 1.0, std::nullopt, "0,8"));
  archive().on_message("windlog/roof/sample", sample_json("roof", 3, kStart_ms + 1000));
  ASSERT_TRUE(archive().close_all());
  EXPECT_EQ(archive().counters().refused, 1u);
  EXPECT_EQ(archive().counters().samples, 1u);
  ASSERT_EQ(log_.size(), 1u);
  EXPECT_NE(log_[0].find("refused by the store"), std::string::npos) << log_[0];
}

}  // namespace
}  // namespace windlog::cli
