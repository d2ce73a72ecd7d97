#pragma once
// Outcome counters of a frame stream: one per FrameOutcome plus the garbage bytes skipped while
// hunting for STX. These are the first numbers to look at in the field (`windlog monitor`).

#include <array>
#include <cstdint>
#include <nlohmann/json_fwd.hpp>
#include <string>

#include "drivers/lutron/frame.hpp"

namespace windlog::lutron {

struct FrameCounters {
  std::array<std::uint64_t, kFrameOutcomeCount> by_outcome{};
  std::uint64_t garbage_bytes = 0;

  void count(FrameOutcome o) { ++by_outcome[static_cast<std::size_t>(o)]; }
  std::uint64_t get(FrameOutcome o) const { return by_outcome[static_cast<std::size_t>(o)]; }
  std::uint64_t ok() const { return get(FrameOutcome::kOk); }
  std::uint64_t rejected() const;  // every outcome but kOk
  FrameCounters& operator+=(const FrameCounters& other);
  bool operator==(const FrameCounters&) const = default;
};

// {"ok":N,"bad_length":N,"bad_framing":N,"bad_display":N,"non_digit":N,"bad_polarity":N,
//  "bad_decimals":N,"unknown_unit":N,"garbage_bytes":N}
void to_json(nlohmann::json& j, const FrameCounters& c);
std::string counters_json(const FrameCounters& c);  // the object above as compact text

}  // namespace windlog::lutron
