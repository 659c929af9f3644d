// A memory bound's last step (docs/PIPELINE.md "A memory bound"): once a motion is encoded, the
// arrays that grow with its clips (cluster ids, anchors, coefficients, Euler branches, packed
// fix-ups) go to the job's scratch file until the archive is written, so the encoded
// database in memory is a few hundred bytes a motion, not tens of bytes a frame.
#pragma once
#include <memory>

#include "codec/clip_rows.hpp"
#include "codec/model.hpp"

namespace mocapz::codec {

struct SpilledArrays {
  std::shared_ptr<const ScratchFile> file;
  std::uint64_t offset = 0;
  std::size_t clusters = 0, anchors = 0, coefficients = 0, branches = 0, packed_fixup_bytes = 0;
};

// Moves `motion`'s arrays to `file` (motion.spilled says where); nothing to do if they are there already.
void spill_arrays(EncodedMotion& motion, const std::shared_ptr<ScratchFile>& file);

// `motion` with its arrays: itself, or (spilled) a copy in `storage` with them read back.
const EncodedMotion& arrays_of(const EncodedMotion& motion, EncodedMotion& storage);

}  // namespace mocapz::codec
