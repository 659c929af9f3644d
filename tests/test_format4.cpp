// Format 4's coding (docs/FORMAT.md): range-coded bases with per-component shifts
// (codec/basis_coding.hpp) and coefficients coded as the change from the previous clip's
// (streams.cpp), on hand-made values of every edge, and on the shared CMU motions through the
// encoder (the choices it makes are the ones the format can carry).
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <random>
#include <stdexcept>

#include "codec/basis_coding.hpp"
#include "codec/basis_product.hpp"
#include "codec/decoder.hpp"
#include "codec/encoder.hpp"
#include "codec/model.hpp"
#include "codec/streams.hpp"
#include "mocap/asf.hpp"
#include "mocap/error.hpp"
#include "mocap/motion_io.hpp"
#include "test_support.hpp"

using namespace mocapz;
using namespace mocapz::codec;

namespace {

// p components of `rows` rows × width entries at `bits`: component j shifted by j mod (bits−1),
// entries random multiples of 2^shift within ±(2^(bits−1) − 1), the extremes included.
ClusterModel random_basis(int p, int rows, int width, int bits, std::uint32_t seed) {
  std::mt19937 rng(seed);
  ClusterModel m;
  m.components = p;
  const int D = rows * width;
  for (int j = 0; j < p; ++j) {
    const int shift = j % (bits - 1);
    m.basis_shift.push_back(static_cast<std::uint8_t>(shift));
    const std::int32_t limit = ((1 << (bits - 1)) - 1) >> shift;
    std::uniform_int_distribution<std::int32_t> value(-limit, limit);
    for (int i = 0; i < D; ++i) {
      const std::int32_t v = i == 0 ? limit : i == 1 ? -limit : value(rng);
      m.basis_q.push_back(v * (1 << shift));
    }
  }
  return m;
}

std::vector<std::int16_t> read_back(const std::vector<std::uint8_t>& bytes, const ClusterModel& m, int D, int rows,
                                    int bits, int streams = kBasisStreams) {
  return read_basis_stream(bytes.data(), bytes.size(), m.components, D, rows, m.basis_shift.data(), bits, streams);
}

}  // namespace

TEST(BasisCoding, EveryShiftAndLayoutReadsBackExactly) {
  // Formats 4–6 (one stream) and 7 (kBasisStreams), with component counts that leave every
  // size of last group of streams.
  for (const int streams : {1, kBasisStreams})
    for (const int bits : {6, 12, 16})
      for (const int rows : {4, 12})
        for (const int extra : {0, 1, 2, 3, 4}) {
          const int width = 3 * 5;
          const ClusterModel m = random_basis(bits + extra, rows, width, bits, 7u * bits + rows + 101u * extra);
          const std::vector<std::uint8_t> bytes = write_basis_stream(m, rows * width, rows, streams);
          const std::vector<std::int16_t> back = read_back(bytes, m, rows * width, rows, bits, streams);
          ASSERT_EQ(back.size(), m.basis_q.size());
          for (std::size_t i = 0; i < back.size(); ++i)
            ASSERT_EQ(back[i], m.basis_q[i]) << "streams " << streams << " bits " << bits << " entry " << i;
        }
}

// read_basis_panels, compiled for each SIMD target, puts every entry where the product's
// panels want it (the panels a basis_q makes) and refuses a truncated stream, on every target.
TEST(BasisCoding, PanelsReadTheSameOnEveryTarget) {
  for (const int streams : {1, kBasisStreams})
    for (const int components : {1, 2, 5, 16}) {
      const int rows = 4, width = 3 * 7, bits = 12, D = rows * width;
      const ClusterModel m = random_basis(components, rows, width, bits, 31u * components + streams);
      const std::vector<std::uint8_t> bytes = write_basis_stream(m, D, rows, streams);
      const std::vector<std::int16_t> basis(m.basis_q.begin(), m.basis_q.end());
      BasisPanels want(basis.data(), D, components);
      for (const SimdTarget target : available_simd_targets()) {
        const ForcedSimdTarget forced(target);
        BasisPanels got = read_basis_panels(bytes.data(), bytes.size(), components, D, rows, m.basis_shift.data(), bits, streams);
        ASSERT_EQ(got.bytes(), want.bytes());
        EXPECT_EQ(0, std::memcmp(got.entries(), want.entries(), want.bytes()))
            << simd_target_name(target) << ", " << components << " components, " << streams << " streams";
        EXPECT_THROW(read_basis_panels(bytes.data(), bytes.size() / 2, components, D, rows, m.basis_shift.data(), bits, streams),
                     CorruptStreamError)
            << simd_target_name(target);
      }
    }
}

TEST(BasisCoding, AClusterWithoutComponentsStoresNothingInFormat7) {
  ClusterModel none;
  none.components = 0;
  EXPECT_TRUE(write_basis_stream(none, 48, 4).empty());
  EXPECT_EQ(write_basis_stream(none, 48, 4, 1).size(), 9u * 18);  // formats 4–6: the header alone
  EXPECT_TRUE(read_back({}, none, 48, 4, 12).empty());
  EXPECT_THROW(read_back({0}, none, 48, 4, 12), CorruptStreamError);
}

TEST(BasisCoding, OneStreamIsFormat4sLayout) {
  // Format 7's streams hold the same codes as format 4's one stream, regrouped: the same
  // header, and the entries' bits only moved (their total within the streams' byte padding
  // and lengths).
  const int rows = 4, width = 21, bits = 12;
  const ClusterModel m = random_basis(9, rows, width, bits, 5);
  const std::vector<std::uint8_t> one = write_basis_stream(m, rows * width, rows, 1);
  const std::vector<std::uint8_t> four = write_basis_stream(m, rows * width, rows, kBasisStreams);
  const std::size_t header = 9 * 18;
  EXPECT_TRUE(std::equal(one.begin(), one.begin() + header, four.begin()));
  EXPECT_LE(four.size(), one.size() + 4 * (kBasisStreams - 1) + kBasisStreams);
  EXPECT_GE(four.size(), one.size() + 4 * (kBasisStreams - 1) - 1);
}

TEST(BasisCoding, SmoothRowsCostLessThanRoughOnes) {
  // Why rows are coded as changes: a component that varies little from control point to
  // control point (as real ones do) takes fewer bytes than the same values shuffled.
  ClusterModel smooth;
  smooth.components = 1;
  smooth.basis_shift = {0};
  const int width = 90;
  for (int r = 0; r < 4; ++r)
    for (int i = 0; i < width; ++i) smooth.basis_q.push_back((i * 37 % 201 - 100) * 10 + r);
  ClusterModel rough = smooth;
  std::mt19937 rng(3);
  std::shuffle(rough.basis_q.begin(), rough.basis_q.end(), rng);
  EXPECT_LT(write_basis_stream(smooth, 4 * width, 4).size() * 2, write_basis_stream(rough, 4 * width, 4).size());
}

TEST(BasisCoding, TruncatedOrOutOfRangeIsCorruptNeverTrusted) {
  const int rows = 4, width = 12, bits = 12;
  const ClusterModel m = random_basis(5, rows, width, bits, 11);
  const std::vector<std::uint8_t> bytes = write_basis_stream(m, rows * width, rows);
  const std::vector<std::uint8_t> cut(bytes.begin(), bytes.begin() + bytes.size() / 2);
  EXPECT_THROW(read_back(cut, m, rows * width, rows, bits), CorruptStreamError);
  const std::vector<std::uint8_t> one = write_basis_stream(m, rows * width, rows, 1);
  EXPECT_THROW(read_back(std::vector<std::uint8_t>(one.begin(), one.begin() + one.size() / 2), m, rows * width, rows, bits, 1),
               CorruptStreamError);
  // Format 7: a stream's length past the bytes there, or one that leaves the next streams short.
  const std::size_t lengths = 9 * 18;
  std::vector<std::uint8_t> too_long = bytes;
  too_long[lengths + 3] = 0x7f;
  EXPECT_THROW(read_back(too_long, m, rows * width, rows, bits), CorruptStreamError);
  std::vector<std::uint8_t> shifted = bytes;
  shifted[lengths] = static_cast<std::uint8_t>(shifted[lengths] + 6);
  EXPECT_THROW(read_back(shifted, m, rows * width, rows, bits), CorruptStreamError);
  EXPECT_THROW(read_back(std::vector<std::uint8_t>(bytes.begin(), bytes.begin() + lengths + 5), m, rows * width, rows, bits),
               CorruptStreamError);
  // Code lengths that are no prefix code (four codes of one bit), or a code that none is.
  std::vector<std::uint8_t> not_prefix = bytes;
  not_prefix[0] = not_prefix[1] = 0x11;
  EXPECT_THROW(read_back(not_prefix, m, rows * width, rows, bits), CorruptStreamError);
  std::vector<std::uint8_t> lengths_too_long = bytes;
  lengths_too_long[0] = 0xF0;  // symbol 0's code 15 bits long: past the decoder's 12
  EXPECT_THROW(read_back(lengths_too_long, m, rows * width, rows, bits), CorruptStreamError);
  // The same values read with larger shifts leave the basis range.
  ClusterModel wider = m;
  for (auto& s : wider.basis_shift) s = static_cast<std::uint8_t>(bits - 2);
  EXPECT_THROW(read_back(bytes, wider, rows * width, rows, bits), CorruptStreamError);
  ClusterModel past = m;
  past.basis_shift[0] = static_cast<std::uint8_t>(bits - 1);
  EXPECT_THROW(read_back(bytes, past, rows * width, rows, bits), CorruptStreamError);
  // An entry that is not a multiple of its shift cannot be written.
  ClusterModel odd = m;
  odd.basis_q[std::size_t(rows * width) + 3] += 1;  // component 1 has shift 1
  EXPECT_THROW(write_basis_stream(odd, rows * width, rows), ContractViolation);
}

namespace {
// micro.asf's motion in clips of 8 frames with two clusters of three components each.
struct TwoClusterMotion {
  Codebook codebook;
  EncodedMotion motion;
  explicit TwoClusterMotion(const std::vector<std::int32_t>& clusters) {
    motion.skeleton = std::make_shared<Skeleton>(read_asf(test::fixtures_dir() + "/asf_amc/micro.asf"));
    codebook.reference = motion.skeleton;
    codebook.clip_frames = 8;
    codebook.clusters.resize(2);
    for (ClusterModel& c : codebook.clusters) c.components = 3;
    motion.cluster = clusters;
    motion.frame_count = 1 + 7 * static_cast<int>(clusters.size());
    motion.anchor_q.assign(3 * clusters.size(), 0);
    const int runs = (motion.frame_count + kDecodeRunFrames - 1) / kDecodeRunFrames;
    motion.run_branches.assign(std::size_t(runs) * motion.skeleton->bones.size(), {});
  }
  std::vector<std::int32_t> read_coefficients(const std::vector<std::uint8_t>& bytes) const {
    EncodedMotion back;
    back.skeleton = motion.skeleton;
    back.frame_count = motion.frame_count;
    read_motion_stream(bytes, codebook, back);
    return back.coefficients;
  }
};
}  // namespace

TEST(Streams, PredictedCoefficientsReadBackAcrossClusterChanges) {
  // Clusters change mid-motion (a clip after another cluster's is coded as it is), values at
  // the encoder's limit ±(2^22 − 1) next to each other (a change of 2^23 − 2).
  TwoClusterMotion s({0, 0, 1, 1, 1, 0, 1, 0, 0});
  s.codebook.clusters[0].predicted = {1, 0, 1};
  s.codebook.clusters[1].predicted = {1, 1, 1};
  constexpr std::int32_t kLimit = (1 << 22) - 1;
  std::mt19937 rng(5);
  std::uniform_int_distribution<std::int32_t> value(-2000, 2000);
  for (std::size_t c = 0; c < s.motion.cluster.size(); ++c)
    for (int j = 0; j < 3; ++j) s.motion.coefficients.push_back(value(rng));
  s.motion.coefficients[0] = kLimit;
  s.motion.coefficients[3] = -kLimit;
  s.motion.coefficients[6 * 3 + 2] = -kLimit;
  s.motion.coefficients[7 * 3 + 2] = kLimit;
  EXPECT_EQ(s.read_coefficients(write_motion_stream(s.motion, s.codebook)), s.motion.coefficients);
  s.codebook.clusters[0].predicted.clear();  // none predicted: the same values
  EXPECT_EQ(s.read_coefficients(write_motion_stream(s.motion, s.codebook)), s.motion.coefficients);
}

TEST(Streams, PredictionMakesSlowCoefficientsCheaper) {
  TwoClusterMotion s(std::vector<std::int32_t>(200, 0));
  std::int32_t walk[3] = {500, -300, 80};
  std::mt19937 rng(9);
  std::uniform_int_distribution<std::int32_t> step(-2, 2);
  for (int c = 0; c < 200; ++c)
    for (int j = 0; j < 3; ++j) s.motion.coefficients.push_back(walk[j] += step(rng));
  s.codebook.clusters[0].predicted = {0, 0, 0};
  const std::size_t plain = write_motion_stream(s.motion, s.codebook).size();
  s.codebook.clusters[0].predicted = {1, 1, 1};
  const std::vector<std::uint8_t> predicted = write_motion_stream(s.motion, s.codebook);
  EXPECT_LT(predicted.size() * 2, plain);
  EXPECT_EQ(s.read_coefficients(predicted), s.motion.coefficients);
}

TEST(Encoder, ChoosesShiftsAndPredictionsTheFormatCarries) {
  MOCAPZ_REQUIRE_SHARED_DATA();
  std::vector<NamedMotion> motions;
  const Discovery found = discover_motions({test::shared_data_dir() + "/cmu/07"});
  SkeletonCache cache;
  for (const MotionSource& source : found.sources) motions.push_back({source.name, load_motion(source, {}, cache)});
  ASSERT_GE(motions.size(), 2u);
  CodecSettings settings;
  settings.clusters = 2;
  settings.components_by_bytes = 0;  // the fitted bases, whatever their bytes say
  const EncodedDatabase db = encode_database(motions, settings);
  int shifted = 0, predicted = 0, components = 0;
  for (const Codebook& cb : db.codebooks)
    for (const ClusterModel& m : cb.clusters) {
      ASSERT_EQ(m.basis_shift.size(), std::size_t(m.components));
      ASSERT_EQ(m.predicted.size(), std::size_t(m.components));
      const int D = cb.dimension();
      for (int j = 0; j < m.components; ++j) {
        ASSERT_LE(m.basis_shift[j], settings.basis_bits - 2);
        for (int i = 0; i < D; ++i) ASSERT_EQ(m.basis_q[std::size_t(j) * D + i] % (1 << m.basis_shift[j]), 0);
        shifted += m.basis_shift[j] > 0;
        predicted += m.predicted[j];
        ++components;
      }
      // What the archive stores reads back as the encoder's basis.
      const std::vector<std::int16_t> back = read_basis_stream(
          write_basis_stream(m, D, cb.rows_per_clip()).data(), write_basis_stream(m, D, cb.rows_per_clip()).size(),
          m.components, D, cb.rows_per_clip(), m.basis_shift.data(), cb.basis_bits, kBasisStreams);
      ASSERT_TRUE(std::equal(back.begin(), back.end(), m.basis_q.begin()));
    }
  // Real bases: the small components lose bits, the leading ones' coefficients are predicted
  // (consecutive clips are close), and neither holds for every component.
  EXPECT_GT(shifted, 0);
  EXPECT_LT(shifted, components);
  EXPECT_GT(predicted, 0);
  EXPECT_LT(predicted, components);
  for (const EncodedMotion& m : db.motions) {
    EncodedMotion back;
    back.skeleton = m.skeleton;
    back.frame_count = m.frame_count;
    read_motion_stream(write_motion_stream(m, db.codebooks[m.codebook]), db.codebooks[m.codebook], back);
    EXPECT_EQ(back.coefficients, m.coefficients) << m.name;
    EXPECT_EQ(back.cluster, m.cluster) << m.name;
  }
}
