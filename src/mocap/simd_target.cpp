#include "mocap/simd_target.hpp"

#include <atomic>

#include "mocap/cpu_features.hpp"

namespace mocapz {

SimdTarget best_simd_target() {
#if defined(__x86_64__) || defined(__i386__)
  const CpuFeatures& cpu = cpu_features();
  return cpu.avx512vnni ? SimdTarget::Avx512 : cpu.avx2 ? SimdTarget::Avx2 : SimdTarget::Sse2;
#else
  return SimdTarget::Scalar;
#endif
}

namespace {
std::atomic<int> forced_target{-1};
}  // namespace

SimdTarget active_simd_target() {
  const int forced = forced_target.load(std::memory_order_relaxed);
  return forced < 0 ? best_simd_target() : static_cast<SimdTarget>(forced);
}

ForcedSimdTarget::ForcedSimdTarget(SimdTarget target) { forced_target.store(static_cast<int>(target)); }
ForcedSimdTarget::~ForcedSimdTarget() { forced_target.store(-1); }

const char* simd_target_name(SimdTarget target) {
  switch (target) {
    case SimdTarget::Avx512: return "avx512";
    case SimdTarget::Avx2: return "avx2";
    case SimdTarget::Sse2: return "sse2";
    default: return "scalar";
  }
}

std::vector<SimdTarget> available_simd_targets() {
  std::vector<SimdTarget> out{SimdTarget::Scalar};
#if defined(__x86_64__) || defined(__i386__)
  out.push_back(SimdTarget::Sse2);
  if (has_avx2(best_simd_target())) out.push_back(SimdTarget::Avx2);
  if (best_simd_target() == SimdTarget::Avx512) out.push_back(SimdTarget::Avx512);
#endif
  return out;
}

}  // namespace mocapz
