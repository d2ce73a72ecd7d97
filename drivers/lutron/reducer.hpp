#pragma once
// Readings (any rate) -> one Sample per second: the record the store keeps. Pure: the caller
// passes host receive times in (epoch ms, non-decreasing); the reducer reads no clock.
//
// Policy (docs/meter.md, "1 Hz reduction"):
//  * Speed: upper-display speed readings are grouped by second and averaged (arithmetic mean of
//    their SI values). A second with no speed reading yields no sample: gaps stay gaps.
//    The second is
//      host clock   floor(host_t_ms / 1000): the wall-clock second the readings arrived in;
//                   Sample::t_ms is the start of that second.
//      frames clock the k-th speed reading (k = 0, 1, ...) is the k-th nominal second, stamped
//                   t0 + 1000 k where t0 is the host time of the first one. A meter (or a sim at
//                   --speedup X) sending faster than 1 Hz then drives the pipeline faster;
//                   every speed reading is its own sample.
//  * Temperature: each sample carries the latest lower-display temperature known when the
//    second is completed, if it is at most max_temp_age_ms old (in the clock's own time);
//    otherwise temp_c is NaN and kTempMissing is set.
//  * Flow (CMM/CFM) readings are never speed: they are counted and flag the second
//    (kFlowIgnored); a second with only flow readings yields no sample.
//  * A second is completed when a reading of a later second arrives, by poll() once it is over
//    (host: its end + host_grace_ms has passed; frames: no reading for frames_idle_flush_ms),
//    or by flush() (end of stream).
//  * Host clock only: a reading for a second already emitted is dropped and counted (late), so
//    t_ms never repeats; if the host clock steps back by more than kClockStepBackMs the reducer
//    restarts from the new time.

#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <string_view>

#include "drivers/lutron/decoder.hpp"

namespace windlog::lutron {

namespace sample_flags {
inline constexpr std::uint32_t kReduced = 1u << 0;      // mean of more than one speed reading
inline constexpr std::uint32_t kTempMissing = 1u << 1;  // no temperature within the max age
inline constexpr std::uint32_t kFlowIgnored = 1u << 2;  // flow readings arrived in this second
inline constexpr std::uint32_t kUnitMixed = 1u << 3;    // speed unit changed within the second
}  // namespace sample_flags

// One second of wind: what the store records.
struct Sample {
  std::int64_t t_ms = 0;  // epoch ms: start of the second (host) or t0 + 1000 k (frames)
  double speed_ms = 0;    // mean speed, m/s
  double temp_c = std::numeric_limits<double>::quiet_NaN();  // degC, NaN if none
  std::string unit_code;    // raw unit code of the (last) speed reading, e.g. "08"
  std::uint32_t flags = 0;  // sample_flags bitmask
};

enum class SampleClock { kHost, kFrames };
std::string_view sample_clock_name(SampleClock c);                  // "host", "frames"
std::optional<SampleClock> parse_sample_clock(std::string_view s);  // nullopt if neither

struct ReducerOptions {
  SampleClock clock = SampleClock::kHost;
  std::int64_t max_temp_age_ms = 5000;
  std::int64_t host_grace_ms = 250;
  std::int64_t frames_idle_flush_ms = 1500;
};

struct ReducerCounters {
  std::uint64_t speed_readings = 0;
  std::uint64_t temperature_readings = 0;
  std::uint64_t flow_readings = 0;
  std::uint64_t late_dropped = 0;
  std::uint64_t samples = 0;
};

inline constexpr std::int64_t kClockStepBackMs = 2000;

class Reducer {
 public:
  explicit Reducer(ReducerOptions options = {});

  // Adds a reading received at host_t_ms. Returns the sample of a second it completed, if any.
  std::optional<Sample> add(const Reading& reading, std::int64_t host_t_ms);
  // Completes the open second if it is over at now_ms (see the policy above).
  std::optional<Sample> poll(std::int64_t now_ms);
  // Completes the open second now (end of stream, disconnect).
  std::optional<Sample> flush(std::int64_t now_ms);
  // Forgets all state (open second, temperature, the frames clock's t0); keeps counters.
  void reset();

  const ReducerCounters& counters() const { return counters_; }
  const ReducerOptions& options() const { return options_; }

 private:
  struct OpenSecond {
    std::int64_t key = 0;   // host: epoch second; frames: k
    std::int64_t t_ms = 0;  // sample time
    double sum_ms = 0;
    int n = 0;
    std::string unit_code;
    std::uint32_t flags = 0;
    std::int64_t last_host_ms = 0;
  };
  std::optional<Sample> close(std::int64_t eff_now_ms);
  std::optional<Sample> add_speed(const Reading& r, std::int64_t host_t_ms);
  std::int64_t effective_now(std::int64_t host_t_ms) const;

  ReducerOptions options_;
  ReducerCounters counters_;
  std::optional<OpenSecond> open_;
  std::optional<std::int64_t> last_emitted_key_;
  // Latest temperature and its time in the clock's own time base.
  double temp_c_ = std::numeric_limits<double>::quiet_NaN();
  std::optional<std::int64_t> temp_eff_ms_;
  // Frames clock.
  std::optional<std::int64_t> t0_ms_;
  std::int64_t next_k_ = 0;
  bool pending_flow_ = false;  // flow seen while no second was open
};

}  // namespace windlog::lutron
