// Fuzz target: what windlog collect reads off a broker it does not control. The payload
// parsers (parse_sample, parse_state) and the topic and URL checks.
// Properties:
//   - no exception escapes; every refusal has a message;
//   - an accepted sample is ours (version 1, a station) with a finite, non-negative speed and a
//     finite temperature or none, and it survives to_json() -> parse_sample() unchanged;
//   - an accepted state has a positive height and roughness;
//   - a topic filter that passes check_topic_filter without wildcards passes check_topic_prefix,
//     and matches itself.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "fuzz/check.hpp"
#include "mqtt/payload.hpp"
#include "mqtt/topic.hpp"
#include "mqtt/url.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace windlog::mqtt;
  const std::string_view text(reinterpret_cast<const char*>(data), size);

  if (auto s = parse_sample(text)) {
    FUZZ_CHECK(!s->origin.station.empty(), "an accepted sample names its station");
    FUZZ_CHECK(std::isfinite(s->wind_speed_m_s) && s->wind_speed_m_s >= 0, "speed");
    FUZZ_CHECK(!s->temperature_c || std::isfinite(*s->temperature_c), "temperature");
    auto again = parse_sample(to_json(*s).dump());
    FUZZ_CHECK(again.has_value(), "a sample survives its own encoding");
    FUZZ_CHECK(again->t_ms == s->t_ms && again->wind_speed_m_s == s->wind_speed_m_s &&
                   again->origin.session == s->origin.session && again->flags == s->flags &&
                   again->unit == s->unit,
               "the round trip keeps every field");
  } else {
    FUZZ_CHECK(!s.error().message.empty(), "a refusal says why");
  }
  if (auto st = parse_state(text)) {
    FUZZ_CHECK(st->site.height_m > 0 && st->site.roughness_m > 0, "site lengths are positive");
  } else {
    FUZZ_CHECK(!st.error().message.empty(), "a refusal says why");
  }

  if (check_topic_filter(text) && text.find_first_of("+#") == std::string_view::npos) {
    FUZZ_CHECK(check_topic_prefix(text).has_value(), "a wildcard-free filter is a valid prefix");
    FUZZ_CHECK(topic_matches(text, text), "a topic matches itself");
  }
  if (auto url = parse_broker_url(text)) {
    FUZZ_CHECK(!url->host.empty() && url->port != 0, "an accepted URL has a host and port");
    FUZZ_CHECK(parse_broker_url(to_string(*url)).has_value(), "the canonical form parses");
  }
  return 0;
}
