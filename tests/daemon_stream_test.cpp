// The WebSocket stream of a running windlogd fed by am4204-sim (docs/protocol.md):
// shape and rate, validation, subscription changes, a slow client beside a fast one, the JSON
// API, static-file refusals and the `windlog subscribe` client.
#include <gtest/gtest.h>

#include <optional>
#include <string>

#include "protocol/client_message.hpp"
#include "protocol/field_frame.hpp"
#include "tests/harness.hpp"

namespace windlog::tests {
namespace {

constexpr double kRateTolerance = 0.10;  // the requested rate +-10 %
constexpr auto kMeasure = 3s;

class DaemonStream : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    tmp_ = new TempDir;
    station_ = new Station;
    ok_ = station_->start(tmp_->path(), {"--preset", "case1", "--speedup", "5"},
                          {"--sample-clock", "frames"});
  }
  static void TearDownTestSuite() {
    delete station_;
    delete tmp_;
  }
  void SetUp() override { ASSERT_TRUE(ok_) << station_->daemon_log(); }

  // A subscribe to an nx by ny grid at 0.5 m spacing; height and components default to the
  // server's.
  static std::string subscribe(int nx, int ny, double rate_hz,
                               std::optional<double> height_m = std::nullopt,
                               std::optional<protocol::ComponentSet> components = std::nullopt) {
    protocol::SubscribeRequest request;
    request.grid = {nx, ny, 0.5, 0.5};
    request.rate_hz = rate_hz;
    request.height_m = height_m;
    request.components = components;
    return protocol::subscribe_json(request);
  }

  // Frames received over `span`, as decoded frames with their arrival times.
  struct Received {
    std::vector<protocol::FieldFrame> frames;
    std::vector<std::chrono::steady_clock::time_point> at;
    std::vector<nlohmann::json> texts;
  };
  static Received collect(WsClient& c, std::chrono::milliseconds span) {
    Received r;
    const auto end = std::chrono::steady_clock::now() + span;
    while (std::chrono::steady_clock::now() < end) {
      auto m = c.read(1s);
      if (!m) break;
      if (m->text) {
        r.texts.push_back(nlohmann::json::parse(m->data, nullptr, false));
        continue;
      }
      auto f =
          protocol::decode_field_frame(std::as_bytes(std::span(m->data.data(), m->data.size())));
      if (!f) continue;
      r.frames.push_back(std::move(*f));
      r.at.push_back(std::chrono::steady_clock::now());
    }
    return r;
  }
  static double rate_of(const Received& r) {
    if (r.frames.size() < 2) return 0;
    return static_cast<double>(r.frames.size() - 1) /
           std::chrono::duration<double>(r.at.back() - r.at.front()).count();
  }

  static TempDir* tmp_;
  static Station* station_;
  static bool ok_;
};
TempDir* DaemonStream::tmp_ = nullptr;
Station* DaemonStream::station_ = nullptr;
bool DaemonStream::ok_ = false;

TEST_F(DaemonStream, HelloThenFramesOfTheRequestedShapeAtTheRequestedRate) {
  WsClient c;
  ASSERT_TRUE(c.connect(station_->port));
  auto hello = c.read_json("hello", 3s);
  ASSERT_TRUE(hello);
  EXPECT_EQ((*hello)["protocol"], 1);
  EXPECT_TRUE((*hello)["model"].contains("source"));
  constexpr double kRateHz = 30;
  ASSERT_TRUE(c.send(subscribe(16, 8, kRateHz, 0.5)));
  auto ack = c.read_json("subscribed", 3s);
  ASSERT_TRUE(ack);
  EXPECT_EQ((*ack)["frame_bytes"],
            protocol::field_frame_bytes(16, 8, protocol::kComponentU | protocol::kComponentV));

  const Received r = collect(c, kMeasure);
  ASSERT_GE(r.frames.size(), 10u);
  for (const auto& f : r.frames) {
    EXPECT_EQ(f.header.nx, 16);
    EXPECT_EQ(f.header.ny, 8);
    EXPECT_EQ(f.u.size(), 16u * 8u);
    EXPECT_EQ(f.v.size(), 16u * 8u);
    EXPECT_FLOAT_EQ(f.header.height_m, 0.5f);
    EXPECT_GT(f.header.mean_speed_ms, 0.0f);
  }
  EXPECT_NEAR(rate_of(r), kRateHz, kRateHz * kRateTolerance);
  // Field times advance by exactly 1/rate per sequence number.
  const auto& a = r.frames.front().header;
  const auto& b = r.frames.back().header;
  EXPECT_NEAR(b.field_time_s - a.field_time_s, static_cast<double>(b.seq - a.seq) / kRateHz, 1e-6);
}

TEST_F(DaemonStream, MalformedSubscribeGetsAnErrorAndTheConnectionStaysUsable) {
  WsClient c;
  ASSERT_TRUE(c.connect(station_->port));
  ASSERT_TRUE(c.read_json("hello", 3s));
  ASSERT_TRUE(
      c.send(R"({"type":"subscribe","grid":{"nx":0,"ny":4,"dx_m":1,"dy_m":1},"rate_hz":5})"));
  auto err = c.read_json("error", 3s);
  ASSERT_TRUE(err);
  EXPECT_EQ((*err)["code"], "bad_field");
  EXPECT_EQ((*err)["field"], "grid.nx");
  ASSERT_TRUE(c.send("not json at all"));
  err = c.read_json("error", 3s);
  ASSERT_TRUE(err);
  EXPECT_EQ((*err)["code"], "bad_json");
  ASSERT_TRUE(c.send(std::string(8192, ' ')));
  err = c.read_json("error", 3s);
  ASSERT_TRUE(err);
  EXPECT_EQ((*err)["code"], "too_large");

  ASSERT_TRUE(c.send(subscribe(4, 4, 20)));
  ASSERT_TRUE(c.read_json("subscribed", 3s));
  const Received r = collect(c, 1s);
  EXPECT_GE(r.frames.size(), 10u);
}

TEST_F(DaemonStream, ASubscriptionChangeTakesEffect) {
  WsClient c;
  ASSERT_TRUE(c.connect(station_->port));
  ASSERT_TRUE(c.send(subscribe(8, 4, 30)));
  ASSERT_TRUE(c.read_json("subscribed", 3s));
  Received before = collect(c, 500ms);
  ASSERT_FALSE(before.frames.empty());
  EXPECT_EQ(before.frames.back().header.nx, 8);
  ASSERT_TRUE(c.send(subscribe(12, 6, 15, std::nullopt, protocol::ComponentSet{true, false})));
  ASSERT_TRUE(c.read_json("subscribed", 3s));
  // Frames queued before the change may still arrive; after them, only the new shape.
  Received after = collect(c, 1500ms);
  ASSERT_GE(after.frames.size(), 10u);
  const auto& last = after.frames.back();
  EXPECT_EQ(last.header.nx, 12);
  EXPECT_EQ(last.header.ny, 6);
  EXPECT_EQ(last.header.components, protocol::kComponentU);
  EXPECT_TRUE(last.v.empty());
  std::size_t new_shape = 0;
  for (const auto& f : after.frames) new_shape += f.header.nx == 12;
  EXPECT_GE(new_shape + 5, after.frames.size());
}

TEST_F(DaemonStream, ASlowClientDoesNotSlowAFastOne) {
  // The slow client asks for big frames and never reads; its tiny receive buffer fills at once.
  WsClient slow;
  ASSERT_TRUE(slow.connect(station_->port, "/v1/stream", 4096));
  ASSERT_TRUE(slow.send(subscribe(64, 64, 60)));
  WsClient fast;
  ASSERT_TRUE(fast.connect(station_->port));
  constexpr double kRateHz = 30;
  ASSERT_TRUE(fast.send(subscribe(16, 16, kRateHz)));
  ASSERT_TRUE(fast.read_json("subscribed", 3s));
  const Received r = collect(fast, kMeasure);
  EXPECT_NEAR(rate_of(r), kRateHz, kRateHz * kRateTolerance);
  // No gaps for the fast client.
  for (std::size_t i = 1; i < r.frames.size(); ++i) {
    EXPECT_EQ(r.frames[i].header.seq, r.frames[i - 1].header.seq + 1);
  }
  // The slow one lost frames and is told so once it reads again.
  auto dropped = slow.read_json("event", 5s);
  while (dropped && (*dropped)["event"] != "dropped") dropped = slow.read_json("event", 5s);
  ASSERT_TRUE(dropped);
  EXPECT_GT((*dropped)["total_dropped"].get<int>(), 0);
  auto status = get_json(station_->port, "/api/status");
  ASSERT_TRUE(status);
  EXPECT_GT((*status)["frames_dropped"].get<int>(), 0);
}

TEST_F(DaemonStream, JsonApiAnswersAndStaticFilesRefuseTraversal) {
  auto status = get_json(station_->port, "/api/status");
  ASSERT_TRUE(status);
  EXPECT_EQ((*status)["device"]["status"], "connected");
  auto sessions = get_json(station_->port, "/api/sessions");
  ASSERT_TRUE(sessions && sessions->is_array() && !sessions->empty());
  const auto id = (*sessions)[0]["id"].get<long>();
  // /api/status counts samples as they are ingested; /samples reads the store, which commits
  // once per store.flush_interval_s, so the first rows can trail the count by that interval.
  const std::string samples_url = "/api/sessions/" + std::to_string(id) + "/samples";
  std::optional<nlohmann::json> samples;
  ASSERT_TRUE(wait_until(
      [&] {
        samples = get_json(station_->port, samples_url);
        return samples && (*samples)["t_ms"].size() > 5;
      },
      10s));
  EXPECT_EQ((*samples)["t_ms"].size(), (*samples)["speed_ms"].size());
  EXPECT_TRUE(get_json(station_->port, "/api/sessions/" + std::to_string(id) + "/fits"));
  EXPECT_EQ(http_get(station_->port, "/api/sessions/999999/fits")->status, 404u);
  EXPECT_EQ(http_get(station_->port, "/api/sessions/x/fits")->status, 400u);
  EXPECT_EQ(http_get(station_->port, "/api/nothing")->status, 404u);
  EXPECT_EQ(http_get(station_->port, "/../etc/passwd")->status, 403u);
  EXPECT_EQ(http_get(station_->port, "/%2e%2e/%2e%2e/etc/passwd")->status, 403u);
}

TEST_F(DaemonStream, SubscribeCliPrintsOneLinePerFrame) {
  const fs::path out = tmp_->path() / "cli.out";
  const fs::path frames = tmp_->path() / "frames.bin";
  Process cli(
      {kWindlog, "subscribe", "ws://127.0.0.1:" + std::to_string(station_->port) + "/v1/stream",
       "--grid", "8x4", "--rate", "20", "--count", "5", "--json", "--out", frames.string()},
      out);
  ASSERT_EQ(cli.wait_exit(10s), 0) << read_file(out);
  std::istringstream lines(read_file(out));
  std::string line;
  int summaries = 0;
  while (std::getline(lines, line)) {
    const auto j = nlohmann::json::parse(line, nullptr, false);
    if (!j.is_discarded() && j.value("type", "") == "frame_summary") {
      ++summaries;
      EXPECT_EQ(j["nx"], 8);
      EXPECT_EQ(j["ny"], 4);
    }
  }
  EXPECT_EQ(summaries, 5);
  EXPECT_EQ(fs::file_size(frames), 5 * protocol::field_frame_bytes(8, 4, 3));
}

// A grid beyond the server's limits is refused by the server (bad_field): bad input, exit 2,
// like a grid the CLI itself refuses.
TEST_F(DaemonStream, SubscribeCliExitsTwoWhenTheServerRefusesTheGrid) {
  const fs::path out = tmp_->path() / "cli-refused.out";
  Process cli(
      {kWindlog, "subscribe", "ws://127.0.0.1:" + std::to_string(station_->port) + "/v1/stream",
       "--grid", "999x1", "--count", "1"},
      out);
  EXPECT_EQ(cli.wait_exit(10s), 2) << read_file(out);
  EXPECT_NE(read_file(out).find("\"grid.nx\""), std::string::npos) << read_file(out);
}

}  // namespace
}  // namespace windlog::tests
