// The instruction sets mocapz's SIMD paths choose between, asked of the CPU once, when first
// needed (cpuid and xgetbv: three cpuid). Not GCC's __builtin_cpu_supports: its libgcc
// constructor runs twelve cpuid at every process start, and a cpuid traps to the hypervisor
// on a VM (≈ 6 µs each on the one measured, docs/PIPELINE.md "Process start").
#pragma once

#if defined(__x86_64__) || defined(__i386__)
#include <cpuid.h>

#include <cstdint>
#endif

namespace mocapz {

struct CpuFeatures {
  bool sse41 = false;
  bool avx2 = false;        // with the OS saving the YMM registers
  bool avx512 = false;      // F, VL, DQ and BW, with the OS saving the ZMM registers
  bool avx512vnni = false;  // and VNNI
  bool sha = false;         // the SHA extensions
};

inline CpuFeatures detect_cpu_features() {
  CpuFeatures f;
#if defined(__x86_64__) || defined(__i386__)
  unsigned a = 0, b = 0, c = 0, d = 0;
  const unsigned top = __get_cpuid_max(0, nullptr);
  if (top < 1) return f;
  __cpuid(1, a, b, c, d);
  f.sse41 = (c & bit_SSE4_1) != 0;
  const bool avx = (c & bit_AVX) != 0;
  std::uint64_t xcr0 = 0;  // which register states the OS saves on a context switch
  if ((c & bit_OSXSAVE) != 0) {
    unsigned lo = 0, hi = 0;
    __asm__ volatile("xgetbv" : "=a"(lo), "=d"(hi) : "c"(0));
    xcr0 = lo | std::uint64_t(hi) << 32;
  }
  const bool ymm = (xcr0 & 0x6) == 0x6, zmm = ymm && (xcr0 & 0xe0) == 0xe0;  // SSE+AVX; opmask, ZMM halves
  if (top < 7) return f;
  __cpuid_count(7, 0, a, b, c, d);
  f.avx2 = avx && ymm && (b & bit_AVX2) != 0;
  f.avx512 = f.avx2 && zmm && (b & bit_AVX512F) && (b & bit_AVX512VL) && (b & bit_AVX512DQ) && (b & bit_AVX512BW);
  f.avx512vnni = f.avx512 && (c & bit_AVX512VNNI) != 0;
  f.sha = (b & bit_SHA) != 0;
#endif
  return f;
}

inline const CpuFeatures& cpu_features() {
  static const CpuFeatures features = detect_cpu_features();
  return features;
}

}  // namespace mocapz
