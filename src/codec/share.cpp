// An encode shared by several processes. See share.hpp.
#include "codec/share.hpp"

#include <algorithm>
#include <cstring>

#include "codec/spill.hpp"
#include "mocap/bytes.hpp"

namespace mocapz::codec {

EncodeShare::EncodeShare(int process, int processes) : process_(process), processes_(processes) {
  MOCAPZ_EXPECTS(processes >= 1 && process >= 0 && process < processes, "a process among 1 or more");
}

void EncodeShare::split(const std::vector<int>& frame_counts, const std::vector<int>& topology) {
  MOCAPZ_EXPECTS(frame_counts.size() == topology.size(), "a topology per motion");
  owner_.assign(frame_counts.size(), 0);
  const int topologies = topology.empty() ? 0 : *std::max_element(topology.begin(), topology.end()) + 1;
  for (int t = 0; t < topologies; ++t) {
    std::vector<std::size_t> members;
    std::vector<int> frames;
    for (std::size_t i = 0; i < topology.size(); ++i)
      if (topology[i] == t) {
        members.push_back(i);
        frames.push_back(frame_counts[i]);
      }
    const std::vector<int> owner = split_by_weight(frames, processes_);
    for (std::size_t m = 0; m < members.size(); ++m) owner_[members[m]] = owner[m];
  }
}

void EncodeShare::sum_counts(std::vector<FixupSymbolCounts>& counts) {
  std::vector<std::uint64_t> length(counts.size());
  for (std::size_t t = 0; t < counts.size(); ++t) length[t] = counts[t].counts.size();
  max(length);
  std::vector<std::uint64_t> all;
  for (std::size_t t = 0; t < counts.size(); ++t) {
    std::vector<std::uint64_t>& c = counts[t].counts;
    MOCAPZ_EXPECTS(c.empty() || c.size() == length[t], "one distribution's counts, one length");
    c.resize(length[t], 0);
    all.insert(all.end(), c.begin(), c.end());
  }
  sum(all);
  std::size_t at = 0;
  for (FixupSymbolCounts& c : counts) {
    std::copy(all.begin() + static_cast<std::ptrdiff_t>(at), all.begin() + static_cast<std::ptrdiff_t>(at + c.counts.size()),
              c.counts.begin());
    at += c.counts.size();
  }
}

WorkShare EncodeShare::work() {
  WorkShare w;
  w.part = process_;
  w.parts = processes_;
  w.max = [this](std::vector<std::uint64_t>& v) { max(v); };
  w.sum = [this](std::vector<std::int64_t>& v) {  // two's complement: the unsigned sums are the same bits
    std::vector<std::uint64_t> u(v.size());
    if (!v.empty()) std::memcpy(u.data(), v.data(), v.size() * sizeof(std::int64_t));
    sum(u);
    if (!v.empty()) std::memcpy(v.data(), u.data(), v.size() * sizeof(std::int64_t));
  };
  w.gather_to_all = [this](std::vector<std::uint8_t>&& mine) { return gather_to_all(std::move(mine)); };
  return w;
}

std::vector<std::vector<std::uint8_t>> EncodeShare::gather_to_all(std::vector<std::uint8_t>&& mine) {
  std::vector<std::vector<std::uint8_t>> all(processes_);
  all[process_] = std::move(mine);
  for (int p = 0; p < processes_; ++p) broadcast(all[p], p);
  return all;
}

void pack_clip_block(const ClipBlock& block, const ScratchFile* scratch, std::vector<std::uint8_t>& out) {
  bytes::put_sized(out, block.constants.fixed);
  bytes::put_sized(out, block.constants.value);
  bytes::put_sized(out, block.anchor_q);
  if (block.stored_at == ClipBlock::kNotStored) {
    bytes::put_sized(out, block.rows);
    return;
  }
  MOCAPZ_EXPECTS(scratch != nullptr, "the scratch file a clip block was stored in");
  std::vector<float> rows(block.stored_floats);
  scratch->read(block.stored_at, rows.data(), rows.size() * sizeof(float));
  bytes::put_sized(out, rows);
}

ClipBlock unpack_clip_block(const std::uint8_t*& in, const std::uint8_t* end) {
  ClipBlock block;
  bytes::take_sized(in, end, block.constants.fixed);
  bytes::take_sized(in, end, block.constants.value);
  bytes::take_sized(in, end, block.anchor_q);
  bytes::take_sized(in, end, block.rows);
  return block;
}

std::vector<int> split_by_weight(const std::vector<int>& weights, int processes) {
  long long total = 0;
  for (int w : weights) total += w;
  std::vector<int> owner(weights.size(), 0);
  if (total == 0) return owner;
  long long before = 0;
  for (std::size_t i = 0; i < weights.size(); ++i) {
    // Twice the weight before the item's middle, against twice the total: integers only.
    const long long middle2 = 2 * before + weights[i];
    owner[i] = static_cast<int>(std::min<long long>(processes - 1, middle2 * processes / (2 * total)));
    before += weights[i];
  }
  return owner;
}

void pack_encoded(std::size_t motion, const EncodedMotion& encoded, const EncodeReport& report,
                  std::vector<std::uint8_t>& out) {
  EncodedMotion storage;
  const EncodedMotion& e = arrays_of(encoded, storage);
  MOCAPZ_EXPECTS(e.fixups_packed() && e.fixups.empty() && report.motion_error.size() == 1,
                 "a motion through the fix-up stage (its fix-ups packed, its error measured)");
  bytes::put_value(out, static_cast<std::uint64_t>(motion));
  bytes::put_value(out, e.frame_count);
  bytes::put_sized(out, e.cluster);
  bytes::put_sized(out, e.anchor_q);
  bytes::put_sized(out, e.coefficients);
  bytes::put_sized(out, e.run_branches);
  bytes::put_sized(out, e.packed_fixups);
  bytes::put_value(out, static_cast<std::uint64_t>(e.packed_fixup_count));
  bytes::put_value(out, e.fixup_refinement);
  bytes::put_value(out, e.stream_version);
  bytes::put_value(out, report.motion_error[0]);
  report.total_error.append_to(out);
  bytes::put_value(out, report.frames_over_tolerance);
  bytes::put_value(out, report.fixup_count);
}

std::size_t unpack_encoded(const std::uint8_t*& in, const std::uint8_t* end, EncodedDatabase& db,
                           std::vector<EncodeReport>& reports) {
  const auto i = static_cast<std::size_t>(bytes::take_value<std::uint64_t>(in, end));
  MOCAPZ_EXPECTS(i < db.motions.size() && i < reports.size(), "a motion of this database");
  EncodedMotion& e = db.motions[i];
  MOCAPZ_EXPECTS(bytes::take_value<int>(in, end) == e.frame_count, "the motion's own frames");
  e.spilled.reset();
  bytes::take_sized(in, end, e.cluster);
  bytes::take_sized(in, end, e.anchor_q);
  bytes::take_sized(in, end, e.coefficients);
  bytes::take_sized(in, end, e.run_branches);
  bytes::take_sized(in, end, e.packed_fixups);
  e.fixups.clear();
  e.packed_fixup_count = static_cast<std::size_t>(bytes::take_value<std::uint64_t>(in, end));
  e.fixup_refinement = bytes::take_value<int>(in, end);
  e.stream_version = bytes::take_value<int>(in, end);
  EncodeReport& r = reports[i];
  r.motion_error.assign(1, bytes::take_value<ErrorStats>(in, end));
  r.total_error = ErrorAccumulator::read_from(in, end);
  r.frames_over_tolerance = bytes::take_value<long long>(in, end);
  r.fixup_count = bytes::take_value<long long>(in, end);
  return i;
}

void gather_encoded(EncodeShare& share, EncodedDatabase& db, std::vector<EncodeReport>& reports,
                    const std::shared_ptr<ScratchFile>& scratch) {
  std::vector<std::uint8_t> mine;
  std::size_t own = 0;
  for (std::size_t i = 0; i < db.motions.size(); ++i) {
    if (!share.owns(i)) continue;
    ++own;
    if (!share.writes()) pack_encoded(i, db.motions[i], reports[i], mine);
  }
  const std::vector<std::vector<std::uint8_t>> all = share.gather_to_writer(std::move(mine));
  if (!share.writes()) return;
  std::vector<bool> seen(db.motions.size());
  for (std::size_t i = 0; i < db.motions.size(); ++i) seen[i] = share.owns(i);
  std::size_t received = 0;
  for (const std::vector<std::uint8_t>& from : all) {
    const std::uint8_t* in = from.data();
    const std::uint8_t* end = in + from.size();
    while (in < end) {
      const std::size_t i = unpack_encoded(in, end, db, reports);
      MOCAPZ_EXPECTS(!seen[i], "each motion from one process");
      seen[i] = true;
      ++received;
      if (scratch) spill_arrays(db.motions[i], scratch);
    }
  }
  MOCAPZ_EXPECTS(own + received == db.motions.size(), "every motion encoded by some process");
}

}  // namespace mocapz::codec
