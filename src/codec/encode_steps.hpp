// Steps of the encoder (encoder.cpp, clip_stage.cpp) that the choice of components by bytes
// (component_choice.cpp) runs again on a sample, and helpers they share: private to src/codec/.
#pragma once
#include <chrono>
#include <cmath>
#include <cstdint>
#include <functional>

#include "codec/encoder.hpp"

namespace mocapz::codec {

inline double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}
// A value in whole steps (anchors, means, coefficients).
inline std::int32_t quantize(double value, double step) { return static_cast<std::int32_t>(std::lround(value / step)); }

// Stage 4a: one motion's coefficients (its clip rows, their clusters) against the codebook.
void project_clips(const Codebook& codebook, const float* rows, const int* assignment, EncodedMotion& encoded);
// Stream 4's coding choice per component (predicted or not), over every motion of `db`.
// In a shared encode (share.hpp) each process counts the motions `owned` says are its own
// (their coefficients exist only there) and the counts are summed over the processes.
void choose_predictions(EncodedDatabase& db, EncodeShare* share = nullptr,
                        const std::function<bool(std::size_t motion)>& owned = {});
// Motion i's values: its own, or read again through `reload` when the job dropped them after
// building its clips (then kept in `storage`).
const Motion& values_of(const std::vector<NamedMotion>& motions, std::size_t i, const MotionReloader& reload,
                        Motion& storage);
// Hands the heap's free pages back to the system (glibc keeps them otherwise): after a stage
// whose big blocks are gone, so they do not stay in the job's peak.
void release_free_memory();
// Stage 4b: decode, fix-ups until every joint is within the tolerance, the error achieved.
void correct_motion(const Motion& motion, const Codebook& codebook, const CodecSettings& settings,
                    EncodedMotion& encoded, EncodeReport& report);

}  // namespace mocapz::codec
