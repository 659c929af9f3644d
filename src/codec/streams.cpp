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
#include "entropy.hpp"
#include "fixups.hpp"

namespace mocapz::codec {
namespace {

constexpr int kComponentContexts = 64;  // streams 1–3: coefficient j uses context min(j, 63)
constexpr int kComponentContexts4 = 256;  // stream 4: min(j, 255), apart for predicted ones

// A prediction plus a coded difference. The writer codes differences of int32 values, so a
// sum outside int32 only comes from a corrupt stream (and would be signed overflow).
std::int32_t add_difference(std::int32_t prediction, std::int64_t difference) {
  const std::int64_t v = prediction + difference;
  if (v < std::numeric_limits<std::int32_t>::min() || v > std::numeric_limits<std::int32_t>::max())
    throw CorruptStreamError("corrupt motion stream: value out of range");
  return static_cast<std::int32_t>(v);
}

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
};

template <typename Coder>
void code_fixups(Coder& code, MotionContexts& ctx, const Skeleton& skeleton, int frame_count,
                 std::vector<FixUp>& fixups) {
  const std::vector<int> offsets = skeleton.channel_offsets();
  const int n = static_cast<int>(skeleton.bones.size());
  std::vector<FixUp> coded;
  std::vector<FixUpDelta> previous(n), current(n);  // size 0: the bone had no fix-up
  std::vector<const FixUp*> here(n, nullptr);
  std::size_t next = 0;
  int previous_any = 0;
  for (int f = 0; f < frame_count; ++f) {
    std::fill(here.begin(), here.end(), nullptr);
    while (Coder::kWriting && next < fixups.size() && fixups[next].frame == f) {
      here[fixups[next].bone] = &fixups[next];
      ++next;
    }
    int any = std::any_of(here.begin(), here.end(), [](const FixUp* p) { return p != nullptr; }) ? 1 : 0;
    code.bit(ctx.frame_has_fixups[previous_any], any);
    for (auto& c : current) c = FixUpDelta();
    if (any) {
      for (int k = 0; k < n; ++k) {
        const std::size_t dofs = skeleton.bones[k].dofs.size();
        if (dofs == 0) continue;
        const int had = previous[k].size() == 0 ? 0 : 1;
        int has = here[k] ? 1 : 0;
        code.bit(ctx.bone_fixed[k][had], has);
        if (!has) continue;
        FixUpDelta& d = current[k];
        d.resize(dofs);
        for (std::size_t i = 0; i < dofs; ++i) {
          const std::int32_t prediction = had ? previous[k][i] : 0;
          std::int64_t v = here[k] ? here[k]->delta[i] - prediction : 0;
          code(ctx.fixup_value[offsets[k] + i][had], v);
          d[i] = add_difference(prediction, v);
        }
        coded.push_back({f, k, d});
      }
    }
    std::swap(previous, current);
    previous_any = any;
  }
  if constexpr (Coder::kWriting) MOCAPZ_EXPECTS(next == fixups.size(), "fix-ups sorted by frame and bone");
  fixups = std::move(coded);
}

// The value a constant channel most often has: a BVH position channel its OFFSET (the rest
// pose), anything else 0.
double usual_constant(const Skeleton& s, int bone, Channel c) {
  return s.format == SkeletonFormat::Bvh && !is_rotation(c) ? s.bones[bone].offset[channel_axis(c)] : 0.0;
}

// A double as the shortest decimal that reads back to it (std::to_chars, then from_chars:
// both exact), ±mantissa·10^exponent: what text files hold, so a constant from a file costs a
// few bytes ("-12.3456": 21 bits of mantissa), not the 64 bits of the double. Scientific
// form: at most 17 digits (the shortest fixed form of 1.2345678901234568e20 has 21, past
// uint64); the same mantissa and exponent as the fixed form's wherever that one fits.
struct Decimal {
  int negative = 0;
  std::uint64_t mantissa = 0;  // < 10^17, no trailing zeros
  std::int64_t exponent = 0;
};

Decimal shortest_decimal(double v) {
  char text[64];
  char* const end = std::to_chars(text, text + sizeof text - 1, v, std::chars_format::scientific).ptr;
  *end = '\0';  // strtol below reads to it
  Decimal d;
  const char* p = text;
  if (*p == '-') d.negative = 1, ++p;
  int after_point = 0;
  bool point = false;
  for (; p < end && *p != 'e'; ++p) {
    if (*p == '.') {
      point = true;
      continue;
    }
    d.mantissa = d.mantissa * 10 + static_cast<std::uint64_t>(*p - '0');
    after_point += point;
  }
  d.exponent = (p < end ? std::strtol(p + 1, nullptr, 10) : 0) - after_point;
  while (d.mantissa != 0 && d.mantissa % 10 == 0) d.mantissa /= 10, ++d.exponent;
  if (d.mantissa == 0) d.exponent = 0;
  return d;
}

// The double a decimal reads as; false when it is not a finite double (a corrupt stream).
bool decimal_value(const Decimal& d, double& v) {
  if (d.mantissa >= 100000000000000000ull || d.exponent < -400 || d.exponent > 400) return false;
  char text[64];
  const int n = std::snprintf(text, sizeof text, "%s%llue%lld", d.negative ? "-" : "",
                              static_cast<unsigned long long>(d.mantissa), static_cast<long long>(d.exponent));
  const auto r = std::from_chars(text, text + n, v);
  return r.ec == std::errc() && std::isfinite(v);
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
  code_fixups(code, ctx, *m.skeleton, m.frame_count, m.fixups);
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

}  // namespace

std::vector<std::uint8_t> write_motion_stream(const EncodedMotion& motion, const Codebook& codebook) {
  Writer w;
  EncodedMotion copy = motion;  // the shared walk assigns what it codes
  MOCAPZ_EXPECTS(!copy.constants.any() || copy.constants.fixed.size() == std::size_t(copy.skeleton->channel_count()),
                 "constant channels of the motion's skeleton");
  MOCAPZ_EXPECTS(copy.stream_version == kLatestStreamVersion, "a motion encoded by these rules");
  code_motion(w, codebook, copy, kLatestStreamVersion);
  return w.enc.finish();
}

void read_motion_stream(const std::vector<std::uint8_t>& bytes, const Codebook& codebook, EncodedMotion& motion,
                        int stream_version) {
  MOCAPZ_EXPECTS(stream_version >= 1 && stream_version <= kLatestStreamVersion, "a known stream version");
  Reader r{RangeDecoder(bytes.data(), bytes.size())};
  motion.constants = {};
  motion.fixup_refinement = 0;
  motion.cluster.clear();
  motion.anchor_q.clear();
  motion.coefficients.clear();
  motion.fixups.clear();
  motion.run_branches.clear();
  motion.stream_version = stream_version;
  code_motion(r, codebook, motion, stream_version);
}

std::size_t fixup_stream_bytes(const EncodedMotion& motion) {
  Writer w;
  MotionContexts ctx(static_cast<int>(motion.skeleton->bones.size()), motion.skeleton->channel_count());
  std::vector<FixUp> copy = motion.fixups;
  code_fixups(w, ctx, *motion.skeleton, motion.frame_count, copy);
  return w.enc.finish().size();
}

}  // namespace mocapz::codec
