#pragma once
// URL pieces the server needs: split a request target into path and query, percent-decode, and
// compare tokens in constant time. Pure.

#include <map>
#include <optional>
#include <string>
#include <string_view>

namespace windlog::daemon::server {

struct Target {
  std::string path;                          // still percent-encoded
  std::map<std::string, std::string> query;  // decoded; a repeated key keeps the last value
};

// "/a/b?x=1&y=%20" -> {"/a/b", {x: "1", y: " "}}. A malformed escape in the query drops that pair.
Target split_target(std::string_view target);

// Percent-decoding ('+' is not a space in paths). nullopt for a bad escape or a decoded NUL.
std::optional<std::string> percent_decode(std::string_view text);

// Equal contents, in time independent of where they differ (length still leaks).
bool tokens_equal(std::string_view a, std::string_view b);

}  // namespace windlog::daemon::server
