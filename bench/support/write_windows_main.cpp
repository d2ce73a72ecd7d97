// write_bench_windows FILE: writes the refit benchmark's shared windows (bench/support/
// paper_windows.hpp) as JSON, for bench/baseline_refit.py and the C++ refit benchmark to read.
// Exit 0 on success, 1 on failure (message on stderr), 2 on bad usage.
#include <cstdio>
#include <string>

#include "bench/support/paper_windows.hpp"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: write_bench_windows FILE.json\n");
    return 2;
  }
  const auto windows = windlog::bench::make_paper_windows();
  if (!windows) {
    std::fprintf(stderr, "write_bench_windows: %s\n", windows.error().c_str());
    return 1;
  }
  if (auto ok = windlog::bench::write_windows(*windows, argv[1]); !ok) {
    std::fprintf(stderr, "write_bench_windows: %s\n", ok.error().c_str());
    return 1;
  }
  return 0;
}
