#include "fixup_coding.hpp"

#include <bit>
#include <cstdlib>
#include <cstring>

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
struct Reader {
  static constexpr bool kWriting = false;
  RansReader in;
  void symbol(SymbolCdf& cdf, int& s) { s = in.symbol(cdf); }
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

// code_frames' walk for reading, written for the decoder's hot loop: each fixed bone's
// delta is made in place in what `sink` hands out (its prediction, the bone's delta of the
// frame before, already there), no copies. The sink keeps records (RecordSink) or adds them to
// decoded channels at once (ApplySink).
template <typename Sink>
void read_frames(Reader& r, FixupModel& model, const Skeleton& skeleton, int begin, int end, Sink& sink) {
  struct Bone {
    int bone, dofs, channel, groups;
    SymbolCdf* group[3];  // each group's distributions, by the symbol a frame before
    SymbolCdf* change;    // its first channel's four
  };
  std::vector<Bone> bones;
  const std::vector<int> offsets = skeleton.channel_offsets();
  for (std::size_t k = 0; k < skeleton.bones.size(); ++k) {
    const int dofs = static_cast<int>(skeleton.bones[k].dofs.size()), bone = static_cast<int>(k);
    if (dofs == 0) continue;
    const int groups = FixupModel::group_count(dofs);
    bones.push_back({bone, dofs, offsets[k], groups,
                     {model.groups_of(bone, 0), groups > 1 ? model.groups_of(bone, 1) : nullptr,
                      groups > 2 ? model.groups_of(bone, 2) : nullptr},
                     model.changes_of(offsets[k])});
  }
  const std::size_t n = bones.size();
  sink.start(n);
  std::vector<std::uint8_t> symbol_before(3 * n, 0), symbol_now(3 * n, 0);
  // Each channel's context; a bone clears its own with one 8-byte store (≥ its dofs), which
  // may reach into the next bones' (written after it) and into 8 bytes of padding.
  std::vector<std::uint8_t> context_before(skeleton.channel_count() + 8, 0), context_now(context_before.size(), 0);
  auto clear = [](std::uint8_t* contexts) { std::memset(contexts, 0, 8); };
  int previous_any = 0;
  for (int f = begin; f < end; ++f) {
    const int any = r.in.symbol(model.frame(previous_any));
    previous_any = any;
    if (!any) {
      std::fill(symbol_before.begin(), symbol_before.end(), 0);
      std::fill(context_before.begin(), context_before.end(), 0);
      continue;
    }
    for (std::size_t b = 0; b < n; ++b) {  // the groups
      const Bone& bone = bones[b];
      const std::uint8_t* before = &symbol_before[3 * b];
      std::uint8_t* now = &symbol_now[3 * b];
      const int first = r.in.symbol(bone.group[0][before[0]]);
      now[0] = static_cast<std::uint8_t>(first);
      now[1] = now[2] = 0;
      for (int g = 1; g < bone.groups && first != 0; ++g) now[g] = static_cast<std::uint8_t>(r.in.symbol(bone.group[g][before[g]]));
    }
    for (std::size_t b = 0; b < n; ++b) {  // the changes, each fixed bone's delta made in place
      const Bone& bone = bones[b];
      const std::uint8_t* now = &symbol_now[3 * b];
      std::uint8_t* contexts = &context_now[bone.channel];
      clear(contexts);
      if (now[0] == 0) continue;
      int mask = now[0] - 1;
      for (int g = 1; g < bone.groups; ++g) mask |= now[g] << (3 * g);
      const bool had = symbol_before[3 * b] != 0;
      FixUpDelta& delta = sink.delta(f, b, bone.bone, bone.dofs, had);  // the prediction, then the changes added
      for (unsigned left = static_cast<unsigned>(mask); left != 0; left &= left - 1) {  // the changing dofs only
        const int q = std::countr_zero(left);
        std::int64_t v = 0;
        code_change(r, bone.change[4 * q + (had ? 1 + context_before[bone.channel + q] : 0)], v);
        contexts[q] = change_context(v);
        delta[q] = add_difference(delta[q], v);
      }
      sink.made(f, bone.channel, delta);
    }
    r.check();
    sink.next_frame();
    std::swap(symbol_before, symbol_now);
    std::swap(context_before, context_now);
  }
  r.check();
}

// Keeps each delta as a record appended to `out` (a bone's prediction is its record of the
// frame before).
struct RecordSink {
  std::vector<FixUp>& out;
  std::vector<std::size_t> before{}, now{};  // per bone with dofs: index in `out` of its last record
  void start(std::size_t bones) { before.assign(bones, 0), now.assign(bones, 0); }
  FixUpDelta& delta(int frame, std::size_t b, int bone, int dofs, bool had) {
    now[b] = out.size();
    FixUp& record = out.emplace_back();
    record.frame = frame;
    record.bone = bone;
    record.delta.resize(static_cast<std::size_t>(dofs));
    if (had) record.delta = out[before[b]].delta;
    return record.delta;
  }
  void made(int, int, const FixUpDelta&) {}
  void next_frame() { std::swap(before, now); }
};

// Adds each delta to the decoded channels at once (apply_fixups' sums, in its order: frame by
// frame, bone by bone), for the frames of the window; only the last delta of each bone is kept.
struct ApplySink {
  const FixupTarget& target;
  std::vector<FixUpDelta> last{};  // per bone with dofs
  void start(std::size_t bones) { last.assign(bones, FixUpDelta{}); }
  FixUpDelta& delta(int, std::size_t b, int, int dofs, bool had) {
    if (!had) last[b] = FixUpDelta(static_cast<std::size_t>(dofs));
    return last[b];
  }
  void made(int frame, int channel, const FixUpDelta& d) {
    const int row = frame - target.first_frame;
    if (row < 0 || row >= target.frame_count) return;
    double* v = target.values + std::size_t(row) * target.channel_count + channel;
    const double* step = target.steps + channel;
    for (std::size_t i = 0; i < d.size(); ++i) v[i] = v[i] + d[i] * step[i];
  }
  void next_frame() {}
};

}  // namespace

void read_fixups(const std::uint8_t* data, std::size_t size, FixupModel& model, const Skeleton& skeleton, int begin,
                 int end, std::vector<FixUp>& out) {
  Reader r{RansReader(data, size)};
  RecordSink sink{out};
  read_frames(r, model, skeleton, begin, end, sink);
  if (!r.in.finished()) throw CorruptStreamError("corrupt stream: fix-up segment does not end where its coder does");
}

void apply_fixup_segment(const std::uint8_t* data, std::size_t size, FixupModel& model, const Skeleton& skeleton, int begin,
                         int end, const FixupTarget& target) {
  Reader r{RansReader(data, size)};
  ApplySink sink{target};
  read_frames(r, model, skeleton, begin, end, sink);
  if (!r.in.finished()) throw CorruptStreamError("corrupt stream: fix-up segment does not end where its coder does");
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
  Reader r{RansReader(data, size)};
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
