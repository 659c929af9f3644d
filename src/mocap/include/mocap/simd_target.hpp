// The SIMD code mocapz's vector paths run on (the decoder's basis product and lane solve, the
// fix-up reader, the writers' numbers): the best the CPU has, chosen once at run time, or one
// forced by a test. Every target gives the same bits (docs/PIPELINE.md "The lane decoder").
#pragma once
#include <vector>

namespace mocapz {

// Avx512: AVX-512 F, VL, DQ, BW and VNNI — the product's multiply-adds fused (vpdpwssd), the
// lane solve with 32 registers; the same 4-lane vectors as Avx2.
enum class SimdTarget { Scalar, Sse2, Avx2, Avx512 };
// Whether `target` runs the AVX2 code paths (Avx512 runs them where it has none of its own).
inline bool has_avx2(SimdTarget target) { return target == SimdTarget::Avx2 || target == SimdTarget::Avx512; }
SimdTarget best_simd_target();
// The target the vector paths run on: best_simd_target() unless a ForcedSimdTarget is alive.
SimdTarget active_simd_target();
// For tests and benches: every vector path in the process runs on `target` while this lives.
class ForcedSimdTarget {
 public:
  explicit ForcedSimdTarget(SimdTarget target);
  ~ForcedSimdTarget();
  ForcedSimdTarget(const ForcedSimdTarget&) = delete;
  ForcedSimdTarget& operator=(const ForcedSimdTarget&) = delete;
};
const char* simd_target_name(SimdTarget target);
// Targets this machine can run, Scalar first.
std::vector<SimdTarget> available_simd_targets();

}  // namespace mocapz
