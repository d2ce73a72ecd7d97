// windlog collect against two real stations (am4204-sim + windlogd publishing to a mosquitto on
// loopback): one central session per station with the station's site, and every archived sample
// equal to the one the station stored itself; and a persistent session that keeps the samples
// published while collect was stopped.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <set>

#include "store/store.hpp"
#include "tests/broker.hpp"

namespace windlog::tests {
namespace {

constexpr std::int64_t kMinSamples = 100;  // per station, at speedup 20: about 5 s

std::optional<store::Store> open_read_only(const fs::path& db) {
  store::OpenOptions o;
  o.read_only = true;
  auto s = store::Store::open(db.string(), o);
  if (!s) return std::nullopt;
  return std::move(*s);
}

std::map<std::int64_t, store::SampleRow> samples_by_t(store::Store& db, store::SessionId id) {
  std::map<std::int64_t, store::SampleRow> out;
  auto n = db.scan_samples(id, {}, [&](const store::SampleRow& r) {
    out.emplace(r.t_ms, r);
    return true;
  });
  EXPECT_TRUE(n) << n.error().describe();
  return out;
}

// The central sessions whose device_path ends in "/<topic key>".
std::vector<store::SessionRow> sessions_of(const std::vector<store::SessionRow>& all,
                                           const std::string& key) {
  std::vector<store::SessionRow> out;
  for (const auto& s : all) {
    if (s.info.device_path.ends_with("/" + key)) out.push_back(s);
  }
  return out;
}

// Samples the central database holds for the station, over all its sessions (0 if unreadable).
std::int64_t central_samples(const fs::path& db, const std::string& key) {
  auto central = open_read_only(db);
  if (!central) return 0;
  auto all = central->list_sessions();
  if (!all) return 0;
  std::int64_t n = 0;
  for (const auto& s : sessions_of(*all, key)) n += s.sample_count;
  return n;
}

// Samples of the station's newest central session (0 if none or unreadable).
std::int64_t last_session_samples(const fs::path& db, const std::string& key) {
  auto central = open_read_only(db);
  if (!central) return 0;
  auto all = central->list_sessions();
  if (!all) return 0;
  const auto mine = sessions_of(*all, key);
  return mine.empty() ? 0 : mine.back().sample_count;
}

std::int64_t daemon_samples(const Station& st) {
  auto status = get_json(st.port, "/api/status");
  return status ? status->value("samples", std::int64_t{0}) : 0;
}

// The summary collect --json printed last (its log also has stderr lines before it).
nlohmann::json summary(const std::string& log) {
  const auto at = log.rfind("\n{\n");
  const std::string text = at == std::string::npos ? log : log.substr(at + 1);
  return nlohmann::json::parse(text, nullptr, false);
}

std::vector<std::string> collect_argv(const Broker& broker, const fs::path& db) {
  return {kWindlog,     "collect", "--broker",    broker.url(),   "--db",  db.string(),
          "--duration", "90",      "--client-id", "collect-test", "--json"};
}

void stop_station(Station& st) {
  st.daemon->signal(SIGTERM);
  EXPECT_EQ(st.daemon->wait_exit(10s), 0) << st.daemon_log();
  st.sim->signal(SIGTERM);
  st.sim->wait_exit(5s);
}

void expect_same_samples(store::Store& central, const store::SessionRow& cs, store::Store& own,
                         store::SessionId own_id) {
  const auto mine = samples_by_t(own, own_id);
  std::int64_t compared = 0;
  for (const auto& [t_ms, row] : samples_by_t(central, cs.id)) {
    SCOPED_TRACE("t_ms " + std::to_string(t_ms));
    auto it = mine.find(t_ms);
    ASSERT_NE(it, mine.end()) << "central sample not in the station's own database";
    EXPECT_EQ(row.speed_ms, it->second.speed_ms);
    if (std::isnan(it->second.temp_c)) {
      EXPECT_TRUE(std::isnan(row.temp_c));
    } else {
      EXPECT_EQ(row.temp_c, it->second.temp_c);
    }
    EXPECT_EQ(row.unit_code, it->second.unit_code);
    EXPECT_EQ(row.flags, it->second.flags);
    ++compared;
  }
  EXPECT_EQ(compared, cs.sample_count);
}

TEST(MqttCollect, TwoStationsArchiveIntoOneCentralDatabase) {
  TempDir tmp;
  Broker broker;
  ASSERT_TRUE(broker.start(tmp.path())) << broker.log();
  const fs::path central_db = tmp.path() / "central.db";
  Process collect(collect_argv(broker, central_db), tmp.path() / "collect.log");
  auto collect_log = [&] { return read_file(tmp.path() / "collect.log"); };

  // One station names its terrain, the other its roughness (windlogd takes one of the two).
  struct Site {
    std::string station, name;
    std::vector<std::string> args;
  };
  const Site sites[2] = {{"s1", "Roof", {"--site.height_m=10", "--site.terrain=suburban"}},
                         {"s2", "Mast", {"--site.height_m=30", "--site.roughness_m=0.03"}}};
  Station st[2];
  for (int i = 0; i < 2; ++i) {
    const fs::path dir = tmp.path() / sites[i].station;
    fs::create_directories(dir);
    std::vector<std::string> daemon_args{"--sample-clock", "frames", "--mqtt.url=" + broker.url(),
                                         "--site.station=" + sites[i].station,
                                         "--site.name=" + sites[i].name};
    daemon_args.insert(daemon_args.end(), sites[i].args.begin(), sites[i].args.end());
    ASSERT_TRUE(st[i].start(dir, {"--preset", "case1", "--speedup", "20"}, daemon_args))
        << st[i].daemon_log();
  }
  for (int i = 0; i < 2; ++i) {
    const std::string key = "windlog/" + sites[i].station;
    ASSERT_TRUE(wait_until(
        [&] {
          return daemon_samples(st[i]) >= kMinSamples &&
                 central_samples(central_db, key) >= kMinSamples;
        },
        40s, 200ms))
        << "daemon " << daemon_samples(st[i]) << ", central " << central_samples(central_db, key)
        << "\n"
        << st[i].daemon_log() << "\n"
        << collect_log();
  }

  collect.signal(SIGTERM);
  const auto code = collect.wait_exit(10s);
  ASSERT_TRUE(code.has_value()) << "collect did not stop at SIGTERM\n" << collect_log();
  EXPECT_EQ(*code, 0) << collect_log();
  for (auto& s : st) stop_station(s);

  const auto sum = summary(collect_log());
  ASSERT_TRUE(sum.is_object()) << collect_log();
  EXPECT_EQ(sum["stations"], 2);
  EXPECT_EQ(sum["sessions"], 2);
  EXPECT_GE(sum["samples"].get<std::int64_t>(), 2 * kMinSamples);
  for (const char* k : {"not_json", "foreign", "malformed", "ignored", "refused"}) {
    EXPECT_EQ(sum[k], 0) << k;
  }
  EXPECT_GE(sum["connects"].get<int>(), 1);

  auto central = open_read_only(central_db);
  ASSERT_TRUE(central);
  auto all = central->list_sessions();
  ASSERT_TRUE(all);
  ASSERT_EQ(all->size(), 2u);
  for (int i = 0; i < 2; ++i) {
    SCOPED_TRACE(sites[i].station);
    const std::string key = "windlog/" + sites[i].station;
    const auto mine = sessions_of(*all, key);
    ASSERT_EQ(mine.size(), 1u);
    const auto& cs = mine.front();
    EXPECT_TRUE(cs.ended_ms.has_value()) << "collect closes its sessions at exit";
    EXPECT_GE(cs.sample_count, kMinSamples);
    EXPECT_EQ(cs.info.device_path, broker.url() + "/" + key);

    auto own = open_read_only(st[i].db);
    ASSERT_TRUE(own);
    auto own_sessions = own->list_sessions();
    ASSERT_TRUE(own_sessions);
    ASSERT_EQ(own_sessions->size(), 1u);
    const auto& os = own_sessions->front();
    EXPECT_EQ(cs.info.started_ms, os.info.started_ms);
    EXPECT_EQ(cs.info.site, os.info.site);
    EXPECT_EQ(cs.info.site, sites[i].name);
    EXPECT_EQ(cs.info.height_m, os.info.height_m);
    EXPECT_EQ(cs.info.roughness_m, os.info.roughness_m);
    EXPECT_EQ(cs.info.terrain, os.info.terrain);
    EXPECT_NE(cs.info.notes.find("remote session " + std::to_string(os.id)), std::string::npos)
        << cs.info.notes;
    expect_same_samples(*central, cs, *own, os.id);
  }
}

TEST(MqttCollect, APersistentSessionKeepsWhatWasPublishedWhileCollectWasDown) {
  TempDir tmp;
  Broker broker;
  BrokerOptions bo;
  bo.max_queued_messages = 5000;  // the samples and states of the pause, with room to spare
  ASSERT_TRUE(broker.start(tmp.path(), bo)) << broker.log();
  const fs::path central_db = tmp.path() / "central.db";
  const std::string key = "windlog/s1";
  auto first =
      std::make_unique<Process>(collect_argv(broker, central_db), tmp.path() / "collect1.log");
  Station st;
  const fs::path dir = tmp.path() / "s1";
  fs::create_directories(dir);
  ASSERT_TRUE(
      st.start(dir, {"--preset", "case1", "--speedup", "20"},
               {"--sample-clock", "frames", "--mqtt.url=" + broker.url(), "--site.station=s1"}))
      << st.daemon_log();
  ASSERT_TRUE(wait_until([&] { return central_samples(central_db, key) >= 40; }, 30s, 200ms))
      << read_file(tmp.path() / "collect1.log");
  first->signal(SIGTERM);
  ASSERT_EQ(first->wait_exit(10s), 0) << read_file(tmp.path() / "collect1.log");
  first.reset();

  // The station goes on publishing for a while with nobody listening.
  const std::int64_t at_stop = daemon_samples(st);
  ASSERT_TRUE(wait_until([&] { return daemon_samples(st) >= at_stop + 60; }, 20s, 100ms));
  Process second(collect_argv(broker, central_db), tmp.path() / "collect2.log");
  // The backlog is at least what the station published between the two runs; 20 more are live.
  const std::int64_t backlog = daemon_samples(st) - at_stop;
  ASSERT_TRUE(
      wait_until([&] { return last_session_samples(central_db, key) >= backlog + 20; }, 30s, 200ms))
      << read_file(tmp.path() / "collect2.log");
  second.signal(SIGTERM);
  ASSERT_EQ(second.wait_exit(10s), 0) << read_file(tmp.path() / "collect2.log");
  stop_station(st);

  auto central = open_read_only(central_db);
  ASSERT_TRUE(central);
  auto all = central->list_sessions();
  ASSERT_TRUE(all);
  const auto runs = sessions_of(*all, key);
  ASSERT_EQ(runs.size(), 2u) << "one central session per run of collect";
  auto own = open_read_only(st.db);
  ASSERT_TRUE(own);
  auto own_sessions = own->list_sessions();
  ASSERT_TRUE(own_sessions && own_sessions->size() == 1u);
  const auto mine = samples_by_t(*own, own_sessions->front().id);
  // Together the two runs hold every sample the station stored from the first archived one to
  // the last: nothing published during the pause is missing.
  std::set<std::int64_t> archived;
  for (const auto& r : runs) {
    EXPECT_EQ(r.info.started_ms, own_sessions->front().info.started_ms);
    for (const auto& [t_ms, row] : samples_by_t(*central, r.id)) archived.insert(t_ms);
  }
  ASSERT_FALSE(archived.empty());
  std::int64_t missing = 0;
  for (auto it = mine.lower_bound(*archived.begin()); it != mine.upper_bound(*archived.rbegin());
       ++it) {
    missing += archived.count(it->first) == 0;
  }
  EXPECT_EQ(missing, 0) << read_file(tmp.path() / "collect2.log");
  // The second run started with the backlog: its first sample is right after the first run's last.
  const auto first_run = samples_by_t(*central, runs[0].id);
  const auto second_run = samples_by_t(*central, runs[1].id);
  ASSERT_FALSE(first_run.empty());
  ASSERT_FALSE(second_run.empty());
  auto next = mine.upper_bound(first_run.rbegin()->first);
  ASSERT_NE(next, mine.end());
  EXPECT_EQ(second_run.begin()->first, next->first);
}

}  // namespace
}  // namespace windlog::tests
