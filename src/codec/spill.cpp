// Encoded motions' arrays to and from the job's scratch file. See spill.hpp.
#include "codec/spill.hpp"

#include <cstring>
#include <type_traits>

namespace mocapz::codec {
namespace {

template <typename T>
void put(std::vector<std::uint8_t>& out, const std::vector<T>& v) {
  static_assert(std::is_trivially_copyable_v<T>);
  const std::size_t at = out.size();
  out.resize(at + v.size() * sizeof(T));
  if (!v.empty()) std::memcpy(out.data() + at, v.data(), v.size() * sizeof(T));
}

template <typename T>
void take(const std::uint8_t*& in, std::size_t count, std::vector<T>& v) {
  v.resize(count);
  if (count > 0) std::memcpy(v.data(), in, count * sizeof(T));
  in += count * sizeof(T);
}

}  // namespace

void spill_arrays(EncodedMotion& motion, const std::shared_ptr<ScratchFile>& file) {
  if (motion.spilled) return;
  auto s = std::make_shared<SpilledArrays>();
  s->file = file;
  s->clusters = motion.cluster.size();
  s->anchors = motion.anchor_q.size();
  s->coefficients = motion.coefficients.size();
  s->branches = motion.run_branches.size();
  s->packed_fixup_bytes = motion.packed_fixups.size();
  std::vector<std::uint8_t> bytes;
  put(bytes, motion.cluster);
  put(bytes, motion.anchor_q);
  put(bytes, motion.coefficients);
  put(bytes, motion.run_branches);
  put(bytes, motion.packed_fixups);
  s->offset = file->append(bytes.data(), bytes.size());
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
  const std::size_t bytes = (s.clusters + s.anchors + s.coefficients) * sizeof(std::int32_t) +
                            s.branches * sizeof(EulerContinuation) + s.packed_fixup_bytes;
  std::vector<std::uint8_t> buffer(bytes);
  s.file->read(s.offset, buffer.data(), bytes);
  storage = motion;
  storage.spilled.reset();
  const std::uint8_t* in = buffer.data();
  take(in, s.clusters, storage.cluster);
  take(in, s.anchors, storage.anchor_q);
  take(in, s.coefficients, storage.coefficients);
  take(in, s.branches, storage.run_branches);
  take(in, s.packed_fixup_bytes, storage.packed_fixups);
  return storage;
}

}  // namespace mocapz::codec
