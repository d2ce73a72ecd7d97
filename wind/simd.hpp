#pragma once
// The two compile-time switches of wind/'s hand-vectorised kernels, written once. Internal.
//
// WINDLOG_AVX512_INTRINSICS is 1 where the intrinsic paths, AVX-512 and AVX2, are compiled:
// x86-64 GCC (clang builds, the sanitizer presets among them, take the portable paths only).
// Each is a __attribute__((target(...))) function (nothing is built with -mavx2 or -mavx512f),
// chosen at run time, and only on a CPU that runs it (cpu_has_avx512f(), cpu_has_avx2()).
//
// WINDLOG_TARGET_CLONES marks a simple loop for GCC's target_clones (default, AVX2, AVX-512F,
// picked by the loader). Not under ASan, whose instrumentation the ifunc resolvers run before.
// A clone may only hold single IEEE operations per element, so that every clone gives the same
// bits. (The TSan build skips instrumenting every source that uses it: see
// windlog_tsan_skip_ifunc_sources in cmake/WindlogHelpers.cmake.)

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define WINDLOG_AVX512_INTRINSICS 1
#include <immintrin.h>
#else
#define WINDLOG_AVX512_INTRINSICS 0
#endif

// WINDLOG_AVX512_KERNEL(f) and WINDLOG_AVX2_KERNEL(f) are f where the intrinsic paths are
// compiled, else nullptr (f need not exist then).
#if WINDLOG_AVX512_INTRINSICS
#define WINDLOG_AVX512_KERNEL(f) (f)
#define WINDLOG_AVX2_KERNEL(f) (f)
#else
#define WINDLOG_AVX512_KERNEL(f) nullptr
#define WINDLOG_AVX2_KERNEL(f) nullptr
#endif

#if WINDLOG_AVX512_INTRINSICS && !defined(__SANITIZE_ADDRESS__)
#define WINDLOG_TARGET_CLONES __attribute__((target_clones("default", "avx2", "avx512f")))
#else
#define WINDLOG_TARGET_CLONES
#endif

namespace windlog::wind::detail {

// Whether this CPU runs AVX-512F code; false wherever the intrinsic paths are not compiled.
// Asked once per process.
inline bool cpu_has_avx512f() {
#if WINDLOG_AVX512_INTRINSICS
  static const bool has = __builtin_cpu_supports("avx512f");
  return has;
#else
  return false;
#endif
}

// Whether this CPU (and OS: the check includes the saved YMM state) runs AVX2 code; false
// wherever the intrinsic paths are not compiled. Asked once per process.
inline bool cpu_has_avx2() {
#if WINDLOG_AVX512_INTRINSICS
  static const bool has = __builtin_cpu_supports("avx2");
  return has;
#else
  return false;
#endif
}

}  // namespace windlog::wind::detail
