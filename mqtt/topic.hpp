#pragma once
// MQTT topic names and filters (MQTT 3.1.1 section 4.7): what windlogd publishes under and
// what windlog collect subscribes to.

#include <string>
#include <string_view>

#include "common/expected.hpp"

namespace windlog::mqtt {

// A prefix that topics are published under (mqtt.topic_prefix, mqtt.discovery_prefix): not
// empty, at most 200 bytes, valid UTF-8 without control characters, no '+', '#' or NUL (those
// are filter wildcards, never part of a name), no leading or trailing '/' and no empty level.
// The error names the problem.
Expected<void, std::string> check_topic_prefix(std::string_view prefix);

// A subscription filter (collect --topics): '+' only as a whole level, '#' only as the whole
// last level, otherwise as for a prefix (a filter may start with '+').
Expected<void, std::string> check_topic_filter(std::string_view filter);

// Whether topic matches filter, by MQTT's rules ('+' one level, '#' the rest, including none).
bool topic_matches(std::string_view filter, std::string_view topic);

// text reduced to [a-zA-Z0-9_-], as Home Assistant requires of the node and object ids of a
// discovery topic: other bytes become '_'. Empty text gives "_".
std::string discovery_id(std::string_view text);

}  // namespace windlog::mqtt
