// Stream 6's fix-up coding (docs/FORMAT.md "Fix-ups, stream 6"; why in docs/PIPELINE.md):
// per frame a flag, then per bone one symbol that says whether it is fixed and which of its
// dofs change from the frame before (a mask per group of three dofs), then per changing dof
// one symbol for the change's sign and size class plus the class's low bits. Every symbol
// is drawn from an adaptive distribution of at most 16 (rans.hpp SymbolCdf), about 60 a
// frame instead of the ≈ 140 binary decisions of stream 5.
#pragma once
#include <algorithm>
#include <array>
#include <cstdint>
#include <limits>
#include <span>
#include <vector>

#include "codec/model.hpp"
#include "codec/streams.hpp"
#include "rans.hpp"
#include "mocap/error.hpp"

namespace mocapz::codec {

// A prediction plus a coded difference. The writer codes differences of int32 values, so a
// sum outside int32 only comes from a corrupt stream (and would be signed overflow).
inline std::int32_t add_difference(std::int32_t prediction, std::int64_t difference) {
  const std::int64_t v = prediction + difference;
  if (v < std::numeric_limits<std::int32_t>::min() || v > std::numeric_limits<std::int32_t>::max())
    throw CorruptStreamError("corrupt motion stream: value out of range");
  return static_cast<std::int32_t>(v);
}

// The distributions of one skeleton's fix-up stream, in the order of the priors: the frame
// flag (by the previous frame's), per bone per dof group the group's symbol (by the same
// group's symbol a frame before), per channel the change's class (one context when the
// bone was not fixed a frame before, else three: that channel's previous change zero, ±1–2,
// larger).
class FixupModel {
 public:
  explicit FixupModel(const Skeleton& skeleton);
  std::size_t prior_count() const { return prior_offset_.back(); }    // stored per topology
  std::size_t symbol_count() const { return symbol_offset_.back(); }  // counted per topology
  // Every distribution from `priors` (prior_count() of them; empty: even odds): each segment
  // starts so. CorruptStreamError unless they are valid_priors.
  void start(const std::vector<std::uint16_t>& priors);
  // Every distribution back where the last start() put it, without checking the priors again
  // (the next segment of a motion). start() must have been called.
  void restart() { std::copy(started_.begin(), started_.end(), cdf_.begin()); }

  // Priors from per-symbol counts (symbol_count() of them): per distribution its cumulative
  // shares in kPriorSteps steps (a distribution never used: even odds).
  std::vector<std::uint16_t> priors_from(const std::vector<std::uint64_t>& counts) const;
  // Whether `priors` could come from priors_from (count, range, order).
  bool valid_priors(const std::vector<std::uint16_t>& priors) const;
  // The priors as an archive stores them: per distribution each one's step up from the one
  // before (the first's from 0), and back (false unless there is one per prior, none
  // negative and each distribution's adding up to at most kPriorSteps).
  std::vector<std::int16_t> stored_priors(const std::vector<std::uint16_t>& priors) const;
  bool priors_from_stored(const std::vector<std::int16_t>& stored, std::vector<std::uint16_t>& priors) const;

  SymbolCdf& frame(int previous_any) { return cdf_[previous_any]; }
  // A bone group's distributions (by its symbol a frame before), a channel's four (by context).
  SymbolCdf* groups_of(int bone, int group) { return &cdf_[group_base_[bone][group]]; }
  SymbolCdf* changes_of(int channel) { return &cdf_[change_base_ + 4 * channel]; }
  SymbolCdf& group(int bone, int group, int previous_symbol) { return groups_of(bone, group)[previous_symbol]; }
  SymbolCdf& change(int channel, int context) { return changes_of(channel)[context]; }
  // A symbol's counter: its distribution's place in cdf_ and the symbol.
  std::size_t counter(const SymbolCdf& cdf, int symbol) const { return symbol_offset_[&cdf - cdf_.data()] + symbol; }

  // Group g of a bone of `dofs` dofs: dofs 3g … 3g + 2 (fewer in the last); its symbols are
  // 1 + 2^n for the first group (0: not fixed), 2^n for the others (a mask of n dofs).
  static int group_count(int dofs) { return (dofs + 2) / 3; }
  static int group_dofs(int dofs, int g) { return std::min(3, dofs - 3 * g); }
  static int group_symbols(int dofs, int g) { return (g == 0 ? 1 : 0) + (1 << group_dofs(dofs, g)); }

 private:
  std::vector<SymbolCdf> cdf_, started_;  // now, and as start() left them
  std::vector<std::array<std::size_t, 3>> group_base_;  // per bone, per group (7 dofs: 3 groups)
  std::vector<std::size_t> prior_offset_, symbol_offset_;  // per distribution, then the total
  std::size_t change_base_ = 0;
};

// A model of `skeleton`'s structure started from `priors` (start()'s check included), kept per
// thread: the next call with the same dofs and priors (a motion after another of its
// codebook) only restarts it, instead of building it and checking the priors again (a tenth
// of a short motion's decode). Valid until this thread's next call.
FixupModel& thread_fixup_model(const Skeleton& skeleton, const std::vector<std::uint16_t>& priors);

inline int fixup_segments(int frames) { return (frames + kFixupSegmentFrames - 1) / kFixupSegmentFrames; }

// body(s, begin, end) for each fix-up segment s of a motion (streams 5–6): frames [begin, end).
template <typename Body>
void for_each_fixup_segment(int frames, Body&& body) {
  for (int s = 0; s < fixup_segments(frames); ++s) {
    const int begin = s * kFixupSegmentFrames;
    body(s, begin, std::min(frames, begin + kFixupSegmentFrames));
  }
}

// The records of frames [begin, end) of `fixups` (sorted by frame: a contiguous run of it).
inline std::span<const FixUp> fixups_in(std::span<const FixUp> fixups, int begin, int end) {
  auto first = std::lower_bound(fixups.begin(), fixups.end(), begin, [](const FixUp& f, int frame) { return f.frame < frame; });
  auto last = std::lower_bound(first, fixups.end(), end, [](const FixUp& f, int frame) { return f.frame < frame; });
  return {first, last};
}

// Frames [begin, end) coded from `model` as it is (the caller starts it); `fixups` are those
// frames' (sorted by frame, then bone).
std::vector<std::uint8_t> write_fixups(FixupModel& model, const Skeleton& skeleton, int begin, int end,
                                       std::span<const FixUp> fixups);
// The same frames read back, appended to `out`; CorruptStreamError on corrupt bytes.
void read_fixups(const std::uint8_t* data, std::size_t size, FixupModel& model, const Skeleton& skeleton, int begin,
                 int end, std::vector<FixUp>& out);
// Where apply_fixup_segment adds the fix-ups: decoded channels of frames [first_frame,
// first_frame + frame_count), `channel_count` a frame, each channel's fix-up step.
struct FixupTarget {
  double* values;
  int channel_count, first_frame, frame_count;
  const double* steps;
};
// The same frames read and added to `target` at once (apply_fixups' sums, the same bits),
// with no record kept but each bone's last: a motion's records never exist all together.
void apply_fixup_segment(const std::uint8_t* data, std::size_t size, FixupModel& model, const Skeleton& skeleton, int begin,
                         int end, const FixupTarget& target);
// A motion's fix-ups, every segment's walk in one coder from `model` as it is (the encoder's
// in-memory pack, streams.hpp pack_fixups), and read back (appended to `out`).
std::vector<std::uint8_t> pack_segments(FixupModel& model, const Skeleton& skeleton, int frames,
                                        std::span<const FixUp> fixups);
void unpack_segments(const std::uint8_t* data, std::size_t size, FixupModel& model, const Skeleton& skeleton, int frames,
                     std::vector<FixUp>& out);
// Adds to `counts` (model.symbol_count()) how often each symbol of each distribution is coded.
void count_fixups(FixupModel& model, const Skeleton& skeleton, int begin, int end, std::span<const FixUp> fixups,
                  std::vector<std::uint64_t>& counts);

}  // namespace mocapz::codec
