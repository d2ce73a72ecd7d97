#include "drivers/lutron/counters.hpp"

#include <nlohmann/json.hpp>

namespace windlog::lutron {

std::uint64_t FrameCounters::rejected() const {
  std::uint64_t n = 0;
  for (std::size_t i = 0; i < kFrameOutcomeCount; ++i) {
    if (i != static_cast<std::size_t>(FrameOutcome::kOk)) n += by_outcome[i];
  }
  return n;
}

FrameCounters& FrameCounters::operator+=(const FrameCounters& other) {
  for (std::size_t i = 0; i < kFrameOutcomeCount; ++i) by_outcome[i] += other.by_outcome[i];
  garbage_bytes += other.garbage_bytes;
  return *this;
}

void to_json(nlohmann::json& j, const FrameCounters& c) {
  j = nlohmann::json::object();
  for (std::size_t i = 0; i < kFrameOutcomeCount; ++i) {
    j[std::string(outcome_name(static_cast<FrameOutcome>(i)))] = c.by_outcome[i];
  }
  j["garbage_bytes"] = c.garbage_bytes;
}

std::string counters_json(const FrameCounters& c) {
  nlohmann::json j = c;
  return j.dump();
}

}  // namespace windlog::lutron
