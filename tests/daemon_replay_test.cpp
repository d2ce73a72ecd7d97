// windlogd --replay, as a real process: a golden capture at --speed 0 stores exactly the samples
// the decoder and reducer make of it; a samples CSV is stored row for row, with every refit
// window fitted; the end either exits (--exit-at-end) or keeps serving with the status saying
// so; bad files are refused before anything starts, with the file and the line.
#include <gtest/gtest.h>

#include <cmath>
#include <iterator>

#include "drivers/lutron/parser.hpp"
#include "drivers/lutron/reducer.hpp"
#include "store/store.hpp"
#include "tests/harness.hpp"
#include "tests/store_read.hpp"

namespace windlog::tests {
namespace {

const fs::path kCaptures = fs::path(kSourceDir) / "tests" / "data" / "captures";
constexpr std::int64_t kStartMs = 1765596360000;  // --replay-start: 2025-12-13T03:26:00Z

std::vector<std::uint8_t> read_bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::vector<store::SampleRow> stored_rows(const fs::path& db, store::SessionRow* session) {
  auto s = open_read_only(db);
  auto sessions = s.list_sessions();
  if (!sessions || sessions->size() != 1) return {};
  if (session) *session = sessions->front();
  std::vector<store::SampleRow> rows;
  (void)s.scan_samples(sessions->front().id, {}, [&](const store::SampleRow& r) {
    rows.push_back(r);
    return true;
  });
  return rows;
}

// What the decoder and the 1 Hz reducer make of a capture on the frames clock from kStartMs:
// the reference the daemon must reproduce.
std::vector<lutron::Sample> decoded_samples(const fs::path& capture) {
  const auto bytes = read_bytes(capture);
  lutron::FrameParser parser;
  lutron::ReducerOptions o;
  o.clock = lutron::SampleClock::kFrames;
  lutron::Reducer reducer(o);
  std::vector<lutron::Sample> out;
  parser.feed(bytes, [&](const lutron::Reading& r) {
    if (auto s = reducer.add(r, kStartMs)) out.push_back(*s);
  });
  if (auto s = reducer.flush(kStartMs)) out.push_back(*s);
  return out;
}

struct ReplayRun {
  TempDir tmp;
  fs::path db = tmp.path() / "windlog.db";
  fs::path log = tmp.path() / "windlogd.log";
  unsigned short port = free_port();
  std::unique_ptr<Process> daemon;

  void start(const std::vector<std::string>& args) {
    std::vector<std::string> a{kWindlogd,
                               "--config",
                               "/dev/null",
                               "--db",
                               db.string(),
                               "--listen",
                               "127.0.0.1:" + std::to_string(port)};
    a.insert(a.end(), args.begin(), args.end());
    daemon = std::make_unique<Process>(a, log);
  }
  std::string output() const { return read_file(log); }
};

bool same_temp(double a, double b) {
  return (std::isnan(a) && std::isnan(b)) || a == b;
}

TEST(DaemonReplay, AGoldenCaptureStoresWhatTheDecoderGives) {
  const fs::path capture = kCaptures / "sim-case3-kmh-faults.bin";
  ReplayRun run;
  run.start({"--replay", capture.string(), "--speed", "0", "--replay-start",
             std::to_string(kStartMs), "--exit-at-end"});
  ASSERT_EQ(run.daemon->wait_exit(20s), 0) << run.output();

  store::SessionRow session;
  const auto rows = stored_rows(run.db, &session);
  const auto want = decoded_samples(capture);
  ASSERT_GT(want.size(), 10u);
  ASSERT_EQ(rows.size(), want.size()) << run.output();
  for (std::size_t k = 0; k < rows.size(); ++k) {
    SCOPED_TRACE("sample " + std::to_string(k));
    EXPECT_EQ(rows[k].t_ms, kStartMs + 1000 * static_cast<std::int64_t>(k));
    EXPECT_EQ(rows[k].t_ms, want[k].t_ms);
    EXPECT_EQ(rows[k].speed_ms, want[k].speed_ms);
    EXPECT_TRUE(same_temp(rows[k].temp_c, want[k].temp_c)) << rows[k].temp_c;
    EXPECT_EQ(rows[k].unit_code, want[k].unit_code);
    EXPECT_EQ(rows[k].flags, want[k].flags);
  }
  // Independently of our decoder: the speeds the simulator logged as sent, in order.
  std::ifstream ein(fs::path(capture).replace_extension("").string() + ".expected.json");
  const auto expected = nlohmann::json::parse(ein);
  std::vector<double> sent;
  for (const auto& r : expected.at("readings")) {
    if (r.at("kind") == "speed") sent.push_back(r.at("si").get<double>());
  }
  ASSERT_EQ(sent.size(), rows.size());
  for (std::size_t k = 0; k < rows.size(); ++k) EXPECT_NEAR(rows[k].speed_ms, sent[k], 1e-12);

  EXPECT_EQ(session.info.device_path, "replay:" + capture.string());
  EXPECT_EQ(session.info.started_ms, kStartMs);
  EXPECT_EQ(session.ended_ms, rows.back().t_ms);
}

// 300 rows as `windlog export` writes them, with gaps, missing temperatures and flags.
std::string export_csv(std::vector<store::SampleRow>& rows) {
  std::string text = "t_ms,speed_ms,temp_c,unit,flags\n";
  std::int64_t t = kStartMs;
  for (int i = 0; i < 300; ++i) {
    t += i % 50 == 49 ? 7000 : 1000;
    const store::SampleRow& r = rows.emplace_back(store::SampleRow{
        t, 4.0 + 1.5 * std::sin(0.37 * i) + 0.25 * std::sin(2.9 * i + 1),
        i % 7 == 3 ? std::nan("") : 12.5 + 0.01 * i, std::string(i % 11 == 0 ? "0C" : "08"),
        static_cast<std::uint32_t>(i % 5 == 0 ? 2 : 0)});
    char buf[128];
    std::snprintf(buf, sizeof buf, "%lld,%.17g,", static_cast<long long>(r.t_ms), r.speed_ms);
    text += buf;
    if (!std::isnan(r.temp_c)) {
      std::snprintf(buf, sizeof buf, "%.17g", r.temp_c);
      text += buf;
    }
    text += "," + r.unit_code + "," + std::to_string(r.flags) + "\n";
  }
  return text;
}

TEST(DaemonReplay, ACsvIsStoredRowForRowAndEveryWindowIsFitted) {
  ReplayRun run;
  std::vector<store::SampleRow> want;
  const fs::path csv = run.tmp.path() / "bug-report.csv";
  std::ofstream(csv) << export_csv(want);
  // Windows of 64 every 32 samples: fitted at samples 64, 96, ..., 288, i.e. 8 refits, none
  // skipped even at full speed, because the replay waits for each fit.
  run.start({"--replay", csv.string(), "--speed", "0", "--exit-at-end", "--model.window", "64",
             "--model.refit_every", "32"});
  ASSERT_EQ(run.daemon->wait_exit(60s), 0) << run.output();
  store::SessionRow session;
  const auto rows = stored_rows(run.db, &session);
  ASSERT_EQ(rows.size(), want.size()) << run.output();
  for (std::size_t i = 0; i < rows.size(); ++i) {
    SCOPED_TRACE("row " + std::to_string(i));
    EXPECT_EQ(rows[i].t_ms, want[i].t_ms);
    EXPECT_EQ(rows[i].speed_ms, want[i].speed_ms);
    EXPECT_TRUE(same_temp(rows[i].temp_c, want[i].temp_c));
    EXPECT_EQ(rows[i].unit_code, want[i].unit_code);
    EXPECT_EQ(rows[i].flags, want[i].flags);
  }
  EXPECT_EQ(session.info.started_ms, want.front().t_ms);
  EXPECT_EQ(session.ended_ms, want.back().t_ms);
  EXPECT_NE(run.output().find("finished: 300 samples, 8 refits; exiting"), std::string::npos)
      << run.output();
}

TEST(DaemonReplay, AtTheEndTheDaemonKeepsServingAndSaysTheReplayIsDone) {
  const fs::path capture = kCaptures / "sim-case3-kmh-faults.bin";
  ReplayRun run;
  run.start({"--replay", capture.string(), "--speed", "0"});
  std::optional<nlohmann::json> status;
  ASSERT_TRUE(wait_until(
      [&] {
        status = get_json(run.port, "/api/status");
        return status && (*status)["replay"].is_object() && (*status)["replay"]["done"] == true;
      },
      15s, 50ms))
      << (status ? status->dump() : "no status") << "\n"
      << run.output();
  std::ifstream ein(fs::path(capture).replace_extension("").string() + ".expected.json");
  const auto expected = nlohmann::json::parse(ein);
  const auto& s = *status;
  EXPECT_EQ(s["device"]["status"], "disconnected");
  EXPECT_EQ(s["device"]["port"], "replay:" + capture.string());
  EXPECT_EQ(s["samples"], decoded_samples(capture).size());
  EXPECT_EQ(s["ingest"]["frames"], expected.at("counters"));
  EXPECT_EQ(s["ingest"]["bytes_read"], fs::file_size(capture));
  EXPECT_EQ(s["replay"]["format"], "capture");
  EXPECT_EQ(s["replay"]["position"], fs::file_size(capture));
  EXPECT_EQ(s["replay"]["total"], fs::file_size(capture));
  EXPECT_EQ(s["replay"]["speed"], 0.0);
  ASSERT_TRUE(run.daemon->running()) << "the daemon must keep serving after the replay";
  run.daemon->signal(SIGTERM);
  EXPECT_EQ(run.daemon->wait_exit(10s), 0) << run.output();
}

TEST(DaemonReplay, CheckConfigReadsTheReplayFile) {
  TempDir tmp;
  const fs::path bad = tmp.path() / "bad.csv";
  std::ofstream(bad) << "t_ms,speed_ms,temp_c,unit,flags\n1765596360000,3.5,,08,0\n"
                     << "garbage line\n";
  const struct {
    std::vector<std::string> args;
    int code;
    std::string want;
  } cases[] = {
      {{"--replay", bad.string()}, 2, bad.string() + ":3: expected 5 fields, found 1"},
      {{"--replay", (tmp.path() / "none.bin").string()},
       2,
       (tmp.path() / "none.bin").string() + ": cannot open: No such file or directory"},
      {{"--replay", (kCaptures / "sim-case1-ms.bin").string()}, 0, "replay ok: "},
      {{"--speed", "2"}, 2, "--speed needs --replay FILE"},
      {{"--replay", bad.string(), "--speed", "fast"}, 2, "--speed: \"fast\" is not a number"},
  };
  int n = 0;
  for (const auto& c : cases) {
    const fs::path log = tmp.path() / ("check-" + std::to_string(n++) + ".log");
    std::vector<std::string> a{kWindlogd, "--config", "/dev/null", "--check-config"};
    a.insert(a.end(), c.args.begin(), c.args.end());
    Process p(a, log);
    EXPECT_EQ(p.wait_exit(10s), c.code) << read_file(log);
    EXPECT_NE(read_file(log).find(c.want), std::string::npos) << read_file(log);
  }
  // Not --check-config: the same refusal, before any database is made.
  ReplayRun run;
  run.start({"--replay", bad.string()});
  EXPECT_EQ(run.daemon->wait_exit(10s), 2);
  EXPECT_NE(run.output().find(bad.string() + ":3:"), std::string::npos) << run.output();
  EXPECT_FALSE(fs::exists(run.db));
}

}  // namespace
}  // namespace windlog::tests
