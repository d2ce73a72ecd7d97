// am4204-sim -> windlogd -> database, as real processes on a pty: what the simulator
// sent is what the database holds, a fit appears after a window, SIGTERM closes the session, and
// a pulled device is recorded while ingest resumes after the reconnect.
#include <gtest/gtest.h>

#include <algorithm>

#include "store/store.hpp"
#include "tests/harness.hpp"
#include "tests/store_read.hpp"

namespace windlog::tests {
namespace {

constexpr double kSpeedTolMs = 1e-9;  // the store keeps the decoded double exactly
constexpr std::size_t kAlignSamples = 16;

// The speeds the simulator logged as sent, in order.
std::vector<double> logged_speeds(const fs::path& log) {
  std::vector<double> out;
  std::ifstream in(log);
  std::string line;
  while (std::getline(in, line)) {
    const auto j = nlohmann::json::parse(line, nullptr, false);
    if (j.is_discarded() || j.value("type", "") != "frame" || j.value("kind", "") != "speed") {
      continue;
    }
    out.push_back(j.at("si").get<double>());
  }
  return out;
}

TEST(DaemonIngest, SimulatorSamplesReachTheStoreAndAFitAppears) {
  TempDir tmp;
  Station st;
  ASSERT_TRUE(
      st.start(tmp.path(), {"--preset", "case1", "--speedup", "40"},
               {"--sample-clock", "frames", "--model.window", "256", "--model.refit_every", "128"}))
      << st.daemon_log();
  std::optional<nlohmann::json> status;
  const bool fitted = wait_until(
      [&] {
        status = get_json(st.port, "/api/status");
        return status && (*status)["samples"].get<int>() >= 400 &&
               (*status)["refits"].get<int>() >= 1;
      },
      25s, 200ms);
  ASSERT_TRUE(fitted) << (status ? status->dump() : "no status") << "\n" << st.daemon_log();
  EXPECT_EQ((*status)["device"]["status"], "connected");

  st.daemon->signal(SIGTERM);
  const auto code = st.daemon->wait_exit(10s);
  ASSERT_TRUE(code.has_value()) << "windlogd did not exit after SIGTERM";
  EXPECT_EQ(*code, 0) << st.daemon_log();
  st.sim->signal(SIGTERM);
  st.sim->wait_exit(5s);

  auto db = open_read_only(st.db);
  auto sessions = db.list_sessions();
  ASSERT_TRUE(sessions);
  ASSERT_EQ(sessions->size(), 1u);
  const auto& session = sessions->front();
  EXPECT_TRUE(session.ended_ms.has_value()) << "SIGTERM must close the session";

  std::vector<double> stored;
  ASSERT_TRUE(db.scan_samples(session.id, {}, [&](const store::SampleRow& r) {
    stored.push_back(r.speed_ms);
    return true;
  }));
  ASSERT_GE(stored.size(), 400u);
  // The daemon may have opened the pty after the simulator's first frames; every stored sample
  // must then be the logged sequence from some offset on, without a gap or an extra.
  const std::vector<double> sent = logged_speeds(st.sim_log);
  ASSERT_GE(sent.size(), stored.size());
  std::optional<std::size_t> offset;
  for (std::size_t o = 0; o + kAlignSamples <= sent.size() && !offset; ++o) {
    bool match = true;
    for (std::size_t k = 0; k < kAlignSamples && match; ++k) {
      match = std::abs(sent[o + k] - stored[k]) <= kSpeedTolMs;
    }
    if (match) offset = o;
  }
  ASSERT_TRUE(offset.has_value()) << "stored samples do not start anywhere in the sim's log";
  ASSERT_LE(*offset + stored.size(), sent.size());
  for (std::size_t k = 0; k < stored.size(); ++k) {
    ASSERT_NEAR(stored[k], sent[*offset + k], kSpeedTolMs) << "sample " << k;
  }

  auto fits = db.list_fits(session.id);
  ASSERT_TRUE(fits);
  ASSERT_GE(fits->size(), 1u);
  EXPECT_EQ(fits->front().sample_count, 256);
  EXPECT_GT(fits->front().mean_speed_ms, 0.0);
}

TEST(DaemonIngest, PullingTheDeviceIsRecordedAndIngestResumes) {
  TempDir tmp;
  Station st;
  // disconnect-every is in simulated seconds: every 2 s of wall time at speedup 20.
  ASSERT_TRUE(st.start(tmp.path(),
                       {"--preset", "case1", "--speedup", "20", "--faults", "disconnect-every=40"},
                       {"--sample-clock", "frames"}))
      << st.daemon_log();
  WsClient ws;  // hears the device events of the unplug
  ASSERT_TRUE(ws.connect(st.port));
  std::optional<nlohmann::json> status;
  ASSERT_TRUE(wait_until(
      [&] {
        status = get_json(st.port, "/api/status");
        return status && (*status)["ingest"].value("connects", 0) >= 2;
      },
      20s, 100ms))
      << (status ? status->dump() : "no status") << "\n"
      << st.daemon_log();
  const int samples_after_replug = (*status)["samples"].get<int>();
  ASSERT_TRUE(wait_until(
      [&] {
        status = get_json(st.port, "/api/status");
        return status && (*status)["samples"].get<int>() >= samples_after_replug + 20;
      },
      10s, 100ms))
      << "ingest did not resume after the reconnect";
  // The states of one outage, in order: disconnected (with the reason), reconnecting while the
  // transport backs off, connected.
  std::vector<std::string> states;
  for (int i = 0; i < 200; ++i) {
    const auto e = ws.read_json("event", 200ms);
    if (!e) break;
    if (e->value("event", "") == "device") states.push_back(e->value("status", ""));
  }
  const std::vector<std::string> outage{"disconnected", "reconnecting", "connected"};
  EXPECT_NE(std::search(states.begin(), states.end(), outage.begin(), outage.end()), states.end())
      << nlohmann::json(states).dump();

  st.daemon->signal(SIGTERM);
  ASSERT_EQ(st.daemon->wait_exit(10s), 0);
  auto db = open_read_only(st.db);
  auto sessions = db.list_sessions();
  ASSERT_TRUE(sessions && !sessions->empty());
  auto events = db.list_events(sessions->back().id);
  ASSERT_TRUE(events);
  int connects = 0, disconnects = 0;
  for (const auto& e : *events) {
    connects += e.kind == store::EventKind::kConnect;
    disconnects += e.kind == store::EventKind::kDisconnect;
  }
  EXPECT_GE(disconnects, 1);
  EXPECT_GE(connects, 2);
}

TEST(DaemonIngest, SighupReopensTheDeviceAndIngestGoesOn) {
  TempDir tmp;
  Station st;
  ASSERT_TRUE(
      st.start(tmp.path(), {"--preset", "case1", "--speedup", "20"}, {"--sample-clock", "frames"}))
      << st.daemon_log();
  std::optional<nlohmann::json> status;
  ASSERT_TRUE(wait_until(
      [&] {
        status = get_json(st.port, "/api/status");
        return status && (*status)["samples"].get<int>() >= 20;
      },
      10s));
  const int before = (*status)["samples"].get<int>();
  st.daemon->signal(SIGHUP);
  ASSERT_TRUE(wait_until(
      [&] {
        status = get_json(st.port, "/api/status");
        return status && (*status)["samples"].get<int>() >= before + 40;
      },
      10s))
      << st.daemon_log();
  EXPECT_NE(st.daemon_log().find("reload: reopening the device"), std::string::npos);
  st.daemon->signal(SIGTERM);
  EXPECT_EQ(st.daemon->wait_exit(10s), 0);
}

}  // namespace
}  // namespace windlog::tests
