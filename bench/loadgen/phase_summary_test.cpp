#include "bench/loadgen/phase_summary.hpp"

#include <gtest/gtest.h>

namespace windlog::loadgen {
namespace {

constexpr double kMeasure_s = 2.0;

ClientResult client(std::uint64_t frames, std::vector<std::int32_t> latency_us, bool slow = false) {
  ClientResult r;
  r.slow = slow;
  r.subscribed = true;
  r.frames = frames;
  r.latency_us = std::move(latency_us);
  return r;
}

TEST(Percentile, NearestRank) {
  std::vector<std::int32_t> v{50, 10, 40, 20, 30, 60, 70, 80, 90, 100};
  EXPECT_EQ(percentile(v, 50), 50);
  EXPECT_EQ(percentile(v, 99), 100);
  EXPECT_EQ(percentile(v, 10), 10);
  std::vector<std::int32_t> empty;
  EXPECT_EQ(percentile(empty, 99), 0);
}

TEST(Summary, RatesAndLatencyOverNormalClientsOnly) {
  std::vector<ClientResult> r;
  r.push_back(client(120, {1000, 2000, 3000}));
  r.push_back(client(100, {4000}));
  r.push_back(client(10, {900'000}, /*slow=*/true));
  r.back().seq_gap_frames_total = 7;
  r.back().dropped_reported_total = 5;
  r[1].seq_gap_frames = 3;
  const auto s = summarize(r, kMeasure_s);
  EXPECT_EQ(s.clients, 3);
  EXPECT_EQ(s.subscribed, 3);
  EXPECT_DOUBLE_EQ(s.fps_total, 110.0);
  EXPECT_DOUBLE_EQ(s.fps_client_min, 50.0);
  EXPECT_DOUBLE_EQ(s.latency_p50_ms, 2.0);  // of {1, 2, 3, 4} ms: the slow client is excluded
  EXPECT_DOUBLE_EQ(s.latency_max_ms, 4.0);
  EXPECT_EQ(s.seq_gap_frames, 3u);
  EXPECT_EQ(s.slow_seq_gap_frames, 7u);
  EXPECT_EQ(s.slow_dropped_reported, 5u);
}

TEST(Summary, CountsClientsThatNeverSubscribed) {
  std::vector<ClientResult> r{client(0, {})};
  r[0].subscribed = false;
  const auto s = summarize(r, kMeasure_s);
  EXPECT_EQ(s.subscribed, 0);
  EXPECT_EQ(s.with_errors, 1);
  EXPECT_EQ(s.first_error, "never subscribed");
}

}  // namespace
}  // namespace windlog::loadgen
