// A motion's stream from untrusted bytes (an archive is a file from anywhere): what a corrupt
// stream says is refused with CorruptStreamError, never trusted to size memory or to
// overflow an int. The cases tests/fuzz found (docs/RELIABILITY.md) are kept here.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <limits>
#include <stdexcept>

#include "codec/clips.hpp"
#include "codec/entropy.hpp"
#include "codec/model.hpp"
#include "codec/streams.hpp"
#include "mocap/asf.hpp"
#include "mocap/error.hpp"
#include "test_support.hpp"

using namespace mocapz;
using namespace mocapz::codec;

namespace {

// micro.asf: root (6 dofs), lhipjoint (0), lfemur (3), ltibia (1); clips of 8 frames, one
// cluster without components (so a clip codes as: cluster id, three anchor differences).
struct MicroMotion {
  Codebook codebook;
  EncodedMotion motion;
  MicroMotion() {
    motion.skeleton = std::make_shared<Skeleton>(read_asf(test::fixtures_dir() + "/asf_amc/micro.asf"));
    codebook.reference = motion.skeleton;
    codebook.clip_frames = 8;
    codebook.clusters.resize(1);
  }
};

// Stream version 2's layout (docs/FORMAT.md, "Motion streams"; version 3 adds run branches
// after the clips, which these tests of anchors and fix-ups do not need), written by hand so that it can say what
// the encoder never would: per channel a constant flag (none here), the fix-up refinement
// (0), per clip a cluster id
// and anchor differences, then per frame a has-fix-ups flag and, when set, per bone with
// dofs a fixed flag and its value differences.
constexpr int kHandWrittenVersion = 2;
struct StreamWriter {
  RangeEncoder enc;
  StreamWriter() {
    std::uint16_t constant[2] = {1024, 1024};  // by kind (translation, rotation), after a 0
    for (bool rotation : {false, false, false, true, true, true, true, true, true, true})  // micro.asf's 10
      enc.encode_bit(constant[rotation ? 1 : 0], 0);
    IntegerContext refinement;
    enc.encode_integer(refinement, 0);  // plain fix-up steps
  }
  IntegerContext cluster, anchor[3];
  std::uint16_t frame_has_fixups[2] = {1024, 1024};
  std::uint16_t bone_fixed[4][2] = {{1024, 1024}, {1024, 1024}, {1024, 1024}, {1024, 1024}};
  std::vector<std::array<IntegerContext, 2>> fixup_value = std::vector<std::array<IntegerContext, 2>>(10);
  void clip(std::int64_t dx) {
    enc.encode_integer(cluster, 0);
    enc.encode_integer(anchor[0], dx);
    enc.encode_integer(anchor[1], 0);
    enc.encode_integer(anchor[2], 0);
  }
  // A frame whose only fix-up is ltibia's one value, `dv` more than the frame before.
  void frame_fixing_ltibia(bool previous_frame_fixed, std::int64_t dv) {
    const int had = previous_frame_fixed ? 1 : 0;
    enc.encode_bit(frame_has_fixups[had], 1);
    enc.encode_bit(bone_fixed[0][0], 0);    // root
    enc.encode_bit(bone_fixed[2][0], 0);    // lfemur (lhipjoint has no dofs: no flag)
    enc.encode_bit(bone_fixed[3][had], 1);  // ltibia
    enc.encode_integer(fixup_value[9][had], dv);  // channel 6 + 3 + 0
  }
};

constexpr std::int64_t kLargest = (std::int64_t(1) << 23) - 1;  // what encode_integer takes

}  // namespace

TEST(Streams, AnchorsSummingPastInt32AreCorruptNotOverflow) {
  // 257 clips each 2^23 - 1 further along: the sum passes 2^31 (signed overflow before).
  MicroMotion s;
  StreamWriter w;
  const int clips = 260;
  for (int c = 0; c < clips; ++c) w.clip(kLargest);
  for (int f = 0; f < clips * 7 + 1; ++f) w.enc.encode_bit(w.frame_has_fixups[0], 0);
  const std::vector<std::uint8_t> bytes = w.enc.finish();
  s.motion.frame_count = clips * 7 + 1;
  ASSERT_EQ(clip_count(s.motion.frame_count, 8), clips);
  try {
    read_motion_stream(bytes, s.codebook, s.motion, kHandWrittenVersion);
    FAIL() << "accepted";
  } catch (const CorruptStreamError& e) {
    EXPECT_NE(std::string(e.what()).find("out of range"), std::string::npos) << e.what();
  }
  // 256 such clips stay in range and read back exactly.
  StreamWriter ok;
  for (int c = 0; c < 256; ++c) ok.clip(kLargest);
  for (int f = 0; f < 256 * 7 + 1; ++f) ok.enc.encode_bit(ok.frame_has_fixups[0], 0);
  s.motion.frame_count = 256 * 7 + 1;
  read_motion_stream(ok.enc.finish(), s.codebook, s.motion, kHandWrittenVersion);
  EXPECT_EQ(s.motion.anchor_q[3 * 255], 256 * kLargest);
}

TEST(Streams, FixupValuesSummingPastInt32AreCorruptNotOverflow) {
  MicroMotion s;
  StreamWriter w;
  w.clip(0);
  const int frames = 8;  // one clip
  for (int f = 0; f < frames; ++f) w.frame_fixing_ltibia(f > 0, f == 0 ? kLargest : kLargest);
  // 8 x (2^23 - 1) fits; make the differences reach past 2^31 over 300 frames instead.
  StreamWriter big;
  const int long_frames = 300 * 7 + 1;
  for (int c = 0; c < 300; ++c) big.clip(0);
  for (int f = 0; f < long_frames; ++f) big.frame_fixing_ltibia(f > 0, kLargest);
  s.motion.frame_count = frames;
  read_motion_stream(w.enc.finish(), s.codebook, s.motion, kHandWrittenVersion);
  ASSERT_EQ(s.motion.fixups.size(), std::size_t(frames));
  EXPECT_EQ(s.motion.fixups.back().delta[0], frames * kLargest);
  s.motion.frame_count = long_frames;
  EXPECT_THROW(read_motion_stream(big.enc.finish(), s.codebook, s.motion, kHandWrittenVersion), CorruptStreamError);
}

TEST(Streams, ConstantsOfAnyMagnitudeWriteAndReadBack) {
  // Found by tests/fuzz (regressions/stream/constant_mantissa_past_uint64.bin): a constant whose
  // shortest text is fixed notation of 21 digits overflowed the decimal's mantissa, and the
  // writer refused the stream the reader had accepted.
  for (const double v : {1.2345678901234568e20, -9.87654321e25, 1e22, 1e300, 5e-324, 0.1, -123.456, 1200.0}) {
    MicroMotion s;
    s.motion.frame_count = 8;  // one clip, one decode run
    s.motion.cluster = {0};
    s.motion.anchor_q = {0, 0, 0};
    s.motion.run_branches.assign(s.motion.skeleton->bones.size(), {});
    const int channels = s.motion.skeleton->channel_count();
    s.motion.constants = {std::vector<std::uint8_t>(channels, 0), std::vector<double>(channels, 0.0)};
    s.motion.constants.fixed[1] = 1;
    s.motion.constants.value[1] = v;
    const std::vector<std::uint8_t> bytes = write_motion_stream(s.motion, s.codebook);
    EncodedMotion back;
    back.skeleton = s.motion.skeleton;
    back.frame_count = 8;
    read_motion_stream(bytes, s.codebook, back);
    ASSERT_TRUE(back.constants.is_fixed(1)) << v;
    EXPECT_EQ(back.constants.value[1], v);
  }
}

TEST(Streams, AFrameCountTheBytesCannotBackAllocatesNothing) {
  // 2^30 frames (the archive reader's limit) from 10 bytes: "truncated", at once. The reader
  // used to size the clip arrays from the frame count first: 2.4 GB for this.
  MicroMotion s;
  s.motion.frame_count = 1 << 30;
  const std::vector<std::uint8_t> bytes(10, 0x5a);
  const auto start = std::chrono::steady_clock::now();
  EXPECT_THROW(read_motion_stream(bytes, s.codebook, s.motion), CorruptStreamError);
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 1.0);
  EXPECT_LT(s.motion.cluster.capacity(), std::size_t(1) << 20);
}

// The encoder holds each finished motion's fix-ups packed (streams.hpp pack_fixups) until the
// write: they must read back exactly, and every reader of the motion must see the same
// fix-ups either way (the segments' bytes, the priors' counts).
TEST(Streams, PackedFixupsReadBackExactly) {
  MicroMotion s;
  EncodedMotion& m = s.motion;
  m.frame_count = 3000;
  std::uint64_t state = 12345;
  auto next = [&state] { return state = state * 6364136223846793005ull + 1442695040888963407ull; };
  const int bones = static_cast<int>(m.skeleton->bones.size());
  for (int f = 0; f < m.frame_count; ++f)
    for (int k = 0; k < bones; ++k) {
      const std::size_t dofs = m.skeleton->bones[k].dofs.size();
      if (dofs == 0 || next() % 3 == 0) continue;  // some frames and bones without one
      FixUp fix{f, k, FixUpDelta(dofs)};
      for (std::size_t d = 0; d < dofs; ++d) {
        const std::uint64_t r = next() >> 33;
        // Mostly small, some zero, now and then one near the coder's limit (2^22).
        fix.delta[d] = r % 5 == 0 ? 0 : r % 97 == 0 ? static_cast<std::int32_t>((r % 2 ? 1 : -1) * (1 << 22))
                                                     : static_cast<std::int32_t>(r % 41) - 20;
      }
      m.fixups.push_back(fix);
    }
  ASSERT_GT(m.fixups.size(), 5000u);
  const std::vector<FixUp> original = m.fixups;
  const std::size_t bytes = fixup_stream_bytes(m, s.codebook);
  const FixupSymbolCounts counts = count_fixup_symbols(m);

  pack_fixups(m);
  EXPECT_TRUE(m.fixups_packed());
  EXPECT_TRUE(m.fixups.empty());
  EXPECT_EQ(m.fixup_count(), original.size());
  EXPECT_LT(m.packed_fixups.size(), original.size() * sizeof(FixUp) / 10) << "packed: a fraction of the records' memory";
  std::vector<FixUp> storage;
  const std::vector<FixUp>& read = fixups_of(m, storage);
  ASSERT_EQ(read.size(), original.size());
  for (std::size_t i = 0; i < read.size(); ++i) {
    ASSERT_EQ(read[i].frame, original[i].frame) << i;
    ASSERT_EQ(read[i].bone, original[i].bone) << i;
    ASSERT_EQ(read[i].delta, original[i].delta) << i;
  }
  EXPECT_EQ(fixup_stream_bytes(m, s.codebook), bytes);
  EXPECT_EQ(count_fixup_symbols(m).counts, counts.counts);

}

// Stream 6 (src/codec/fixup_coding.cpp): fix-ups of every size — zeros, small changes, and
// changes across the whole int32 range (the escape class) — on a skeleton with 6-, 3- and
// 1-dof bones, over three segments, from priors learnt on them: written, read back exactly.
TEST(Streams, FixupsOfEverySizeReadBackExactlyFromTheirPriors) {
  MicroMotion s;
  EncodedMotion& m = s.motion;
  m.frame_count = 2500;
  const int clips = clip_count(m.frame_count, s.codebook.clip_frames);
  m.cluster.assign(clips, 0);
  m.anchor_q.assign(3 * std::size_t(clips), 0);
  m.run_branches.assign(std::size_t((m.frame_count + kDecodeRunFrames - 1) / kDecodeRunFrames) * m.skeleton->bones.size(), {});
  std::uint64_t state = 777;
  auto next = [&state] { return state = state * 6364136223846793005ull + 1442695040888963407ull; };
  const int bones = static_cast<int>(m.skeleton->bones.size());
  std::vector<FixUpDelta> last(bones);
  for (int f = 0; f < m.frame_count; ++f) {
    if (f % 300 > 250) continue;  // frames without any
    for (int k = 0; k < bones; ++k) {
      const std::size_t dofs = m.skeleton->bones[k].dofs.size();
      if (dofs == 0 || next() % 4 == 0) continue;
      FixUp fix{f, k, last[k].size() == dofs ? last[k] : FixUpDelta(dofs)};
      for (std::size_t d = 0; d < dofs; ++d) {
        const std::uint64_t r = next() >> 33;
        if (r % 3 == 0) continue;  // unchanged
        fix.delta[d] = r % 89 == 0   ? (r % 2 ? std::numeric_limits<std::int32_t>::max() : std::numeric_limits<std::int32_t>::min())
                       : r % 13 == 0 ? static_cast<std::int32_t>(r % 100000) - 50000
                                     : static_cast<std::int32_t>(std::clamp<std::int64_t>(
                                           std::int64_t(fix.delta[d]) + static_cast<std::int64_t>(r % 9) - 4,
                                           std::numeric_limits<std::int32_t>::min(), std::numeric_limits<std::int32_t>::max()));
      }
      last[k] = fix.delta;
      m.fixups.push_back(fix);
    }
  }
  ASSERT_GT(m.fixups.size(), 3000u);
  s.codebook.fixup_priors = fixup_priors_from(*m.skeleton, count_fixup_symbols(m));
  ASSERT_TRUE(valid_fixup_priors(*m.skeleton, s.codebook.fixup_priors, kLatestStreamVersion));
  const std::vector<std::uint8_t> bytes = write_motion_stream(m, s.codebook);
  EncodedMotion back;
  back.skeleton = m.skeleton;
  back.frame_count = m.frame_count;
  read_motion_stream(bytes, s.codebook, back);
  ASSERT_EQ(back.fixups.size(), m.fixups.size());
  for (std::size_t i = 0; i < m.fixups.size(); ++i) {
    ASSERT_EQ(back.fixups[i].frame, m.fixups[i].frame) << i;
    ASSERT_EQ(back.fixups[i].bone, m.fixups[i].bone) << i;
    ASSERT_EQ(back.fixups[i].delta, m.fixups[i].delta) << i;
  }
  // Priors of another skeleton (one too few) are refused, not read past.
  Codebook other = s.codebook;
  other.fixup_priors.pop_back();
  EXPECT_THROW(read_motion_stream(bytes, other, back), CorruptStreamError);
  // The model each thread keeps (thread_fixup_model) follows the codebook: even odds, then
  // the learnt priors again, each stream reads back exactly; the refusal above kept nothing.
  Codebook even = s.codebook;
  even.fixup_priors.clear();
  const std::vector<std::uint8_t> even_bytes = write_motion_stream(m, even);
  ASSERT_NE(even_bytes, bytes);
  for (const auto& [codebook, stream] : {std::pair{&even, &even_bytes}, std::pair{&s.codebook, &bytes}, std::pair{&even, &even_bytes}}) {
    EncodedMotion again;
    again.skeleton = m.skeleton;
    again.frame_count = m.frame_count;
    read_motion_stream(*stream, *codebook, again);
    ASSERT_EQ(again.fixups.size(), m.fixups.size());
    for (std::size_t i = 0; i < m.fixups.size(); ++i) ASSERT_EQ(again.fixups[i].delta, m.fixups[i].delta) << i;
  }
}

// Format 6 stores each prior as its step up from the one before (docs/FORMAT.md): the steps
// read back to the same priors, and steps no encoder writes are refused.
TEST(Streams, StoredFixupPriorsReadBackAndBadStepsAreRefused) {
  MicroMotion s;
  // Priors learnt from some made-up fix-ups of the root (6 dofs).
  s.motion.frame_count = 64;
  for (int f = 0; f < 64; ++f) s.motion.fixups.push_back({f, 0, FixUpDelta(std::vector<std::int32_t>{f % 3, 0, -f % 5, 1, 0, f % 7})});
  const std::vector<std::uint16_t> priors = fixup_priors_from(*s.motion.skeleton, count_fixup_symbols(s.motion));
  const std::vector<std::int16_t> stored = stored_fixup_priors(*s.motion.skeleton, priors);
  std::vector<std::uint16_t> back;
  ASSERT_TRUE(fixup_priors_from_stored(*s.motion.skeleton, stored, back));
  EXPECT_EQ(back, priors);
  std::vector<std::int16_t> negative = stored, too_much = stored, short_by_one = stored;
  negative[1] = -1;
  too_much[0] = 300;  // more than the 255 steps a distribution has
  short_by_one.pop_back();
  EXPECT_FALSE(fixup_priors_from_stored(*s.motion.skeleton, negative, back));
  EXPECT_FALSE(fixup_priors_from_stored(*s.motion.skeleton, too_much, back));
  EXPECT_FALSE(fixup_priors_from_stored(*s.motion.skeleton, short_by_one, back));
}
