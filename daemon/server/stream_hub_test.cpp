#include "daemon/server/stream_hub.hpp"

#include <gtest/gtest.h>

#include <boost/asio/io_context.hpp>
#include <chrono>
#include <cmath>
#include <cstring>
#include <map>
#include <set>

#include "common/clock.hpp"
#include "daemon/server/tick_grid.hpp"

namespace windlog::daemon::server {
namespace {

using namespace std::chrono_literals;

class FakeSource : public FrameSource {
 public:
  double field_time_s() const override { return 100.0; }
  SharedFrame render(const GroupKey& key, std::uint64_t seq, double t_s) override {
    ++renders;
    last_t_s = t_s;
    auto buf = std::make_shared<std::vector<std::byte>>(16);
    std::memcpy(buf->data(), &seq, 8);
    const auto nx = static_cast<std::uint64_t>(key.grid.nx);
    std::memcpy(buf->data() + 8, &nx, 8);
    return buf;
  }
  int renders = 0;
  double last_t_s = 0;
};

class FakeSubscriber : public Subscriber {
 public:
  void deliver_frame(const SharedFrame& f) override { frames.push_back(f); }
  void deliver_text(const SharedText& t) override { texts.push_back(*t); }
  std::vector<SharedFrame> frames;
  std::vector<std::string> texts;
};

protocol::Subscription sub(int nx, double rate_hz) {
  protocol::Subscription s;
  s.grid = {nx, 4, 0.5, 0.5};
  s.rate_hz = rate_hz;
  s.height_m = 1;
  return s;
}

std::uint64_t nx_of(const SharedFrame& f) {
  std::uint64_t nx = 0;
  std::memcpy(&nx, f->data() + 8, 8);
  return nx;
}

TEST(StreamHub, SameSubscriptionSharesOneEncodedFrame) {
  boost::asio::io_context io;
  FakeSource source;
  StreamHub hub(io, source);
  auto a = std::make_shared<FakeSubscriber>();
  auto b = std::make_shared<FakeSubscriber>();
  hub.subscribe(a, sub(8, 50));
  hub.subscribe(b, sub(8, 50));
  EXPECT_EQ(hub.group_count(), 1u);
  io.run_for(200ms);
  ASSERT_GT(a->frames.size(), 3u);
  // Same shared buffers, not copies: one render per tick for both.
  const std::size_t common = std::min(a->frames.size(), b->frames.size());
  for (std::size_t i = 0; i < common; ++i) EXPECT_EQ(a->frames[i].get(), b->frames[i].get());
  EXPECT_EQ(static_cast<std::size_t>(source.renders), hub.counters().frames_rendered);
  EXPECT_LE(static_cast<std::size_t>(source.renders), common + 1);
}

TEST(StreamHub, EachEncodingIsItsOwnGroup) {
  boost::asio::io_context io;
  FakeSource source;
  StreamHub hub(io, source);
  auto f32 = std::make_shared<FakeSubscriber>();
  auto f16 = std::make_shared<FakeSubscriber>();
  protocol::Subscription half = sub(8, 50);
  half.encoding = protocol::FrameEncoding::kF16;
  hub.subscribe(f32, sub(8, 50));
  hub.subscribe(f16, half);
  EXPECT_EQ(hub.group_count(), 2u);
  EXPECT_NE(group_key(half), group_key(sub(8, 50)));
  EXPECT_EQ(group_key(half).encoding, protocol::FrameEncoding::kF16);
  // Switching the f16 subscriber back to f32 joins the f32 group.
  hub.subscribe(f16, sub(8, 50));
  EXPECT_EQ(hub.group_count(), 1u);
  EXPECT_EQ(hub.subscriber_count(), 2u);
}

TEST(StreamHub, RateIsKeptAndFieldTimeIsNominal) {
  boost::asio::io_context io;
  FakeSource source;
  StreamHub hub(io, source);
  auto a = std::make_shared<FakeSubscriber>();
  constexpr double kRateHz = 40;
  hub.subscribe(a, sub(4, kRateHz));
  io.run_for(500ms);
  // 0.5 s at 40 Hz is 20 frames (+1 for the frame at t = 0); allow scheduling slack.
  EXPECT_GE(a->frames.size(), 18u);
  EXPECT_LE(a->frames.size(), 22u);
  std::uint64_t seq = 0;
  std::memcpy(&seq, a->frames.back()->data(), 8);
  EXPECT_NEAR(source.last_t_s, 100.0 + static_cast<double>(seq) / kRateHz, 1e-9);
}

// A field clock that runs in real time from an arbitrary origin, recording when each group's
// frames were asked for.
class ClockSource : public FrameSource {
 public:
  double field_time_s() const override { return kOffsetS + elapsed_s(epoch_); }
  SharedFrame render(const GroupKey& key, std::uint64_t, double t_s) override {
    times[key.grid.nx].push_back(t_s);
    if (field_time_s() < t_s - 1e-6) ++early;
    return std::make_shared<std::vector<std::byte>>(16);
  }
  static constexpr double kOffsetS = 12.345678;
  MonotonicClock::time_point epoch_ = MonotonicClock::now();
  std::map<int, std::vector<double>> times;  // by grid.nx
  int early = 0;
};

TEST(StreamHub, GroupTicksShareOneTimeGrid) {
  struct Case {
    const char* name;
    double rate_a_hz, rate_b_hz;
  };
  for (const Case& c :
       {Case{"same rate", 40, 40}, Case{"half rate", 40, 20}, Case{"fractional rate", 15, 7.5}}) {
    SCOPED_TRACE(c.name);
    boost::asio::io_context io;
    ClockSource source;
    StreamHub hub(io, source);
    auto a = std::make_shared<FakeSubscriber>();
    auto b = std::make_shared<FakeSubscriber>();
    hub.subscribe(a, sub(4, c.rate_a_hz));
    io.run_for(37ms);  // b starts off a's grid by an arbitrary fraction of a period
    hub.subscribe(b, sub(8, c.rate_b_hz));
    io.run_for(500ms);
    hub.stop();
    EXPECT_EQ(source.early, 0) << "a frame was rendered before its instant";
    const auto& ta = source.times[4];
    const auto& tb = source.times[8];
    ASSERT_GE(ta.size(), 3u);
    ASSERT_GE(tb.size(), 3u);
    for (const auto& [rate_hz, times] : {std::pair{c.rate_a_hz, ta}, std::pair{c.rate_b_hz, tb}}) {
      for (double t : times) {
        // Exactly k / rate: the very double tick_time_s makes for that k.
        const auto k = static_cast<std::uint64_t>(std::llround(t * rate_hz));
        EXPECT_EQ(t, tick_time_s(k, rate_hz)) << t;
      }
    }
    // Every instant of the slower grid is an instant of the faster one, to the bit. A loaded
    // machine may skip a late tick of either group, so the instants both streamed are counted
    // rather than required one by one.
    const std::set<double> fast(ta.begin(), ta.end());
    std::size_t shared = 0;
    for (double t : tb) {
      const auto k = static_cast<std::uint64_t>(std::llround(t * c.rate_a_hz));
      EXPECT_EQ(t, tick_time_s(k, c.rate_a_hz)) << t;
      if (fast.contains(t)) ++shared;
    }
    EXPECT_GE(shared, 2u);
  }
}

TEST(TickGrid, FirstTickIsTheNextInstant) {
  struct Case {
    double now_s, rate_hz;
    std::uint64_t k;
  };
  for (const Case& c : {Case{0, 60, 0}, Case{0.001, 60, 1}, Case{1.0, 60, 60}, Case{0.1, 30, 3},
                        Case{100.01, 7.5, 751}, Case{-1, 10, 0}}) {
    EXPECT_EQ(first_tick_index(c.now_s, c.rate_hz), c.k) << c.now_s << " s at " << c.rate_hz;
    EXPECT_GE(tick_time_s(c.k, c.rate_hz), std::max(0.0, c.now_s) - 1e-9);
  }
  EXPECT_EQ(tick_time_s(3, 30), tick_time_s(6, 60));
}

TEST(StreamHub, ChangingSubscriptionMovesTheClient) {
  boost::asio::io_context io;
  FakeSource source;
  StreamHub hub(io, source);
  auto a = std::make_shared<FakeSubscriber>();
  hub.subscribe(a, sub(8, 50));
  io.run_for(100ms);
  hub.subscribe(a, sub(16, 50));
  EXPECT_EQ(hub.group_count(), 1u);  // the empty old group is gone
  a->frames.clear();
  io.run_for(100ms);
  ASSERT_FALSE(a->frames.empty());
  for (const auto& f : a->frames) EXPECT_EQ(nx_of(f), 16u);
  hub.unsubscribe(a.get());
  EXPECT_EQ(hub.group_count(), 0u);
  a->frames.clear();
  io.run_for(60ms);
  EXPECT_TRUE(a->frames.empty());
}

TEST(StreamHub, DeadSubscribersArePruned) {
  boost::asio::io_context io;
  FakeSource source;
  StreamHub hub(io, source);
  auto a = std::make_shared<FakeSubscriber>();
  hub.subscribe(a, sub(8, 50));
  a.reset();
  io.run_for(100ms);
  EXPECT_EQ(hub.group_count(), 0u);
  EXPECT_EQ(hub.client_count(), 0u);
}

TEST(StreamHub, ChannelsReachOnlyTheirSubscribers) {
  boost::asio::io_context io;
  FakeSource source;
  StreamHub hub(io, source);
  auto plain = std::make_shared<FakeSubscriber>();
  auto fits = std::make_shared<FakeSubscriber>();
  auto idle = std::make_shared<FakeSubscriber>();
  hub.subscribe(plain, sub(4, 10));
  auto s = sub(4, 10);
  s.fits = true;
  hub.subscribe(fits, s);
  hub.add_client(idle);
  hub.publish_channel(Channel::kFits, "fit");
  hub.publish_event("event");
  EXPECT_EQ(plain->texts, std::vector<std::string>{"event"});
  EXPECT_EQ(fits->texts, (std::vector<std::string>{"fit", "event"}));
  EXPECT_EQ(idle->texts, std::vector<std::string>{"event"});
}

}  // namespace
}  // namespace windlog::daemon::server
