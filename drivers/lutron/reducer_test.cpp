#include "drivers/lutron/reducer.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "drivers/lutron/encoder.hpp"

namespace windlog::lutron {
namespace {

Reading reading(const char* unit_name, double value) {
  const auto u = *unit_by_name(unit_name);
  const char display = u.quantity == Quantity::kTemperature ? '2' : '1';
  auto enc = encode_value(display, u, value, 2);
  return *decode(enc->frame);
}

constexpr std::int64_t kT0 = 1'700'000'000'000;  // an epoch ms on a second boundary
constexpr double kMeanTolerance = 1e-12;

struct Collector {
  std::vector<Sample> out;
  void operator()(std::optional<Sample> s) {
    if (s) out.push_back(*s);
  }
};

TEST(ReducerHost, MeanOfReadingsWithinEachSecond) {
  Reducer red;
  Collector c;
  // 4 Hz pairs: speeds 1,2,3,4 in second 0 and 5,6,7,8 in second 1; temperature 20+k.
  for (int k = 0; k < 8; ++k) {
    const std::int64_t t = kT0 + 250 * k;
    c(red.add(reading("m/s", 1.0 + k), t));
    c(red.add(reading("degC", 20.0 + k), t + 20));
  }
  c(red.flush(kT0 + 2000));
  ASSERT_EQ(c.out.size(), 2u);
  EXPECT_EQ(c.out[0].t_ms, kT0);
  EXPECT_NEAR(c.out[0].speed_ms, 2.5, kMeanTolerance);
  EXPECT_EQ(c.out[0].temp_c, 23.0);  // the latest temperature when second 0 completed
  EXPECT_EQ(c.out[0].unit_code, "08");
  EXPECT_EQ(c.out[0].flags, sample_flags::kReduced);
  EXPECT_EQ(c.out[1].t_ms, kT0 + 1000);
  EXPECT_NEAR(c.out[1].speed_ms, 6.5, kMeanTolerance);
  EXPECT_EQ(c.out[1].temp_c, 27.0);
  EXPECT_EQ(red.counters().speed_readings, 8u);
  EXPECT_EQ(red.counters().samples, 2u);
}

TEST(ReducerHost, ConvertsToSiAndPairsTemperatureAcrossTheBoundary) {
  Reducer red;
  Collector c;
  // The pair straddles the boundary: speed at .990, its temperature at 1.010.
  c(red.add(reading("km/h", 36.0), kT0 + 990));
  c(red.add(reading("degC", 15.5), kT0 + 1010));
  ASSERT_EQ(c.out.size(), 1u);
  EXPECT_NEAR(c.out[0].speed_ms, 10.0, kMeanTolerance);
  EXPECT_EQ(c.out[0].temp_c, 15.5);
  EXPECT_EQ(c.out[0].unit_code, "10");
  EXPECT_EQ(c.out[0].flags, 0u);
}

TEST(ReducerHost, TemperatureOlderThanMaxAgeIsMissing) {
  ReducerOptions opt;
  opt.max_temp_age_ms = 3000;
  Reducer red(opt);
  Collector c;
  c(red.add(reading("degC", 10.0), kT0));
  for (int s = 0; s < 6; ++s) c(red.add(reading("m/s", 2.0), kT0 + 1000 * s + 100));
  c(red.flush(kT0 + 6000));
  ASSERT_EQ(c.out.size(), 6u);
  for (int s = 0; s < 6; ++s) {
    // Second s completes at the next reading, (s+1) s + 100 ms after the temperature.
    const bool fresh = 1000 * (s + 1) + 100 <= opt.max_temp_age_ms;
    EXPECT_EQ(std::isnan(c.out[s].temp_c), !fresh) << s;
    EXPECT_EQ((c.out[s].flags & sample_flags::kTempMissing) != 0, !fresh) << s;
  }
}

TEST(ReducerHost, GapsStayGapsAndPollCompletesASecond) {
  Reducer red;
  Collector c;
  c(red.add(reading("m/s", 3.0), kT0 + 100));
  c(red.poll(kT0 + 1000 + red.options().host_grace_ms - 1));
  EXPECT_TRUE(c.out.empty());
  c(red.poll(kT0 + 1000 + red.options().host_grace_ms));
  ASSERT_EQ(c.out.size(), 1u);
  EXPECT_TRUE(c.out[0].flags & sample_flags::kTempMissing);
  // A late reading for the emitted second is dropped, so t_ms never repeats.
  c(red.add(reading("m/s", 9.0), kT0 + 900));
  EXPECT_EQ(red.counters().late_dropped, 1u);
  c(red.add(reading("m/s", 4.0), kT0 + 5100));
  c(red.flush(kT0 + 6000));
  ASSERT_EQ(c.out.size(), 2u);
  EXPECT_EQ(c.out[1].t_ms, kT0 + 5000);
  EXPECT_EQ(c.out[1].speed_ms, 4.0);
}

TEST(ReducerHost, FlowIsNeverSpeed) {
  Reducer red;
  Collector c;
  c(red.add(reading("CMM", 55.0), kT0 + 100));
  c(red.flush(kT0 + 2000));
  EXPECT_TRUE(c.out.empty());
  c(red.add(reading("m/s", 1.5), kT0 + 3100));
  c(red.add(reading("CFM", 99.0), kT0 + 3200));
  c(red.flush(kT0 + 4000));
  ASSERT_EQ(c.out.size(), 1u);
  EXPECT_EQ(c.out[0].speed_ms, 1.5);
  EXPECT_TRUE(c.out[0].flags & sample_flags::kFlowIgnored);
  EXPECT_EQ(red.counters().flow_readings, 2u);
}

TEST(ReducerHost, ClockStepBackRestarts) {
  Reducer red;
  Collector c;
  c(red.add(reading("m/s", 1.0), kT0 + 10'000));
  c(red.add(reading("m/s", 2.0), kT0 + 100));  // the clock stepped back 10 s
  c(red.flush(kT0 + 1000));
  ASSERT_EQ(c.out.size(), 2u);
  EXPECT_EQ(c.out[0].t_ms, kT0 + 10'000);
  EXPECT_EQ(c.out[1].t_ms, kT0);
  EXPECT_EQ(c.out[1].speed_ms, 2.0);
}

TEST(ReducerFrames, EachSpeedReadingIsANominalSecond) {
  ReducerOptions opt;
  opt.clock = SampleClock::kFrames;
  Reducer red(opt);
  Collector c;
  // A sim at --speedup 10: pairs every 100 ms of host time.
  for (int k = 0; k < 5; ++k) {
    c(red.add(reading("m/s", 1.0 + k), kT0 + 123 + 100 * k));
    c(red.add(reading("degC", 30.0 + k), kT0 + 123 + 100 * k + 5));
  }
  c(red.flush(kT0 + 700));
  ASSERT_EQ(c.out.size(), 5u);
  for (int k = 0; k < 5; ++k) {
    EXPECT_EQ(c.out[k].t_ms, kT0 + 123 + 1000 * k) << k;
    EXPECT_EQ(c.out[k].speed_ms, 1.0 + k) << k;
    EXPECT_EQ(c.out[k].temp_c, 30.0 + k) << "paired with its own lower display, k=" << k;
    EXPECT_EQ(c.out[k].flags, 0u) << k;
  }
}

TEST(ReducerFrames, TemperatureAgeCountsNominalSeconds) {
  ReducerOptions opt;
  opt.clock = SampleClock::kFrames;
  opt.max_temp_age_ms = 2000;
  Reducer red(opt);
  Collector c;
  c(red.add(reading("degC", 5.0), kT0));
  for (int k = 0; k < 4; ++k) c(red.add(reading("m/s", 1.0), kT0 + 10 * k));
  c(red.flush(kT0 + 50));
  ASSERT_EQ(c.out.size(), 4u);
  // The temperature sits at nominal t0; sample k completes at t0 + 1000 (k + 1).
  for (int k = 0; k < 4; ++k) {
    EXPECT_EQ(std::isnan(c.out[k].temp_c), 1000 * (k + 1) > opt.max_temp_age_ms) << k;
  }
}

TEST(ReducerFrames, PollFlushesAfterIdle) {
  ReducerOptions opt;
  opt.clock = SampleClock::kFrames;
  Reducer red(opt);
  Collector c;
  c(red.add(reading("m/s", 2.0), kT0));
  c(red.poll(kT0 + opt.frames_idle_flush_ms - 1));
  EXPECT_TRUE(c.out.empty());
  c(red.poll(kT0 + opt.frames_idle_flush_ms));
  ASSERT_EQ(c.out.size(), 1u);
  EXPECT_EQ(c.out[0].t_ms, kT0);
}

TEST(SampleClock, Parse) {
  EXPECT_EQ(parse_sample_clock("host"), SampleClock::kHost);
  EXPECT_EQ(parse_sample_clock("frames"), SampleClock::kFrames);
  EXPECT_FALSE(parse_sample_clock("wall"));
  EXPECT_EQ(sample_clock_name(SampleClock::kFrames), "frames");
}

}  // namespace
}  // namespace windlog::lutron
