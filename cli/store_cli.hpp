#pragma once
// Shared plumbing of the store subcommands (cmd_sessions.cpp ... cmd_import.cpp): opening the
// database, reporting store errors, and the output conventions of docs/cli.md.

#include <nlohmann/json.hpp>

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "protocol/server_message.hpp"
#include "store/store.hpp"

namespace windlog::cli {

// Opens db read-only for a listing; on failure prints "windlog <cmd>: <error>" and returns
// nullopt.
std::optional<store::Store> open_for_reading(std::string_view cmd, const std::string& db);
// Loads a session; prints the error (e.g. "no session 7") and returns nullopt on failure.
std::optional<store::SessionRow> load_session(std::string_view cmd, store::Store& db,
                                              store::SessionId id);
// Prints "windlog <cmd>: <describe()>" to stderr and returns the exit code for it.
int report_store_error(std::string_view cmd, const store::StoreError& error);

// Prints j indented by 2 and a newline to stdout; invalid UTF-8 in strings becomes U+FFFD
// instead of throwing.
void print_json(const nlohmann::json& j);
// A JSON number, or null for NaN and infinities: the daemon's one rule, so that `windlog`'s JSON
// and the API's agree.
using protocol::finite_or_null;
// "HH:MM:SS" with hours unbounded (e.g. "8760:00:00"); negative durations clamp to 0.
std::string format_duration(std::int64_t duration_ms);
// A fixed-point number for tables, or "-" for NaN.
std::string format_fixed(double value, int decimals);

}  // namespace windlog::cli
