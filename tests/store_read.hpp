#pragma once
// Reading what a daemon under test stored: the integration tests open its database read-only
// beside the running process (SQLite WAL lets a reader in while windlogd writes).

#include <filesystem>
#include <stdexcept>

#include "store/store.hpp"

namespace windlog::tests {

// Opens db read-only; throws std::runtime_error with the store's description if it cannot.
inline store::Store open_read_only(const std::filesystem::path& db) {
  store::OpenOptions o;
  o.read_only = true;
  auto s = store::Store::open(db.string(), o);
  if (!s) throw std::runtime_error(s.error().describe());
  return std::move(*s);
}

}  // namespace windlog::tests
