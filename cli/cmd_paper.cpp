#include "cli/commands.hpp"

#include <cstdio>

namespace windlog::cli {

int run_paper(const PaperOptions&) {
  std::fprintf(stderr, "windlog paper: not implemented yet\n");
  return kExitFailure;
}

}  // namespace windlog::cli
