#include "mqtt/topic.hpp"

#include <cstdint>
#include <vector>

namespace windlog::mqtt {
namespace {

constexpr std::size_t kMaxPrefixBytes = 200;

// Well-formed UTF-8 with no C0/C1 control characters (MQTT forbids U+0000 and discourages the
// rest; brokers refuse some).
bool clean_utf8(std::string_view s) {
  std::size_t i = 0;
  while (i < s.size()) {
    const auto c = static_cast<unsigned char>(s[i]);
    if (c < 0x80) {
      if (c < 0x20 || c == 0x7f) return false;
      ++i;
      continue;
    }
    std::size_t extra = 0;
    std::uint32_t cp = 0;
    if (c >= 0xc2 && c < 0xe0) {
      extra = 1, cp = c & 0x1fu;
    } else if (c >= 0xe0 && c < 0xf0) {
      extra = 2, cp = c & 0x0fu;
    } else if (c >= 0xf0 && c < 0xf5) {
      extra = 3, cp = c & 0x07u;
    } else {
      return false;
    }
    if (i + extra >= s.size()) return false;
    for (std::size_t k = 1; k <= extra; ++k) {
      const auto cc = static_cast<unsigned char>(s[i + k]);
      if ((cc & 0xc0) != 0x80) return false;
      cp = (cp << 6) | (cc & 0x3fu);
    }
    const bool overlong = (extra == 2 && cp < 0x800) || (extra == 3 && cp < 0x10000);
    if (overlong || cp > 0x10ffff || (cp >= 0xd800 && cp <= 0xdfff) || (cp >= 0x80 && cp < 0xa0)) {
      return false;
    }
    i += extra + 1;
  }
  return true;
}

std::vector<std::string_view> levels(std::string_view s) {
  std::vector<std::string_view> out;
  std::size_t start = 0;
  while (true) {
    const auto slash = s.find('/', start);
    out.push_back(s.substr(start, slash == std::string_view::npos ? s.npos : slash - start));
    if (slash == std::string_view::npos) return out;
    start = slash + 1;
  }
}

Expected<void, std::string> check_common(std::string_view s, const char* what) {
  const std::string name(what);
  if (s.empty()) return unexpected(name + " is empty");
  if (s.size() > kMaxPrefixBytes) {
    return unexpected(name + " is longer than " + std::to_string(kMaxPrefixBytes) + " bytes");
  }
  if (s.find('\0') != std::string_view::npos) return unexpected(name + " contains NUL");
  if (!clean_utf8(s)) return unexpected(name + " is not UTF-8 text without control characters");
  if (s.front() == '/' || s.back() == '/') {
    return unexpected(name + " \"" + std::string(s) + "\" starts or ends with '/'");
  }
  for (auto level : levels(s)) {
    if (level.empty()) return unexpected(name + " \"" + std::string(s) + "\" has an empty level");
  }
  return {};
}

}  // namespace

Expected<void, std::string> check_topic_prefix(std::string_view prefix) {
  WINDLOG_TRY(check_common(prefix, "topic prefix"));
  if (prefix.find_first_of("+#") != std::string_view::npos) {
    return unexpected("topic prefix \"" + std::string(prefix) +
                      "\" contains a wildcard ('+' or '#')");
  }
  return {};
}

Expected<void, std::string> check_topic_filter(std::string_view filter) {
  WINDLOG_TRY(check_common(filter, "topic filter"));
  const auto parts = levels(filter);
  for (std::size_t i = 0; i < parts.size(); ++i) {
    const auto level = parts[i];
    const bool plus = level.find('+') != std::string_view::npos;
    const bool hash = level.find('#') != std::string_view::npos;
    if ((plus && level != "+") || (hash && level != "#") || (hash && i + 1 != parts.size())) {
      return unexpected("topic filter \"" + std::string(filter) +
                        "\": '+' must be a whole level and '#' the whole last level");
    }
  }
  return {};
}

bool topic_matches(std::string_view filter, std::string_view topic) {
  const auto f = levels(filter);
  const auto t = levels(topic);
  for (std::size_t i = 0; i < f.size(); ++i) {
    if (f[i] == "#") return true;
    if (i >= t.size()) return false;
    if (f[i] != "+" && f[i] != t[i]) return false;
  }
  return f.size() == t.size();
}

std::string discovery_id(std::string_view text) {
  std::string out;
  for (char c : text) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '_' || c == '-';
    out.push_back(ok ? c : '_');
  }
  return out.empty() ? "_" : out;
}

}  // namespace windlog::mqtt
