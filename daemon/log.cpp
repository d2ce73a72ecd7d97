#include "daemon/log.hpp"

#include <unistd.h>

#include <atomic>
#include <string>

namespace windlog::daemon::log {
namespace {
std::atomic<Level> g_level{Level::kInfo};
}

bool parse_level(std::string_view name, Level& out) {
  struct Named {
    std::string_view name;
    Level level;
  };
  static constexpr Named kLevels[] = {{"error", Level::kError},
                                      {"warning", Level::kWarning},
                                      {"notice", Level::kNotice},
                                      {"info", Level::kInfo},
                                      {"debug", Level::kDebug}};
  for (const auto& l : kLevels) {
    if (l.name == name) {
      out = l.level;
      return true;
    }
  }
  return false;
}

void set_level(Level level) {
  g_level.store(level);
}
Level level() {
  return g_level.load();
}

void write(Level lvl, std::string_view subsystem, std::string_view message) {
  if (lvl > level()) return;
  std::string line = fmt::format("<{}>{}: {}\n", static_cast<int>(lvl), subsystem, message);
  // One write(2) per line keeps lines from the loop and the worker whole; a failed write to
  // stderr has nowhere better to go.
  const char* p = line.data();
  std::size_t left = line.size();
  while (left > 0) {
    const ssize_t n = ::write(STDERR_FILENO, p, left);
    if (n <= 0) return;
    p += n;
    left -= static_cast<std::size_t>(n);
  }
}

}  // namespace windlog::daemon::log
