#include "codec/streams.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <charconv>
#include <cstdio>
#include <cstdlib>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>

#include "codec/clips.hpp"
#include "codec/decoder.hpp"
#include "mocap/error.hpp"
#include "decimal.hpp"
#include "entropy.hpp"
#include "fixup_coding.hpp"
#include "fixups.hpp"

namespace mocapz::codec {
namespace {

constexpr int kComponentContexts = 64;  // streams 1–3: coefficient j uses context min(j, 63)
constexpr int kComponentContexts4 = 256;  // stream 4: min(j, 255), apart for predicted ones

// Contexts of a motion stream; the same object drives writing and reading.
struct MotionContexts {
  IntegerContext cluster, anchor[3];
  std::vector<IntegerContext> coefficient = std::vector<IntegerContext>(kComponentContexts);
  std::vector<IntegerContext> component[2];  // stream 4: [predicted][component]
  // Fix-ups are coded frame by frame and condition on the previous frame: errors last
  // several frames, so "this bone was fixed a frame ago" predicts both the flag and the
  // values (coded as the change from the previous frame's).
  std::uint16_t frame_has_fixups[2] = {1024, 1024};
  std::vector<std::array<std::uint16_t, 2>> bone_fixed;
  std::vector<std::array<IntegerContext, 2>> fixup_value;
  MotionContexts(int bones, int channels)
      : bone_fixed(std::max(1, bones), {1024, 1024}), fixup_value(std::max(1, channels)) {}

  // The fix-up contexts as one run of probabilities, in the order of the priors: the frame
  // flags, the bone flags, then every channel's two integer contexts.
  static constexpr std::size_t kIntegerSlots = sizeof(IntegerContext) / sizeof(std::uint16_t);
  std::size_t fixup_slot_count() const { return 2 + 2 * bone_fixed.size() + 2 * kIntegerSlots * fixup_value.size(); }
  std::uint16_t* integer_slots(std::size_t channel, int had) {
    return reinterpret_cast<std::uint16_t*>(&fixup_value[channel][had]);
  }
  // Every fix-up probability from `priors` (empty: even odds).
  void start_fixups(const std::vector<std::uint16_t>& priors) {
    if (priors.empty()) {
      frame_has_fixups[0] = frame_has_fixups[1] = 1024;
      for (auto& b : bone_fixed) b = {1024, 1024};
      for (auto& v : fixup_value) v = {IntegerContext(), IntegerContext()};
      return;
    }
    MOCAPZ_EXPECTS(priors.size() == fixup_slot_count(), "a prior per fix-up probability");
    frame_has_fixups[0] = priors[0];
    frame_has_fixups[1] = priors[1];
    std::size_t i = 2;
    for (auto& b : bone_fixed) b = {priors[i], priors[i + 1]}, i += 2;
    std::copy(priors.begin() + static_cast<std::ptrdiff_t>(i), priors.end(), integer_slots(0, 0));
  }
};
static_assert(sizeof(IntegerContext) == (2 + 2 * IntegerContext::kPrefixBits) * sizeof(std::uint16_t),
              "IntegerContext is its probabilities and nothing else");

// Frames [begin, end): writing, `fixups` are theirs (sorted by frame and bone); reading, the
// frames' fix-ups are appended to it.
template <typename Coder>
void code_fixups(Coder& code, MotionContexts& ctx, const Skeleton& skeleton, int begin, int end,
                 std::vector<FixUp>& fixups) {
  const std::vector<int> offsets = skeleton.channel_offsets();
  const int n = static_cast<int>(skeleton.bones.size());
  std::vector<int> dofs(n);
  for (int k = 0; k < n; ++k) dofs[k] = static_cast<int>(skeleton.bones[k].dofs.size());
  // Writing, the coded records replace `fixups` at the end; reading, they are appended to it.
  std::vector<FixUp> written;
  std::vector<FixUp>& coded = Coder::kWriting ? written : fixups;
  std::vector<FixUpDelta> previous(n), current(n);  // size 0: the bone had no fix-up
  std::vector<const FixUp*> here(Coder::kWriting ? n : 0, nullptr);
  std::size_t next = 0;
  int previous_any = 0;
  for (int f = begin; f < end; ++f) {
    int any = 0;
    if constexpr (Coder::kWriting) {
      std::fill(here.begin(), here.end(), nullptr);
      while (next < fixups.size() && fixups[next].frame == f) {
        here[fixups[next].bone] = &fixups[next];
        ++next;
      }
      any = std::any_of(here.begin(), here.end(), [](const FixUp* p) { return p != nullptr; }) ? 1 : 0;
    }
    code.bit(ctx.frame_has_fixups[previous_any], any);
    for (auto& c : current) c.resize(0);
    if (any) {
      for (int k = 0; k < n; ++k) {
        if (dofs[k] == 0) continue;
        const int had = previous[k].size() == 0 ? 0 : 1;
        int has = 0;
        if constexpr (Coder::kWriting) has = here[k] ? 1 : 0;
        code.bit(ctx.bone_fixed[k][had], has);
        if (!has) continue;
        FixUpDelta& d = current[k];
        d.resize(static_cast<std::size_t>(dofs[k]));
        auto* value = ctx.fixup_value.data() + offsets[k];
        for (int i = 0; i < dofs[k]; ++i) {
          const std::int32_t prediction = had ? previous[k][i] : 0;
          std::int64_t v = 0;
          if constexpr (Coder::kWriting) v = here[k]->delta[i] - prediction;
          code(value[i][had], v);
          d[i] = add_difference(prediction, v);
        }
        coded.push_back({f, k, d});
      }
    }
    std::swap(previous, current);
    previous_any = any;
  }
  if constexpr (Coder::kWriting) {
    MOCAPZ_EXPECTS(next == fixups.size(), "fix-ups sorted by frame and bone");
    fixups = std::move(written);
  }
}

// The value a constant channel most often has: a BVH position channel its OFFSET (the rest
// pose), anything else 0.
double usual_constant(const Skeleton& s, int bone, Channel c) {
  return s.format == SkeletonFormat::Bvh && !is_rotation(c) ? s.bones[bone].offset[channel_axis(c)] : 0.0;
}

// Constant channels: per channel a flag; a constant is its usual value or a decimal.
template <typename Coder>
void code_constants(Coder& code, const Skeleton& s, ConstantChannels& constants) {
  const int channels = s.channel_count();
  if (!Coder::kWriting) constants = {std::vector<std::uint8_t>(channels, 0), std::vector<double>(channels, 0.0)};
  std::uint16_t fixed_p[2][2] = {{1024, 1024}, {1024, 1024}};  // by kind (rotation), by previous flag
  std::uint16_t usual_p[2] = {1024, 1024}, sign_p = 1024;
  IntegerContext exponent_ctx, length_ctx;
  int previous = 0, c = 0;
  for (std::size_t k = 0; k < s.bones.size(); ++k)
    for (Channel channel : s.bones[k].dofs) {
      const int kind = is_rotation(channel) ? 1 : 0;
      int fixed = constants.is_fixed(c) ? 1 : 0;
      code.bit(fixed_p[kind][previous], fixed);
      previous = fixed;
      if (fixed) {
        const double usual = usual_constant(s, static_cast<int>(k), channel);
        double value = Coder::kWriting ? constants.value[c] : usual;
        int is_usual = std::memcmp(&value, &usual, sizeof value) == 0 ? 1 : 0;
        code.bit(usual_p[kind], is_usual);
        if (!is_usual) {
          Decimal d = Coder::kWriting ? shortest_decimal(value) : Decimal{};
          code.bit(sign_p, d.negative);
          code(exponent_ctx, d.exponent);
          std::int64_t length = std::bit_width(d.mantissa);  // the top bit is implied
          code(length_ctx, length);
          if (length < 0 || length > 57) throw CorruptStreamError("corrupt motion stream: constant channel");
          std::uint64_t m = length > 0 ? 1 : 0;  // the implied top bit, then the rest, 32 at a time
          for (int left = static_cast<int>(length) - 1; left > 0;) {
            const int bits = std::min(left, 32);
            left -= bits;
            std::uint32_t chunk = static_cast<std::uint32_t>((d.mantissa >> left) & ((std::uint64_t(1) << bits) - 1));
            code.direct(chunk, bits);
            m = (m << bits) | chunk;
          }
          d.mantissa = m;
          double read = 0;
          if (!decimal_value(d, read)) throw CorruptStreamError("corrupt motion stream: constant channel not a finite number");
          if constexpr (Coder::kWriting)
            MOCAPZ_EXPECTS(std::memcmp(&read, &value, sizeof read) == 0, "a constant's shortest decimal reads back");
          value = read;
        }
        constants.fixed[c] = 1;
        constants.value[c] = value;
      }
      ++c;
    }
  if (!Coder::kWriting && !constants.any()) constants = {};
}

// The rotation channels of bone k in matrix order (ChannelSolver's: ASF lists them reversed).
std::vector<int> rotation_channels_in_matrix_order(const Skeleton& s, int k, int first_channel) {
  std::vector<int> channels;
  for (std::size_t i = 0; i < s.bones[k].dofs.size(); ++i)
    if (is_rotation(s.bones[k].dofs[i])) channels.push_back(first_channel + static_cast<int>(i));
  if (s.format == SkeletonFormat::Asf) std::reverse(channels.begin(), channels.end());
  return channels;
}

constexpr std::int64_t kMaxTurns = static_cast<std::int64_t>(kMaxRunTurns);

// Stream 3: each decode run's branch per bone with free rotation channels — mostly none, one
// adaptive bit each —, then a flip bit (three distinct free axes) and whole turns per free angle.
template <typename Coder>
void code_run_branches(Coder& code, const Skeleton& s, const ConstantChannels& constants, int frame_count,
                       std::vector<EulerContinuation>& branches) {
  const int bones = static_cast<int>(s.bones.size());
  const int runs = (frame_count + kDecodeRunFrames - 1) / kDecodeRunFrames;
  if (Coder::kWriting) {
    MOCAPZ_EXPECTS(branches.size() == std::size_t(runs) * bones, "a branch per run and bone");
  } else {
    branches.assign(std::size_t(runs) * bones, EulerContinuation{});
  }
  const std::vector<int> offsets = s.channel_offsets();
  std::uint16_t some_p = 1024, flip_p = 1024;  // 1024: even odds
  IntegerContext turn_ctx;
  for (int k = 0; k < bones; ++k) {
    const std::vector<int> channels = rotation_channels_in_matrix_order(s, k, offsets[k]);
    const std::size_t n = channels.size();
    bool any_fixed = false, any_free = false;
    for (int c : channels) (constants.is_fixed(c) ? any_fixed : any_free) = true;
    if (!any_free) continue;
    bool distinct = n == 3;
    for (std::size_t a = 0; a < n && distinct; ++a)
      for (std::size_t b = a + 1; b < n; ++b) distinct = distinct && s.bones[k].dofs[channels[a] - offsets[k]] != s.bones[k].dofs[channels[b] - offsets[k]];
    const bool may_flip = distinct && !any_fixed;
    for (int r = 0; r < runs; ++r) {
      EulerContinuation& e = branches[std::size_t(r) * bones + k];
      int some = e.flip || e.turns[0] != 0 || e.turns[1] != 0 || e.turns[2] != 0;
      code.bit(some_p, some);
      if (!some) continue;
      int flip = e.flip;
      if (may_flip) code.bit(flip_p, flip);
      e.flip = flip != 0;
      for (std::size_t q = 0; q < n; ++q) {
        if (constants.is_fixed(channels[q])) continue;
        std::int64_t turns = static_cast<std::int64_t>(e.turns[q]);
        code(turn_ctx, turns);
        if (turns < -kMaxTurns || turns > kMaxTurns) throw CorruptStreamError("corrupt motion stream: run branch");
        e.turns[q] = static_cast<double>(turns);
      }
    }
  }
}

// Stream 4: one clip's coefficients (at `cursor`). A component its cluster marks predicted is
// coded as the change from the previous clip's when that clip has the same cluster
// (consecutive clips are close in PCA space: docs/CODEC.md); each component has its own
// context, apart for the two kinds.
template <typename Coder>
void code_coefficients(Coder& code, MotionContexts& ctx, const ClusterModel& model, bool after_same_cluster,
                       std::vector<std::int32_t>& coefficients, std::size_t cursor) {
  const int p = model.components;
  MOCAPZ_EXPECTS(model.predicted.empty() || model.predicted.size() == std::size_t(p),
                 "a prediction flag per component (none: nothing predicted)");
  for (auto& contexts : ctx.component)
    if (contexts.empty()) contexts.resize(kComponentContexts4);
  for (int j = 0; j < p; ++j) {
    const int kind = after_same_cluster && !model.predicted.empty() && model.predicted[j] ? 1 : 0;
    const std::int32_t prediction = kind ? coefficients[cursor - p + j] : 0;
    std::int64_t v = std::int64_t(coefficients[cursor + j]) - prediction;
    code(ctx.component[kind][std::min(j, kComponentContexts4 - 1)], v);
    coefficients[cursor + j] = add_difference(prediction, v);
  }
}

// Writes or reads (the same walk) a motion's constant channels, clip records and fix-ups.
template <typename Coder>
void code_motion(Coder& code, const Codebook& codebook, EncodedMotion& m, int stream_version) {
  MotionContexts ctx(static_cast<int>(m.skeleton->bones.size()), m.skeleton->channel_count());
  if (stream_version >= 2) {
    code_constants(code, *m.skeleton, m.constants);
    IntegerContext refinement;
    std::int64_t r = m.fixup_refinement;
    code(refinement, r);
    if (r < 0 || r > kMaxFixupRefinement) throw CorruptStreamError("corrupt motion stream: fix-up refinement");
    m.fixup_refinement = static_cast<int>(r);
  }
  const int clips = clip_count(m.frame_count, codebook.clip_frames);
  if (Coder::kWriting) {
    m.cluster.resize(clips);
    m.anchor_q.resize(3 * std::size_t(clips));
  }
  std::int32_t previous[3] = {0, 0, 0};
  std::size_t cursor = 0;
  for (int c = 0; c < clips; ++c) {
    if (!Coder::kWriting) {
      // Grown as decoded, not sized from frame_count up front: a frame count (from the
      // archive's index) that the bytes cannot back ends in "truncated" before it allocates.
      m.cluster.push_back(0);
      m.anchor_q.insert(m.anchor_q.end(), 3, 0);
    }
    std::int64_t id = m.cluster[c];
    code(ctx.cluster, id);
    if (id < 0 || id >= static_cast<std::int64_t>(codebook.clusters.size()))
      throw CorruptStreamError("corrupt motion stream: cluster id");
    m.cluster[c] = static_cast<std::int32_t>(id);
    for (int q = 0; q < 3; ++q) {
      std::int64_t delta = m.anchor_q[3 * c + q] - previous[q];
      code(ctx.anchor[q], delta);
      m.anchor_q[3 * c + q] = add_difference(previous[q], delta);
      previous[q] = m.anchor_q[3 * c + q];
    }
    const ClusterModel& model = codebook.clusters[m.cluster[c]];
    const int p = model.components;
    if (m.coefficients.size() < cursor + p) m.coefficients.resize(cursor + p);
    if (stream_version >= 4) {
      code_coefficients(code, ctx, model, c > 0 && m.cluster[c - 1] == m.cluster[c], m.coefficients, cursor);
    } else {
      for (int j = 0; j < p; ++j) {
        std::int64_t v = m.coefficients[cursor + j];
        code(ctx.coefficient[std::min(j, kComponentContexts - 1)], v);
        m.coefficients[cursor + j] = static_cast<std::int32_t>(v);
      }
    }
    cursor += p;
  }
  m.coefficients.resize(cursor);
  if (stream_version >= 3) code_run_branches(code, *m.skeleton, m.constants, m.frame_count, m.run_branches);
  if (stream_version <= 4) code_fixups(code, ctx, *m.skeleton, 0, m.frame_count, m.fixups);  // streams 5–6: segments
}

struct Writer {
  static constexpr bool kWriting = true;
  RangeEncoder enc;
  void operator()(IntegerContext& c, std::int64_t& v) { enc.encode_integer(c, v); }
  void bit(std::uint16_t& p, int& b) { enc.encode_bit(p, b); }
  void direct(std::uint32_t& v, int bits) { enc.encode_direct(v, bits); }
};
struct Reader {
  static constexpr bool kWriting = false;
  RangeDecoder dec;
  void operator()(IntegerContext& c, std::int64_t& v) {
    v = dec.decode_integer(c);
    if (dec.overrun()) throw CorruptStreamError("corrupt stream: truncated");
  }
  void bit(std::uint16_t& p, int& b) {
    b = dec.decode_bit(p);
    if (dec.overrun()) throw CorruptStreamError("corrupt stream: truncated");
  }
  void direct(std::uint32_t& v, int bits) {
    v = dec.decode_direct(bits);
    if (dec.overrun()) throw CorruptStreamError("corrupt stream: truncated");
  }
};


// The fix-up segments (stream 6), each its own range-coded bytes.
std::vector<std::vector<std::uint8_t>> write_fixup_segments(const EncodedMotion& motion, const Codebook& codebook) {
  FixupModel& model = thread_fixup_model(*motion.skeleton, codebook.fixup_priors);
  std::vector<FixUp> unpacked;
  const std::vector<FixUp>& fixups = fixups_of(motion, unpacked);
  std::vector<std::vector<std::uint8_t>> segments;
  for_each_fixup_segment(motion.frame_count, [&](int, int begin, int end) {
    model.restart();
    segments.push_back(write_fixups(model, *motion.skeleton, begin, end, fixups_in(fixups, begin, end)));
  });
  return segments;
}

void append_varint(std::vector<std::uint8_t>& out, std::uint64_t v) {
  for (; v >= 0x80; v >>= 7) out.push_back(static_cast<std::uint8_t>(v | 0x80));
  out.push_back(static_cast<std::uint8_t>(v));
}

std::uint64_t read_varint(const std::vector<std::uint8_t>& bytes, std::size_t& pos) {
  std::uint64_t v = 0;
  for (int shift = 0; shift < 35; shift += 7) {
    if (pos >= bytes.size()) throw CorruptStreamError("corrupt stream: truncated");
    const std::uint8_t b = bytes[pos++];
    v |= std::uint64_t(b & 0x7F) << shift;
    if (!(b & 0x80)) return v;
  }
  throw CorruptStreamError("corrupt stream: a length of more than 5 bytes");
}

}  // namespace

std::vector<std::uint8_t> write_motion_stream(const EncodedMotion& motion, const Codebook& codebook) {
  Writer w;
  EncodedMotion copy = motion;  // the shared walk assigns what it codes
  MOCAPZ_EXPECTS(!copy.constants.any() || copy.constants.fixed.size() == std::size_t(copy.skeleton->channel_count()),
                 "constant channels of the motion's skeleton");
  MOCAPZ_EXPECTS(copy.stream_version == kLatestStreamVersion, "a motion encoded by these rules");
  code_motion(w, codebook, copy, kLatestStreamVersion);
  // Stream 5: the head's length, the head (its last part the segments' lengths), the segments.
  const std::vector<std::vector<std::uint8_t>> segments = write_fixup_segments(motion, codebook);
  IntegerContext length_ctx;
  for (const std::vector<std::uint8_t>& segment : segments) {
    std::int64_t length = static_cast<std::int64_t>(segment.size());
    w(length_ctx, length);
  }
  const std::vector<std::uint8_t> head = w.enc.finish();
  std::vector<std::uint8_t> out;
  append_varint(out, head.size());
  out.insert(out.end(), head.begin(), head.end());
  for (const std::vector<std::uint8_t>& segment : segments) out.insert(out.end(), segment.begin(), segment.end());
  return out;
}

void read_motion_stream(const std::vector<std::uint8_t>& bytes, const Codebook& codebook, EncodedMotion& motion,
                        int stream_version, const FrameWindow* window, FixupReading reading) {
  MOCAPZ_EXPECTS(stream_version >= 1 && stream_version <= kLatestStreamVersion, "a known stream version");
  motion.constants = {};
  motion.fixup_refinement = 0;
  motion.cluster.clear();
  motion.anchor_q.clear();
  motion.coefficients.clear();
  motion.fixups.clear();
  motion.packed_fixups.clear();
  motion.packed_fixup_count = 0;
  motion.coded_fixups.clear();
  motion.coded_fixup_offset.clear();
  motion.run_branches.clear();
  motion.stream_version = stream_version;
  if (stream_version <= 4) {
    Reader r{RangeDecoder(bytes.data(), bytes.size())};
    code_motion(r, codebook, motion, stream_version);
    return;
  }
  std::size_t pos = 0;
  const std::uint64_t head_bytes = read_varint(bytes, pos);
  if (head_bytes > bytes.size() - pos) throw CorruptStreamError("corrupt stream: truncated");
  Reader r{RangeDecoder(bytes.data() + pos, static_cast<std::size_t>(head_bytes))};
  code_motion(r, codebook, motion, stream_version);
  const int segments = fixup_segments(motion.frame_count);
  std::vector<std::size_t> offset{pos + static_cast<std::size_t>(head_bytes)};
  IntegerContext length_ctx;
  for (int s = 0; s < segments; ++s) {
    std::int64_t length = 0;
    r(length_ctx, length);
    if (length < 0 || static_cast<std::uint64_t>(length) > bytes.size() - offset.back())
      throw CorruptStreamError("corrupt stream: a fix-up segment past the end");
    offset.push_back(offset.back() + static_cast<std::size_t>(length));
  }
  if (offset.back() != bytes.size()) throw CorruptStreamError("corrupt stream: bytes after the last fix-up segment");
  auto wanted = [window](int begin, int end) {
    return !window || (end > window->first && begin < window->first + window->count);
  };
  if (stream_version == 5) {
    if (!codebook.fixup_priors.empty() && !valid_fixup_priors(*motion.skeleton, codebook.fixup_priors, stream_version))
      throw CorruptStreamError("corrupt codebook: fix-up priors of another skeleton");
    MotionContexts ctx(static_cast<int>(motion.skeleton->bones.size()), motion.skeleton->channel_count());
    for_each_fixup_segment(motion.frame_count, [&](int s, int begin, int end) {
      if (!wanted(begin, end)) return;
      Reader segment{RangeDecoder(bytes.data() + offset[s], offset[s + 1] - offset[s])};
      ctx.start_fixups(codebook.fixup_priors);
      code_fixups(segment, ctx, *motion.skeleton, begin, end, motion.fixups);
    });
    return;
  }
  // (Refuses priors of another skeleton, as start() does.)
  FixupModel& model = thread_fixup_model(*motion.skeleton, codebook.fixup_priors);
  if (reading == FixupReading::Coded) {  // the priors checked now, as reading the records would
    motion.coded_fixups.assign(bytes.begin() + static_cast<std::ptrdiff_t>(offset.front()), bytes.end());
    for (const std::size_t o : offset) motion.coded_fixup_offset.push_back(o - offset.front());
    return;
  }
  for_each_fixup_segment(motion.frame_count, [&](int s, int begin, int end) {
    if (!wanted(begin, end)) return;
    model.restart();
    read_fixups(bytes.data() + offset[s], offset[s + 1] - offset[s], model, *motion.skeleton, begin, end, motion.fixups);
  });
}

void apply_coded_fixups(const Codebook& codebook, const EncodedMotion& motion, const std::vector<double>& steps,
                        double* values, int first_frame, int frame_count) {
  MOCAPZ_EXPECTS(motion.coded_fixup_offset.size() == std::size_t(fixup_segments(motion.frame_count)) + 1 &&
                     steps.size() == std::size_t(motion.skeleton->channel_count()),
                 "a motion read with FixupReading::Coded, and a step per channel");
  FixupModel& model = thread_fixup_model(*motion.skeleton, codebook.fixup_priors);
  const FixupTarget target{values, motion.skeleton->channel_count(), first_frame, frame_count, steps.data()};
  for_each_fixup_segment(motion.frame_count, [&](int s, int begin, int end) {
    if (end <= first_frame || begin >= first_frame + frame_count) return;
    model.restart();
    const std::size_t at = motion.coded_fixup_offset[s];
    apply_fixup_segment(motion.coded_fixups.data() + at, motion.coded_fixup_offset[s + 1] - at, model, *motion.skeleton, begin,
                        end, target);
  });
}

std::size_t fixup_stream_bytes(const EncodedMotion& motion, const Codebook& codebook) {
  std::size_t bytes = 0;
  for (const std::vector<std::uint8_t>& segment : write_fixup_segments(motion, codebook)) bytes += segment.size();
  return bytes;
}

bool valid_fixup_priors(const Skeleton& skeleton, const std::vector<std::uint16_t>& priors, int stream_version) {
  if (stream_version >= 6) return FixupModel(skeleton).valid_priors(priors);
  const MotionContexts ctx(static_cast<int>(skeleton.bones.size()), skeleton.channel_count());
  return priors.size() == ctx.fixup_slot_count() &&
         std::all_of(priors.begin(), priors.end(), [](std::uint16_t p) { return p >= 16 && p <= 2032 && p % 16 == 0; });
}

std::vector<std::int16_t> stored_fixup_priors(const Skeleton& skeleton, const std::vector<std::uint16_t>& priors) {
  return FixupModel(skeleton).stored_priors(priors);
}

bool fixup_priors_from_stored(const Skeleton& skeleton, const std::vector<std::int16_t>& stored,
                              std::vector<std::uint16_t>& priors) {
  return FixupModel(skeleton).priors_from_stored(stored, priors);
}

void FixupSymbolCounts::add(const FixupSymbolCounts& other) {
  if (counts.empty()) {
    *this = other;
    return;
  }
  MOCAPZ_EXPECTS(other.counts.size() == counts.size(), "counts of one topology");
  for (std::size_t k = 0; k < counts.size(); ++k) counts[k] += other.counts[k];
}

FixupSymbolCounts count_fixup_symbols(const EncodedMotion& m) {
  FixupModel model(*m.skeleton);
  FixupSymbolCounts counts{std::vector<std::uint64_t>(model.symbol_count(), 0)};
  std::vector<FixUp> unpacked;
  const std::vector<FixUp>& fixups = fixups_of(m, unpacked);
  for_each_fixup_segment(m.frame_count, [&](int, int begin, int end) {
    count_fixups(model, *m.skeleton, begin, end, fixups_in(fixups, begin, end), counts.counts);
  });
  return counts;
}

std::vector<std::uint16_t> fixup_priors_from(const Skeleton& skeleton, const FixupSymbolCounts& counts) {
  return FixupModel(skeleton).priors_from(counts.counts);
}

void pack_fixups(EncodedMotion& motion) {
  if (motion.fixups_packed()) return;
  FixupModel model(*motion.skeleton);
  model.start({});  // even odds, adapting across the segments
  motion.packed_fixups = pack_segments(model, *motion.skeleton, motion.frame_count, motion.fixups);
  motion.packed_fixup_count = motion.fixups.size();
  MOCAPZ_EXPECTS(motion.fixups_packed(), "a finished coder writes bytes");
  std::vector<FixUp>().swap(motion.fixups);  // (`= {}` would keep the capacity: the records stayed in memory)
}

const std::vector<FixUp>& fixups_of(const EncodedMotion& motion, std::vector<FixUp>& storage) {
  if (!motion.fixups_packed()) return motion.fixups;
  FixupModel model(*motion.skeleton);
  model.start({});
  storage.clear();
  storage.reserve(motion.packed_fixup_count);
  unpack_segments(motion.packed_fixups.data(), motion.packed_fixups.size(), model, *motion.skeleton, motion.frame_count,
                  storage);
  MOCAPZ_EXPECTS(storage.size() == motion.packed_fixup_count, "packed fix-ups read back whole");
  return storage;
}

}  // namespace mocapz::codec
