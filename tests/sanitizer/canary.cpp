// A program with one planted bug per case, built only in the sanitizer builds. Its tests pass
// only when the sanitizer reports the bug with a source line: they fail if the build loses its
// -fsanitize flags, or its line tables (-gline-tables-only is all the sanitizer presets keep).
//
//   windlog-sanitizer-canary heap-buffer-overflow | use-after-free | signed-overflow | leak
//                            | data-race
// Exits 0 after a case whose bug went unreported, 2 on an unknown case.
#include <climits>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>
#include <vector>

namespace {

volatile int shared_counter = 0;  // written by two threads without a lock: the data race

int heap_buffer_overflow() {
  std::vector<int> v(8);
  volatile std::size_t past_end = v.size();
  return v.data()[past_end];
}

int use_after_free() {
  int* p = new int[4]{};
  delete[] p;
  volatile int i = 1;
  return p[i];
}

int signed_overflow() {
  volatile int x = INT_MAX;
  volatile int one = 1;
  return x + one > 0 ? 0 : 1;
}

int leak() {
  void* p = std::malloc(128);
  std::printf("allocated %p and forgot it\n", p);
  return 0;
}

// Many unsynchronised writes, not one each: TSan keeps a bounded history per location, and a
// single pair of accesses went unreported about once in a hundred runs.
int data_race() {
  constexpr int kWrites = 10000;
  std::thread t([] {
    for (int i = 0; i < kWrites; ++i) shared_counter = shared_counter + 1;
  });
  for (int i = 0; i < kWrites; ++i) shared_counter = shared_counter + 1;
  t.join();
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string which = argc > 1 ? argv[1] : "";
  if (which == "heap-buffer-overflow") return heap_buffer_overflow();
  if (which == "use-after-free") return use_after_free();
  if (which == "signed-overflow") return signed_overflow();
  if (which == "leak") return leak();
  if (which == "data-race") return data_race();
  std::fprintf(stderr, "windlog-sanitizer-canary: unknown case '%s'\n", which.c_str());
  return 2;
}
