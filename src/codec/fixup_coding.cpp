#include "fixup_coding.hpp"

#include <bit>
#include <cstdlib>
#include <cstring>
#include <optional>

#include "codec/basis_product.hpp"  // active_simd_target

namespace mocapz::codec {

FixupModel::FixupModel(const Skeleton& skeleton) {
  auto add = [this](int symbols) {  // its bounds are set by start()
    cdf_.emplace_back();
    cdf_.back().size = symbols;
  };
  add(2);
  add(2);
  group_base_.assign(skeleton.bones.size(), {0, 0, 0});
  for (std::size_t k = 0; k < skeleton.bones.size(); ++k) {
    const int dofs = static_cast<int>(skeleton.bones[k].dofs.size());
    for (int g = 0; g < group_count(dofs); ++g) {
      group_base_[k][g] = cdf_.size();
      for (int previous = 0; previous < group_symbols(dofs, g); ++previous) add(group_symbols(dofs, g));
    }
  }
  change_base_ = cdf_.size();
  for (int c = 0; c < skeleton.channel_count(); ++c)
    for (int context = 0; context < 4; ++context) add(SymbolCdf::kMaxSymbols);
  prior_offset_ = symbol_offset_ = {0};
  for (const SymbolCdf& cdf : cdf_) {
    prior_offset_.push_back(prior_offset_.back() + cdf.size - 1);
    symbol_offset_.push_back(symbol_offset_.back() + cdf.size);
  }
}

void FixupModel::start(const std::vector<std::uint16_t>& priors) {
  if (!priors.empty() && !valid_priors(priors)) throw CorruptStreamError("corrupt codebook: fix-up priors of another skeleton");
  for (std::size_t i = 0; i < cdf_.size(); ++i) {
    if (priors.empty()) {
      cdf_[i].reset(cdf_[i].size);
    } else {
      cdf_[i].reset_valid(cdf_[i].size, priors.data() + prior_offset_[i]);
    }
  }
  started_ = cdf_;
}

FixupModel& thread_fixup_model(const Skeleton& skeleton, const std::vector<std::uint16_t>& priors) {
  struct Kept {
    std::vector<std::uint8_t> dofs;  // per bone
    std::vector<std::uint16_t> priors;
    std::optional<FixupModel> model;
  };
  thread_local Kept kept;
  bool same = kept.model && kept.priors == priors && kept.dofs.size() == skeleton.bones.size();
  for (std::size_t k = 0; same && k < skeleton.bones.size(); ++k) same = kept.dofs[k] == skeleton.bones[k].dofs.size();
  if (same) {
    kept.model->restart();
    return *kept.model;
  }
  FixupModel model(skeleton);
  model.start(priors);  // throws before anything is kept
  kept.model = std::move(model);
  kept.priors = priors;
  kept.dofs.clear();
  for (const Bone& b : skeleton.bones) kept.dofs.push_back(static_cast<std::uint8_t>(b.dofs.size()));
  return *kept.model;
}

namespace {
// Prior j (1 … n − 1) of even odds over n symbols.
std::uint16_t even_prior(int j, int n) {
  return static_cast<std::uint16_t>((std::uint64_t(SymbolCdf::kPriorSteps) * j * 2 + n) / (2 * n));
}
}  // namespace

std::vector<std::uint16_t> FixupModel::priors_from(const std::vector<std::uint64_t>& counts) const {
  MOCAPZ_EXPECTS(counts.size() == symbol_count(), "a count per symbol of every distribution");
  std::vector<std::uint16_t> priors;
  priors.reserve(prior_count());
  for (std::size_t i = 0; i < cdf_.size(); ++i) {
    const int n = cdf_[i].size;
    const std::uint64_t* c = counts.data() + symbol_offset_[i];
    std::uint64_t total = 0;
    for (int s = 0; s < n; ++s) total += c[s];
    std::uint64_t below = 0;
    for (int j = 1; j < n; ++j) {
      below += c[j - 1];
      const std::uint64_t steps = total == 0 ? even_prior(j, n)
                                                             : (std::uint64_t(SymbolCdf::kPriorSteps) * below * 2 + total) / (2 * total);
      priors.push_back(static_cast<std::uint16_t>(steps));
    }
  }
  return priors;
}

bool FixupModel::valid_priors(const std::vector<std::uint16_t>& priors) const {
  if (priors.size() != prior_count()) return false;
  for (std::size_t i = 0; i < cdf_.size(); ++i)
    for (std::size_t j = prior_offset_[i]; j < prior_offset_[i + 1]; ++j)
      if (priors[j] > SymbolCdf::kPriorSteps || (j > prior_offset_[i] && priors[j] < priors[j - 1])) return false;
  return true;
}

std::vector<std::int16_t> FixupModel::stored_priors(const std::vector<std::uint16_t>& priors) const {
  MOCAPZ_EXPECTS(valid_priors(priors), "priors of this model");
  std::vector<std::int16_t> stored(priors.size());
  for (std::size_t i = 0; i < cdf_.size(); ++i)
    for (std::size_t j = prior_offset_[i]; j < prior_offset_[i + 1]; ++j)
      stored[j] = static_cast<std::int16_t>(priors[j] - (j > prior_offset_[i] ? priors[j - 1] : 0));
  return stored;
}

bool FixupModel::priors_from_stored(const std::vector<std::int16_t>& stored, std::vector<std::uint16_t>& priors) const {
  if (stored.size() != prior_count()) return false;
  priors.assign(stored.size(), 0);
  for (std::size_t i = 0; i < cdf_.size(); ++i) {
    int sum = 0;
    for (std::size_t j = prior_offset_[i]; j < prior_offset_[i + 1]; ++j) {
      if (stored[j] < 0 || stored[j] > SymbolCdf::kPriorSteps - sum) return false;
      sum += stored[j];
      priors[j] = static_cast<std::uint16_t>(sum);
    }
  }
  return true;
}

namespace {

// A change's symbol: 2·class + sign, class 0–6 for |v| = 1, 2, 3–4, 5–8, 9–16, 17–32,
// 33–64 (then class − 1 low bits), class 7 for |v| ≥ 65 (|v| − 65 escape-coded).
constexpr int kEscapeClass = 7;
constexpr std::int64_t kEscapeBase = 65;
int class_of(std::uint64_t m) { return m <= 2 ? static_cast<int>(m) - 1 : m >= kEscapeBase ? kEscapeClass : std::bit_width(m - 1); }
// The context of a channel's next change: its class a frame before (0 none, 1 ±1–2, 2 more).
std::uint8_t change_context(std::int64_t v) { return v == 0 ? 0 : (v >= -2 && v <= 2) ? 1 : 2; }

struct Writer {
  static constexpr bool kWriting = true;
  RansWriter out;
  void symbol(SymbolCdf& cdf, int& s) { out.symbol(cdf, s); }
  void bits(std::uint32_t& v, int count) { out.bits(v, count); }
};
template <typename Lanes>
struct Reader {
  static constexpr bool kWriting = false;
  RansReader in;
  int next(SymbolCdf& cdf) { return in.symbol<Lanes>(cdf); }
  void symbol(SymbolCdf& cdf, int& s) { s = next(cdf); }
  void bits(std::uint32_t& v, int count) { v = in.bits(count); }
  // Reading past the end yields zeros (rans.hpp): checked once a frame, before its records are used.
  void check() {
    if (in.overrun()) throw CorruptStreamError("corrupt stream: truncated fix-ups");
  }
};
struct Counter {
  static constexpr bool kWriting = true;
  const FixupModel* model;
  std::vector<std::uint64_t>* counts;
  void symbol(SymbolCdf& cdf, int& s) { ++(*counts)[model->counter(cdf, s)]; }  // the contexts do not depend on adapting
  void bits(std::uint32_t&, int) {}
};

// Per class: its first |v| and how many low bits follow (class 7, the escape: see below).
constexpr std::uint32_t kClassBase[kEscapeClass + 1] = {1, 2, 3, 5, 9, 17, 33, kEscapeBase};
constexpr int kClassBits[kEscapeClass + 1] = {0, 0, 1, 2, 3, 4, 5, 0};

// One change v ≠ 0 of a channel (the mask said it changes); |v| < 2^32 (two int32s apart).
// Always inlined: a call would take the coder's address, and the reader's rANS states would
// then live in memory instead of registers (rans.hpp); read_frames' two sinks made GCC stop
// inlining it, and reading took 1.4× as long.
template <typename Coder>
[[gnu::always_inline]] inline void code_change(Coder& code, SymbolCdf& cdf, std::int64_t& v) {
  std::uint64_t m = static_cast<std::uint64_t>(v < 0 ? -v : v);
  int symbol = Coder::kWriting ? 2 * class_of(m) + (v < 0 ? 1 : 0) : 0;
  code.symbol(cdf, symbol);
  const int c = symbol >> 1;
  if (c == kEscapeClass) [[unlikely]] {  // |v| − 65 as its bit length (6 bits), then its bits
    std::uint32_t rest = static_cast<std::uint32_t>(m - kEscapeBase);
    std::uint32_t length = static_cast<std::uint32_t>(std::bit_width(rest));
    code.bits(length, 6);
    if (length > 32) throw CorruptStreamError("corrupt stream: fix-up change");
    code.bits(rest, static_cast<int>(length));
    m = std::uint64_t(rest) + kEscapeBase;
  } else {
    std::uint32_t low = static_cast<std::uint32_t>(m - kClassBase[c]);
    code.bits(low, kClassBits[c]);
    m = kClassBase[c] + low;
  }
  v = (symbol & 1) ? -static_cast<std::int64_t>(m) : static_cast<std::int64_t>(m);
}

// The walk of writing and counting (read_frames is its mirror for reading). Per frame: the
// flag, then every bone's group symbols, then every fixed bone's changes (docs/FORMAT.md).
template <typename Coder>
void code_frames(Coder& code, FixupModel& model, const Skeleton& skeleton, int begin, int end, std::span<const FixUp> in) {
  const int n = static_cast<int>(skeleton.bones.size());
  const std::vector<int> offsets = skeleton.channel_offsets();
  std::vector<int> dofs(n);
  for (int k = 0; k < n; ++k) dofs[k] = static_cast<int>(skeleton.bones[k].dofs.size());
  // A frame ago and now: each bone's group symbols (0: not fixed) and record, each channel's
  // context; now: each bone's mask of changing dofs and each channel's change.
  std::vector<std::uint8_t> previous_symbol(3 * std::size_t(n), 0), symbol_now(3 * std::size_t(n), 0);
  std::vector<std::uint8_t> previous_context(skeleton.channel_count(), 0), context_now(previous_context.size(), 0);
  std::vector<int> mask(n, 0);
  std::vector<std::int64_t> change(skeleton.channel_count(), 0);
  std::vector<const FixUp*> previous(n, nullptr), here(n, nullptr);
  std::size_t next = 0;
  int previous_any = 0;
  for (int f = begin; f < end; ++f) {
    int any = 0;
    std::fill(here.begin(), here.end(), nullptr);
    for (; next < in.size() && in[next].frame == f; ++next) here[in[next].bone] = &in[next], any = 1;
    code.symbol(model.frame(previous_any), any);
    previous_any = any;
    if (!any) {
      std::fill(previous_symbol.begin(), previous_symbol.end(), 0);
      std::fill(previous_context.begin(), previous_context.end(), 0);
      continue;
    }
    for (int k = 0; k < n; ++k) {  // the groups
      if (dofs[k] == 0) continue;
      const std::uint8_t* before = &previous_symbol[3 * std::size_t(k)];
      std::uint8_t* symbols = &symbol_now[3 * std::size_t(k)];
      symbols[0] = symbols[1] = symbols[2] = 0;
      mask[k] = 0;
      for (int q = 0; q < dofs[k] && here[k]; ++q) {
        std::int64_t& v = change[offsets[k] + q];
        v = std::int64_t(here[k]->delta[q]) - (before[0] != 0 ? previous[k]->delta[q] : 0);
        mask[k] |= v != 0 ? 1 << q : 0;
      }
      int first = here[k] ? 1 + (mask[k] & 7) : 0;
      code.symbol(model.group(k, 0, before[0]), first);
      symbols[0] = static_cast<std::uint8_t>(first);
      for (int g = 1; g < FixupModel::group_count(dofs[k]) && first != 0; ++g) {
        int part = (mask[k] >> (3 * g)) & 7;
        code.symbol(model.group(k, g, before[g]), part);
        symbols[g] = static_cast<std::uint8_t>(part);
      }
    }
    for (int k = 0; k < n; ++k) {  // the changes
      if (dofs[k] == 0) continue;
      std::uint8_t* contexts = context_now.data() + offsets[k];
      std::fill_n(contexts, dofs[k], 0);
      if (!here[k]) continue;
      const bool had = previous_symbol[3 * std::size_t(k)] != 0;
      for (int q = 0; q < dofs[k]; ++q) {
        if (!(mask[k] >> q & 1)) continue;
        std::int64_t& v = change[offsets[k] + q];
        code_change(code, model.change(offsets[k] + q, had ? 1 + previous_context[offsets[k] + q] : 0), v);
        contexts[q] = change_context(v);
      }
    }
    std::swap(previous_symbol, symbol_now);
    std::swap(previous_context, context_now);
    std::swap(previous, here);
  }
  MOCAPZ_EXPECTS(next == in.size(), "fix-ups of the frames, sorted by frame and bone");
}

}  // namespace

std::vector<std::uint8_t> write_fixups(FixupModel& model, const Skeleton& skeleton, int begin, int end,
                                       std::span<const FixUp> fixups) {
  Writer w;
  code_frames(w, model, skeleton, begin, end, fixups);
  return w.out.finish();
}

namespace {

// code_frames' walk for reading, written for the decoder's hot loop. Which symbols follow a
// bone's group symbol is data the branch predictor cannot guess, so the walk branches on it
// only where a bone of more than three dofs has more groups: per bone, its group symbols are
// read, then its changing channels appended to a list (each group of three dofs through a
// table of its mask's set bits, three stores whichever they are) and its channels marked
// fixed or not; then the changes of that list are read; then the frame goes to `sink`, kept
// as records (RecordSink) or added to decoded channels at once (ApplySink).
struct WalkBone {
  int bone, dofs, channel, groups;
  SymbolCdf* group[3];  // each group's distributions, by the symbol a frame before
};
// A bone's group symbols in one frame (the first: 0 not fixed, else 1 + its first dofs' mask),
// a byte each in one word: one load and one store a bone.
struct BoneSymbols {
  std::uint32_t packed = 0;
  int group(int g) const { return static_cast<int>((packed >> (8 * g)) & 0xff); }
};
// What a sink gets of a frame: per bone of `bones` its symbols (fixed when the first is not
// 0), per channel whether its bone is fixed and the delta (only a fixed bone's is its record's).
struct FrameFixups {
  const std::vector<WalkBone>& bones;
  const BoneSymbols* symbols;
  const std::uint8_t* channel_fixed;
  const std::int32_t* delta;
  int channels;
};

// Per mask of three dofs: its set bits' list entries, lowest first (2 · place: the rest 0),
// and in the fourth lane how many — four lanes, so a group's entries are one vector add and
// store (the fourth entry lands past the group's, where the next group writes or nothing reads).
struct SetBits {
  std::uint32_t lane[4];
};
constexpr std::array<SetBits, 8> kSetBits = {{{{0, 0, 0, 0}}, {{0, 0, 0, 1}}, {{2, 0, 0, 1}}, {{0, 2, 0, 2}},
                                               {{4, 0, 0, 1}}, {{0, 4, 0, 2}}, {{2, 4, 0, 2}}, {{0, 2, 4, 3}}}};
// The same by a bone's first group symbol (0: not fixed, no changes; else 1 + its mask).
constexpr std::array<SetBits, 9> kFirstGroupBits = {kSetBits[0], kSetBits[0], kSetBits[1], kSetBits[2], kSetBits[3],
                                                    kSetBits[4], kSetBits[5], kSetBits[6], kSetBits[7]};
// A group's list entries at `list`: base + each set bit's entry; returns how many.
inline int append_changes(std::uint32_t* list, std::uint32_t base, const SetBits& set) {
  for (int k = 0; k < 4; ++k) list[k] = base + set.lane[k];
  return static_cast<int>(set.lane[3]);
}

template <typename Lanes, typename Sink>
void read_frames(Reader<Lanes>& r, FixupModel& model, const Skeleton& skeleton, int begin, int end, Sink& sink) {
  std::vector<WalkBone> bones;
  const std::vector<int> offsets = skeleton.channel_offsets();
  const int channels = skeleton.channel_count();
  for (std::size_t k = 0; k < skeleton.bones.size(); ++k) {
    const int dofs = static_cast<int>(skeleton.bones[k].dofs.size()), bone = static_cast<int>(k);
    if (dofs == 0) continue;
    const int groups = FixupModel::group_count(dofs);
    bones.push_back({bone, dofs, offsets[k], groups,
                     {model.groups_of(bone, 0), groups > 1 ? model.groups_of(bone, 1) : nullptr,
                      groups > 2 ? model.groups_of(bone, 2) : nullptr}});
  }
  const std::size_t n = bones.size();
  SymbolCdf* const changes = model.changes_of(0);  // channel c's four distributions from changes + 4c
  std::vector<BoneSymbols> before(n, BoneSymbols{}), now(n, BoneSymbols{});
  // Each channel's context and whether it is fixed; a bone writes its marks with one 8-byte
  // store (≥ its dofs), which may reach into the next bones' (written after it) and into 8
  // bytes of padding. The list of changes (2·channel + whether its bone was fixed a frame
  // before) takes four entries a group (append_changes): 3 of padding.
  std::vector<std::uint8_t> context_before(channels, 0), context_now(channels, 0), channel_fixed(channels + 8, 0);
  std::vector<std::int32_t> delta(channels, 0);
  std::vector<std::uint32_t> changing(channels + 3);
  int previous_any = 0;
  for (int f = begin; f < end; ++f) {
    const int any = r.next(model.frame(previous_any));
    previous_any = any;
    if (!any) {
      std::fill(before.begin(), before.end(), BoneSymbols{});
      std::fill(context_before.begin(), context_before.end(), 0);
      continue;
    }
    std::uint32_t* const list = changing.data();
    int count = 0;
    for (std::size_t b = 0; b < n; ++b) {  // the groups, and the list of changing channels
      const WalkBone& bone = bones[b];
      const BoneSymbols was = before[b];
      const int first = r.next(bone.group[0][was.group(0)]);
      const std::uint32_t had = was.group(0) != 0, fixed = first != 0;
      const std::uint64_t marks = fixed * std::uint64_t(0x0101010101010101);
      std::memcpy(channel_fixed.data() + bone.channel, &marks, 8);
      if (fixed && !had) [[unlikely]]  // its prediction is 0
        std::fill_n(delta.data() + bone.channel, bone.dofs, 0);
      const std::uint32_t base = 2 * std::uint32_t(bone.channel) + had;
      count += append_changes(list + count, base, kFirstGroupBits[first]);
      BoneSymbols symbols{static_cast<std::uint32_t>(first)};
      if (bone.groups > 1 && first != 0) [[unlikely]] {  // a bone of more than three dofs (a root)
        for (int g = 1; g < bone.groups; ++g) {
          const int mask = r.next(bone.group[g][was.group(g)]);
          symbols.packed |= static_cast<std::uint32_t>(mask) << (8 * g);
          count += append_changes(list + count, base + 6 * std::uint32_t(g), kSetBits[mask]);
        }
      }
      now[b] = symbols;
    }
    std::fill(context_now.begin(), context_now.end(), 0);
    for (int i = 0; i < count; ++i) {  // the changes
      const std::uint32_t c = list[i] >> 1, had = list[i] & 1;
      std::int64_t v = 0;
      code_change(r, changes[4 * c + had * (1 + context_before[c])], v);
      context_now[c] = change_context(v);
      delta[c] = add_difference(delta[c], v);
    }
    r.check();
    sink.frame(f, FrameFixups{bones, now.data(), channel_fixed.data(), delta.data(), channels});
    std::swap(before, now);
    std::swap(context_before, context_now);
  }
  r.check();
}

// Keeps each fixed bone's delta as a record appended to `out`.
struct RecordSink {
  std::vector<FixUp>& out;
  void frame(int f, const FrameFixups& fixups) {
    for (std::size_t b = 0; b < fixups.bones.size(); ++b) {
      if (fixups.symbols[b].group(0) == 0) continue;
      const WalkBone& bone = fixups.bones[b];
      FixUp& record = out.emplace_back();
      record.frame = f;
      record.bone = bone.bone;
      record.delta.resize(static_cast<std::size_t>(bone.dofs));
      for (int q = 0; q < bone.dofs; ++q) record.delta[q] = fixups.delta[bone.channel + q];
    }
  }
};

// Adds each fixed bone's delta to the decoded channels at once (apply_fixups' sums: one a
// channel and frame), for the frames of the window. A channel of a bone not fixed keeps its
// bits (a −0 stays −0).
struct ApplySink {
  const FixupTarget& target;
  void frame(int f, const FrameFixups& fixups) {
    const int row = f - target.first_frame;
    if (row < 0 || row >= target.frame_count) return;
    double* v = target.values + std::size_t(row) * target.channel_count;
    const double* step = target.steps;
    // Branch-free, so it vectorises: a channel not fixed adds −0, which leaves every value as it
    // is (x + −0 = x, −0 included); a fixed one adds its delta times its step, as apply_fixups does.
    constexpr std::uint64_t kMinusZero = std::uint64_t(1) << 63;
    for (int c = 0; c < fixups.channels; ++c) {
      const std::uint64_t keep = std::uint64_t(0) - fixups.channel_fixed[c];
      const std::uint64_t term = (std::bit_cast<std::uint64_t>(fixups.delta[c] * step[c]) & keep) | (kMinusZero & ~keep);
      v[c] = v[c] + std::bit_cast<double>(term);
    }
  }
};

// One segment read into `sink` with the lanes of the active SIMD target (rans.hpp: the same
// symbols on each); the AVX2 walk is compiled for AVX2 with everything it calls inlined.
template <typename Lanes, typename Sink>
void read_segment_with(const std::uint8_t* data, std::size_t size, FixupModel& model, const Skeleton& skeleton, int begin,
                       int end, Sink& sink) {
  Reader<Lanes> r{RansReader(data, size)};
  read_frames(r, model, skeleton, begin, end, sink);
  if (!r.in.finished()) throw CorruptStreamError("corrupt stream: fix-up segment does not end where its coder does");
}
#if defined(__x86_64__)
template <typename Sink>
[[gnu::target("avx2"), gnu::flatten]] void read_segment_avx2(const std::uint8_t* data, std::size_t size, FixupModel& model,
                                                            const Skeleton& skeleton, int begin, int end, Sink& sink) {
  read_segment_with<Avx2Lanes>(data, size, model, skeleton, begin, end, sink);
}
#endif
template <typename Sink>
void read_segment(const std::uint8_t* data, std::size_t size, FixupModel& model, const Skeleton& skeleton, int begin, int end,
                  Sink& sink) {
  switch (active_simd_target()) {
#if defined(__x86_64__)
    case SimdTarget::Avx512:
    case SimdTarget::Avx2: return read_segment_avx2(data, size, model, skeleton, begin, end, sink);
#endif
    case SimdTarget::Scalar: return read_segment_with<PortableLanes>(data, size, model, skeleton, begin, end, sink);
    default: return read_segment_with<BuildLanes>(data, size, model, skeleton, begin, end, sink);
  }
}

}  // namespace

void read_fixups(const std::uint8_t* data, std::size_t size, FixupModel& model, const Skeleton& skeleton, int begin,
                 int end, std::vector<FixUp>& out) {
  RecordSink sink{out};
  read_segment(data, size, model, skeleton, begin, end, sink);
}

void apply_fixup_segment(const std::uint8_t* data, std::size_t size, FixupModel& model, const Skeleton& skeleton, int begin,
                         int end, const FixupTarget& target) {
  ApplySink sink{target};
  read_segment(data, size, model, skeleton, begin, end, sink);
}

std::vector<std::uint8_t> pack_segments(FixupModel& model, const Skeleton& skeleton, int frames,
                                        std::span<const FixUp> fixups) {
  Writer w;
  for_each_fixup_segment(frames, [&](int, int begin, int end) {
    code_frames(w, model, skeleton, begin, end, fixups_in(fixups, begin, end));
  });
  return w.out.finish();
}

void unpack_segments(const std::uint8_t* data, std::size_t size, FixupModel& model, const Skeleton& skeleton, int frames,
                     std::vector<FixUp>& out) {
  Reader<BuildLanes> r{RansReader(data, size)};
  RecordSink sink{out};
  for_each_fixup_segment(frames, [&](int, int begin, int end) { read_frames(r, model, skeleton, begin, end, sink); });
  MOCAPZ_EXPECTS(r.in.finished(), "a pack read back whole");
}

void count_fixups(FixupModel& model, const Skeleton& skeleton, int begin, int end, std::span<const FixUp> fixups,
                  std::vector<std::uint64_t>& counts) {
  MOCAPZ_EXPECTS(counts.size() == model.symbol_count(), "a count per symbol of every distribution");
  Counter c{&model, &counts};
  code_frames(c, model, skeleton, begin, end, fixups);
}

}  // namespace mocapz::codec
