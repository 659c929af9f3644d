// Encoded motions' arrays to and from the job's scratch file. See spill.hpp.
#include "codec/spill.hpp"

#include "mocap/bytes.hpp"

namespace mocapz::codec {
using bytes::put;

void spill_arrays(EncodedMotion& motion, const std::shared_ptr<ScratchFile>& file) {
  if (motion.spilled) return;
  auto s = std::make_shared<SpilledArrays>();
  s->file = file;
  s->clusters = motion.cluster.size();
  s->anchors = motion.anchor_q.size();
  s->coefficients = motion.coefficients.size();
  s->branches = motion.run_branches.size();
  s->packed_fixup_bytes = motion.packed_fixups.size();
  std::vector<std::uint8_t> out;
  put(out, motion.cluster);
  put(out, motion.anchor_q);
  put(out, motion.coefficients);
  put(out, motion.run_branches);
  put(out, motion.packed_fixups);
  s->offset = file->append(out.data(), out.size());
  std::vector<std::int32_t>().swap(motion.cluster);
  std::vector<std::int32_t>().swap(motion.anchor_q);
  std::vector<std::int32_t>().swap(motion.coefficients);
  std::vector<EulerContinuation>().swap(motion.run_branches);
  std::vector<std::uint8_t>().swap(motion.packed_fixups);
  motion.spilled = std::move(s);
}

const EncodedMotion& arrays_of(const EncodedMotion& motion, EncodedMotion& storage) {
  if (!motion.spilled) return motion;
  const SpilledArrays& s = *motion.spilled;
  const std::size_t size = (s.clusters + s.anchors + s.coefficients) * sizeof(std::int32_t) +
                            s.branches * sizeof(EulerContinuation) + s.packed_fixup_bytes;
  std::vector<std::uint8_t> buffer(size);
  s.file->read(s.offset, buffer.data(), size);
  storage = motion;
  storage.spilled.reset();
  const std::uint8_t* in = buffer.data();
  const std::uint8_t* end = in + size;
  bytes::take(in, end, s.clusters, storage.cluster);
  bytes::take(in, end, s.anchors, storage.anchor_q);
  bytes::take(in, end, s.coefficients, storage.coefficients);
  bytes::take(in, end, s.branches, storage.run_branches);
  bytes::take(in, end, s.packed_fixup_bytes, storage.packed_fixups);
  return storage;
}

}  // namespace mocapz::codec
