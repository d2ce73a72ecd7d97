#pragma once
// Test-only helpers shared by the boxfile tests (*_test.cpp): a scratch directory, a file's
// bytes, boxes of random values, and the file size limit of the death tests.

#include <sys/resource.h>
#include <unistd.h>

#include <csignal>
#include <cstddef>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <iterator>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <string_view>

#include "wind/box.hpp"

namespace windlog::boxfile::testing {

// A fresh directory under the system's temporary directory,
// windlog-boxfile-<prefix>-<pid>-<n>, removed with everything in it at scope end.
class ScratchDir {
 public:
  explicit ScratchDir(std::string_view prefix) {
    static int n = 0;
    path_ = std::filesystem::temp_directory_path() /
            ("windlog-boxfile-" + std::string(prefix) + "-" + std::to_string(::getpid()) + "-" +
             std::to_string(n++));
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~ScratchDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;

  const std::filesystem::path& path() const { return path_; }
  std::string file(const std::string& name) const { return (path_ / name).string(); }
  // How many entries the directory holds (not recursive).
  std::size_t count() const {
    return static_cast<std::size_t>(std::distance(std::filesystem::directory_iterator(path_),
                                                  std::filesystem::directory_iterator()));
  }
  // The names in the directory, or in its subdirectory `sub`.
  std::set<std::string> entries(const std::string& sub = "") const {
    std::set<std::string> out;
    for (const auto& e : std::filesystem::directory_iterator(path_ / sub))
      out.insert(e.path().filename().string());
    return out;
  }

 private:
  std::filesystem::path path_;
};

// The whole file; empty if it cannot be read.
inline std::string read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

inline void write_bytes(const std::string& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary) << bytes;
}

// Every value of `box` a normal deviate of mean 0 from std::mt19937(seed): component c with
// standard deviation sigma[c] (1 where sigma has no entry), drawn by component, then axis-2
// index, axis-1 index and step, the last fastest. A fresh distribution per component.
inline void fill_normal(wind::Box& box, unsigned seed, std::initializer_list<float> sigma = {}) {
  std::mt19937 rng(seed);
  for (int c = 0; c < box.components; ++c) {
    const auto k = static_cast<std::size_t>(c);
    std::normal_distribution<float> normal(0.0f, k < sigma.size() ? sigma.begin()[k] : 1.0f);
    for (std::size_t i2 = 0; i2 < box.n2; ++i2)
      for (std::size_t i1 = 0; i1 < box.n1; ++i1)
        for (std::size_t t = 0; t < box.nt; ++t) box.series(c, i1, i2)[t] = normal(rng);
  }
}

// For the child of a death test: files may grow to `bytes` at most, and a write past that fails
// with EFBIG ("File too large") instead of killing the process with SIGXFSZ.
inline void limit_file_size(rlim_t bytes) {
  std::signal(SIGXFSZ, SIG_IGN);
  const rlimit limit{bytes, bytes};
  ::setrlimit(RLIMIT_FSIZE, &limit);
}

}  // namespace windlog::boxfile::testing
