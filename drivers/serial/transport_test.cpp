// The transport on a real pty: frames split across writes, hangup and reconnect to the same
// link, silence detection. Every wait is bounded.
#include "drivers/serial/transport.hpp"

#include "common/net.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "drivers/lutron/encoder.hpp"
#include "sim/pty.hpp"

namespace windlog::serial {
namespace {

using namespace std::chrono_literals;
constexpr auto kWaitLimit = 5s;  // per condition; far above what any step needs

std::string temp_link(const char* name) {
  return (std::filesystem::temp_directory_path() /
          (std::string("windlog-h3-") + name + "-" + std::to_string(::getpid())))
      .string();
}

std::vector<std::uint8_t> frame_bytes(double value) {
  auto enc = lutron::encode_value('1', *lutron::unit_by_name("m/s"), value, 2);
  return {enc->frame.begin(), enc->frame.end()};
}

struct Harness {
  boost::asio::io_context io;
  std::vector<double> values;
  std::vector<StatusKind> statuses;
  std::unique_ptr<SerialTransport> transport;

  explicit Harness(TransportOptions opt) {
    transport = std::make_unique<SerialTransport>(
        io, std::move(opt),
        [this](const TimedReading& r, const lutron::FrameCounters&) {
          values.push_back(r.reading.value);
        },
        [this](const StatusEvent& e) { statuses.push_back(e.kind); });
    transport->start();
  }
  bool run_until(const std::function<bool()>& done) {
    const auto deadline = std::chrono::steady_clock::now() + kWaitLimit;
    while (!done()) {
      if (std::chrono::steady_clock::now() > deadline) return false;
      io.restart();
      io.run_for(10ms);
    }
    return true;
  }
  std::size_t count(StatusKind k) const {
    return static_cast<std::size_t>(std::count(statuses.begin(), statuses.end(), k));
  }
};

TransportOptions fast_options(const std::string& path) {
  TransportOptions o;
  o.path = path;
  o.reconnect_initial = 20ms;
  o.reconnect_max = 80ms;
  o.silence_timeout = 300ms;
  return o;
}

TEST(SerialTransport, DecodesFramesSplitAcrossWrites) {
  const auto link = temp_link("split");
  auto pty = sim::Pty::open(link);
  ASSERT_TRUE(pty) << pty.error().message;
  Harness h(fast_options(link));
  ASSERT_TRUE(h.run_until([&] { return h.transport->connected(); }));
  std::vector<std::uint8_t> stream;
  for (double v : {1.25, 2.5, 3.75}) {
    auto f = frame_bytes(v);
    stream.insert(stream.end(), f.begin(), f.end());
  }
  // Written 5 bytes at a time with pauses, so reads end mid-frame.
  for (std::size_t i = 0; i < stream.size(); i += 5) {
    const std::size_t n = std::min<std::size_t>(5, stream.size() - i);
    ASSERT_TRUE(pty->write_all(std::span(stream.data() + i, n), 1s));
    h.io.restart();
    h.io.run_for(3ms);
  }
  ASSERT_TRUE(h.run_until([&] { return h.values.size() == 3; }));
  EXPECT_EQ(h.values, (std::vector<double>{1.25, 2.5, 3.75}));
  EXPECT_EQ(h.transport->frame_counters().ok(), 3u);
  EXPECT_EQ(h.transport->frame_counters().rejected(), 0u);
  EXPECT_EQ(h.count(StatusKind::kConnected), 1u);
}

TEST(SerialTransport, ReconnectsToTheSameLinkAfterHangup) {
  const auto link = temp_link("reconnect");
  auto pty = sim::Pty::open(link);
  ASSERT_TRUE(pty);
  Harness h(fast_options(link));
  ASSERT_TRUE(h.run_until([&] { return h.transport->connected(); }));
  for (int round = 0; round < 3; ++round) {
    ASSERT_TRUE(pty->write_all(frame_bytes(1.0 + round), 1s));
    ASSERT_TRUE(h.run_until([&] { return h.values.size() == static_cast<std::size_t>(round + 1); }))
        << "round " << round;
    ASSERT_TRUE(pty->reopen());  // the "unplug": the reader gets EIO, the link moves
    ASSERT_TRUE(h.run_until([&] {
      return h.count(StatusKind::kConnected) == static_cast<std::size_t>(round + 2);
    })) << "round "
        << round;
  }
  EXPECT_EQ(h.values, (std::vector<double>{1.0, 2.0, 3.0}));
  EXPECT_EQ(h.count(StatusKind::kDisconnected), 3u);
  EXPECT_EQ(h.count(StatusKind::kReconnecting), 3u);
  // Each outage: disconnected (the reason), reconnecting (the backoff), connected.
  using enum StatusKind;
  EXPECT_EQ(h.statuses, (std::vector<StatusKind>{
                            kConnected, kDisconnected, kReconnecting, kConnected, kDisconnected,
                            kReconnecting, kConnected, kDisconnected, kReconnecting, kConnected}));
  EXPECT_EQ(h.transport->counters().connects, 4u);
  EXPECT_EQ(h.transport->counters().disconnects, 3u);
}

TEST(SerialTransport, WaitsForAMissingPortThenConnects) {
  const auto link = temp_link("missing");
  std::filesystem::remove(link);
  Harness h(fast_options(link));
  ASSERT_TRUE(h.run_until([&] { return h.transport->counters().open_failures >= 3; }));
  EXPECT_EQ(h.statuses,
            (std::vector<StatusKind>{StatusKind::kDisconnected, StatusKind::kReconnecting}))
      << "a run of failing opens is reported once";
  auto pty = sim::Pty::open(link);
  ASSERT_TRUE(pty);
  ASSERT_TRUE(h.run_until([&] { return h.transport->connected(); }));
  EXPECT_EQ(h.statuses.back(), StatusKind::kConnected);
  ASSERT_TRUE(pty->write_all(frame_bytes(4.5), 1s));
  ASSERT_TRUE(h.run_until([&] { return h.values.size() == 1; }));
  EXPECT_EQ(h.values[0], 4.5);
}

TEST(SerialTransport, ReportsSilenceOnceThenRecovery) {
  const auto link = temp_link("silent");
  auto pty = sim::Pty::open(link);
  ASSERT_TRUE(pty);
  Harness h(fast_options(link));
  ASSERT_TRUE(h.run_until([&] { return h.count(StatusKind::kSilent) == 1; }));
  // Garbage is not a valid frame: still silent, and not reported twice.
  const std::vector<std::uint8_t> junk{'x', 'y', 'z'};
  ASSERT_TRUE(pty->write_all(junk, 1s));
  h.io.restart();
  h.io.run_for(700ms);
  EXPECT_EQ(h.count(StatusKind::kSilent), 1u);
  EXPECT_EQ(h.statuses, (std::vector<StatusKind>{StatusKind::kConnected, StatusKind::kSilent}));
  ASSERT_TRUE(pty->write_all(frame_bytes(2.0), 1s));
  // Back from silence is connected again: there is no separate "recovered" state.
  ASSERT_TRUE(h.run_until([&] { return h.count(StatusKind::kConnected) == 2; }));
  EXPECT_EQ(h.statuses.back(), StatusKind::kConnected);
  EXPECT_EQ(h.transport->frame_counters().garbage_bytes, 3u);
}

TEST(SerialTransport, NoCallbacksAfterStop) {
  const auto link = temp_link("stop");
  auto pty = sim::Pty::open(link);
  ASSERT_TRUE(pty);
  Harness h(fast_options(link));
  ASSERT_TRUE(h.run_until([&] { return h.transport->connected(); }));
  h.transport->stop();
  const auto before = h.statuses.size();
  ASSERT_TRUE(pty->write_all(frame_bytes(2.0), 1s));
  h.io.restart();
  h.io.run_for(400ms);
  EXPECT_TRUE(h.values.empty());
  EXPECT_EQ(h.statuses.size(), before);
  EXPECT_FALSE(h.transport->connected());
}

TEST(SerialTransport, StopFromTheSinkEndsTheLoopAtOnce) {
  const auto link = temp_link("sinkstop");
  auto pty = sim::Pty::open(link);
  ASSERT_TRUE(pty);
  boost::asio::io_context io;
  std::vector<double> values;
  std::unique_ptr<SerialTransport> t;
  t = std::make_unique<SerialTransport>(
      io, fast_options(link),
      [&](const TimedReading& r, const lutron::FrameCounters&) {
        values.push_back(r.reading.value);
        t->stop();
      },
      [](const StatusEvent&) {});
  t->start();
  std::vector<std::uint8_t> three;
  for (double v : {1.0, 2.0, 3.0}) {
    auto f = frame_bytes(v);
    three.insert(three.end(), f.begin(), f.end());
  }
  ASSERT_TRUE(pty->write_all(three, 1s));  // one chunk holding three frames
  const auto start = std::chrono::steady_clock::now();
  io.run_for(kWaitLimit);  // returns as soon as no work is left
  EXPECT_LT(std::chrono::steady_clock::now() - start, 2s) << "a timer outlived stop()";
  EXPECT_EQ(values, (std::vector<double>{1.0}));
}

}  // namespace
}  // namespace windlog::serial
