#pragma once
// The windlog subcommands, one run_* function each, implemented in cmd_<name>.cpp. main.cpp (the
// only file that includes CLI11) fills these plain option structs and calls them. Each returns
// the process exit code: 0 ok, 1 runtime failure (message on stderr), 2 bad usage or input.

#include <cstdint>
#include <optional>
#include <string>

namespace windlog::cli {

inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;
inline constexpr int kExitUsage = 2;

// ---- section: science (issue #2) -------------------------------------------------------------
struct PaperOptions {
  bool json = false;
};
int run_paper(const PaperOptions& opt);

// ---- end of sections -------------------------------------------------------------------------

}  // namespace windlog::cli
