// Shared plumbing of the store subcommands (contracts in store_cli.hpp).
#include <fmt/format.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "cli/commands.hpp"
#include "cli/store_cli.hpp"

namespace windlog::cli {

std::string default_db_path() {
  const char* env = std::getenv("WINDLOG_DB");
  return env != nullptr && *env != '\0' ? std::string(env) : std::string(kDefaultDbPath);
}

int report_store_error(std::string_view cmd, const store::StoreError& error) {
  std::fprintf(stderr, "windlog %.*s: %s\n", static_cast<int>(cmd.size()), cmd.data(),
               error.describe().c_str());
  return kExitFailure;
}

std::optional<store::Store> open_for_reading(std::string_view cmd, const std::string& db) {
  store::OpenOptions options;
  options.read_only = true;
  auto opened = store::Store::open(db, options);
  if (!opened) {
    report_store_error(cmd, opened.error());
    return std::nullopt;
  }
  return std::move(opened).value();
}

std::optional<store::SessionRow> load_session(std::string_view cmd, store::Store& db,
                                              store::SessionId id) {
  auto session = db.get_session(id);
  if (!session) {
    report_store_error(cmd, session.error());
    return std::nullopt;
  }
  return std::move(session).value();
}

void print_json(const nlohmann::json& j) {
  const std::string text = j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace);
  std::printf("%s\n", text.c_str());
}

std::string format_duration(std::int64_t duration_ms) {
  const std::int64_t s = duration_ms > 0 ? duration_ms / 1000 : 0;
  return fmt::format("{:02}:{:02}:{:02}", s / 3600, s / 60 % 60, s % 60);
}

std::string format_fixed(double value, int decimals) {
  return std::isfinite(value) ? fmt::format("{:.{}f}", value, decimals) : std::string("-");
}

}  // namespace windlog::cli
