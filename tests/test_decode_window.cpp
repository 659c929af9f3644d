// Format 3's decoder (docs/FORMAT.md): a frame window decodes only the runs that hold it and
// gives the very numbers of the whole decode; the portable trigonometry it uses instead of libm
// is as accurate as portable_trig.hpp says.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <numbers>
#include <random>

#include "codec/basis_product.hpp"
#include "codec/decoder.hpp"
#include "codec/encoder.hpp"
#include "codec/streams.hpp"
#include "mocap/motion_io.hpp"
#include "mocap/portable_trig.hpp"
#include "test_support.hpp"

using namespace mocapz;
using namespace mocapz::codec;

namespace {

// Units in the last place between `got` and `want` (long double), in units of want's ulp.
double ulps(double got, long double want) {
  const double w = static_cast<double>(want);
  const double ulp = std::nextafter(std::fabs(w), INFINITY) - std::fabs(w);
  return static_cast<double>(std::fabs(static_cast<long double>(got) - want) / ulp);
}

NamedMotion load(const std::string& path) {
  const Discovery d = discover_motions({path});
  SkeletonCache cache;
  EXPECT_EQ(d.sources.size(), 1u) << path;
  return {d.sources.at(0).name, load_motion(d.sources.at(0), {}, cache)};
}

// An AMC (relative to the shared data's cmu/) and a BVH (cmu-bvh/) encoded together.
struct AmcAndBvh {
  std::vector<NamedMotion> motions;
  CodecSettings settings;
  EncodedDatabase db;
  AmcAndBvh(const std::string& amc, const std::string& bvh) {
    // Appended, not `a + "lit" + b`: GCC 12's -Warray-bounds misfires on that here.
    for (const auto& [folder, file] : {std::pair{"/cmu/", &amc}, std::pair{"/cmu-bvh/", &bvh}}) {
      std::string path = test::shared_data_dir();
      path.append(folder).append(*file);
      motions.push_back(load(path));
    }
    db = encode_database(motions, settings);
  }
  // f(name, motion, its codebook) for each motion.
  template <typename F>
  void each(F&& f) const {
    for (std::size_t i = 0; i < motions.size(); ++i) f(motions[i].name, db.motions[i], db.codebooks[db.motions[i].codebook]);
  }
};

// CMU martial arts (AMC, 4,000 frames, fix-ups, turns through ±180°) and a CMU BVH, encoded
// once for the tests that use them.
const AmcAndBvh& martial_arts_and_bvh() {
  static const AmcAndBvh both("135/135_06.amc", "02/02_01.bvh");
  return both;
}

}  // namespace

TEST(PortableTrig, Atan2WithinTwoUlpAsinThree) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::uniform_int_distribution<int> exponent(-30, 30);
  double worst_atan2 = 0, worst_asin = 0;
  for (int i = 0; i < 1'000'000; ++i) {
    const double y = std::ldexp(unit(rng), exponent(rng)), x = std::ldexp(unit(rng), exponent(rng));
    worst_atan2 = std::max(worst_atan2, ulps(portable::atan2(y, x), std::atan2(static_cast<long double>(y), static_cast<long double>(x))));
    const double s = unit(rng);
    worst_asin = std::max(worst_asin, ulps(portable::asin(s), std::asin(static_cast<long double>(s))));
  }
  EXPECT_LE(worst_atan2, 2.0);
  EXPECT_LE(worst_asin, 3.0);
  EXPECT_EQ(portable::atan2(0.0, 0.0), 0.0);
  EXPECT_EQ(portable::atan2(0.0, -1.0), std::numbers::pi);
  EXPECT_EQ(portable::atan2(-1.0, 0.0), -std::numbers::pi / 2);
  EXPECT_EQ(portable::asin(1.0), std::numbers::pi / 2);
}

TEST(PortableTrig, SinCosOfDegreesWithin2e16AndExactAtQuarterTurns) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> degrees(-2000.0, 2000.0);
  double worst = 0;
  for (int i = 0; i < 1'000'000; ++i) {
    const double d = degrees(rng);
    double s, c;
    portable::sincos_degrees(d, s, c);
    // The reference reduces in degrees too (exactly), so only the polynomials are measured.
    const long double r = (static_cast<long double>(d) - 360.0L * std::nearbyint(d / 360.0)) * std::numbers::pi_v<long double> / 180.0L;
    worst = std::max({worst, static_cast<double>(std::fabs(s - std::sin(r))), static_cast<double>(std::fabs(c - std::cos(r)))});
  }
  EXPECT_LE(worst, 2e-16);
  for (int q = -8; q <= 8; ++q) {
    double s, c;
    portable::sincos_degrees(90.0 * q, s, c);
    const int m = ((q % 4) + 4) % 4;
    EXPECT_EQ(s, m == 1 ? 1.0 : m == 3 ? -1.0 : 0.0) << q;
    EXPECT_EQ(c, m == 0 ? 1.0 : m == 2 ? -1.0 : 0.0) << q;
  }
}

TEST(DecodeWindow, AnyWindowIsTheWholeDecodesFramesBitForBit) {
  // Windows inside one run, across run and clip boundaries, at both ends, single frames and
  // the whole motion.
  MOCAPZ_REQUIRE_SHARED_DATA();
  const CodecSettings& settings = martial_arts_and_bvh().settings;
  martial_arts_and_bvh().each([&](const std::string& name, const EncodedMotion& m, const Codebook& cb) {
    ASSERT_EQ(m.stream_version, kLatestStreamVersion);
    const Motion whole = decode_motion(settings, cb, m);
    const int frames = whole.frame_count, channels = whole.channel_count();
    ASSERT_GT(frames, 3 * kDecodeRunFrames) << name;
    const FrameWindow windows[] = {{0, 1},       {0, frames},  {frames - 1, 1}, {5, 10},  {kDecodeRunFrames - 3, 7},
                                   {kDecodeRunFrames, 1}, {100, 100}, {frames - 70, 70}, {11, 12}, {22, 1}};
    for (const FrameWindow w : windows) {
      const Motion part = decode_motion(settings, cb, m, w);
      ASSERT_EQ(part.frame_count, w.count);
      EXPECT_EQ(part.first_frame_number, whole.first_frame_number + w.first);
      ASSERT_EQ(part.values.size(), std::size_t(w.count) * channels);
      EXPECT_EQ(0, std::memcmp(part.values.data(), whole.values.data() + std::size_t(w.first) * channels,
                               part.values.size() * sizeof(double)))
          << name << " frames " << w.first << "+" << w.count;
    }
  });
}

TEST(DecodeWindow, AWindowReadsOnlyItsFixupSegmentsAndDecodesTheSameBits) {
  // Format 5's stream: read with a window, only the fix-up segments (kFixupSegmentFrames) that
  // hold it are decoded, and the window's frames are the whole decode's, bit for bit.
  MOCAPZ_REQUIRE_SHARED_DATA();
  const auto& [motions, settings, db] = martial_arts_and_bvh();
  const EncodedMotion& m = db.motions[0];  // the 4,000-frame AMC
  const Codebook& cb = db.codebooks[m.codebook];
  ASSERT_GT(m.frame_count, 3 * kFixupSegmentFrames);
  ASSERT_FALSE(cb.fixup_priors.empty());
  const std::vector<std::uint8_t> bytes = write_motion_stream(m, cb);
  EncodedMotion whole = m;
  read_motion_stream(bytes, cb, whole);
  ASSERT_EQ(whole.fixups.size(), m.fixup_count());
  const Motion all = decode_motion(settings, cb, whole);
  const int channels = all.channel_count();
  const FrameWindow windows[] = {{0, 1}, {kFixupSegmentFrames - 50, 100}, {2 * kFixupSegmentFrames + 7, 100},
                                 {m.frame_count - 100, 100}, {kFixupSegmentFrames, kFixupSegmentFrames}};
  for (const FrameWindow w : windows) {
    EncodedMotion part = m;
    read_motion_stream(bytes, cb, part, kLatestStreamVersion, &w);
    EXPECT_LT(part.fixups.size(), whole.fixups.size()) << "frames " << w.first << "+" << w.count;
    for (const FixUp& f : part.fixups) {
      ASSERT_GE(f.frame, w.first / kFixupSegmentFrames * kFixupSegmentFrames);
      ASSERT_LT(f.frame, (w.first + w.count + kFixupSegmentFrames - 1) / kFixupSegmentFrames * kFixupSegmentFrames);
    }
    const Motion window = decode_motion(settings, cb, part, w);
    ASSERT_EQ(window.values.size(), std::size_t(w.count) * channels);
    EXPECT_EQ(0, std::memcmp(window.values.data(), all.values.data() + std::size_t(w.first) * channels,
                             window.values.size() * sizeof(double)))
        << "frames " << w.first << "+" << w.count;
  }
}

TEST(DecodeWindow, CodedFixupsAddedAsReadAreTheRecordsBitForBit) {
  // What the archive reader decodes with (FixupReading::Coded: each segment read and added to
  // the channels at once, no records kept) against the records read and then applied: the
  // same bits for the whole motion and for windows within, across and at the ends of the
  // segments; a damaged segment is refused when it is applied.
  MOCAPZ_REQUIRE_SHARED_DATA();
  const CodecSettings& settings = martial_arts_and_bvh().settings;
  martial_arts_and_bvh().each([&](const std::string& name, const EncodedMotion& m, const Codebook& cb) {
    ASSERT_GT(m.fixup_count(), 0u) << name;
    const std::vector<std::uint8_t> bytes = write_motion_stream(m, cb);
    EncodedMotion records = m, coded = m;
    read_motion_stream(bytes, cb, records);
    read_motion_stream(bytes, cb, coded, kLatestStreamVersion, nullptr, FixupReading::Coded);
    EXPECT_TRUE(coded.fixups.empty());
    ASSERT_EQ(coded.coded_fixup_offset.size(), std::size_t((m.frame_count + kFixupSegmentFrames - 1) / kFixupSegmentFrames) + 1);
    const int frames = m.frame_count, channels = m.skeleton->channel_count();
    const FrameWindow windows[] = {{0, frames}, {0, 1}, {kFixupSegmentFrames - 50, 100}, {frames - 100, 100},
                                   {frames / 2, 1}, {kFixupSegmentFrames, std::min(frames - kFixupSegmentFrames, 64)}};
    for (FrameWindow w : windows) {
      if (w.first < 0 || w.first + w.count > frames || w.count <= 0) continue;
      const Motion a = decode_motion(settings, cb, records, w), b = decode_motion(settings, cb, coded, w);
      ASSERT_EQ(a.values.size(), std::size_t(w.count) * channels);
      ASSERT_EQ(b.values.size(), a.values.size());
      EXPECT_EQ(0, std::memcmp(a.values.data(), b.values.data(), a.values.size() * sizeof(double)))
          << name << " frames " << w.first << "+" << w.count;
    }
    EncodedMotion damaged = coded;  // the first segment cut short
    damaged.coded_fixups.resize(damaged.coded_fixup_offset[1] / 2);
    for (std::size_t s = 1; s < damaged.coded_fixup_offset.size(); ++s) damaged.coded_fixup_offset[s] = damaged.coded_fixups.size();
    EXPECT_THROW(decode_motion(settings, cb, damaged), CorruptStreamError) << name;
  });
}

TEST(DecodeSimd, EverySimdTargetDecodesTheSameBits) {
  // The basis product is exact integers (basis_product.hpp) and the fix-up reader's lanes are
  // integers too (rans.hpp): forcing each target this machine has must give the same decode,
  // bit for bit, for an AMC and a BVH motion, its fix-ups read from the stream both ways.
  MOCAPZ_REQUIRE_SHARED_DATA();
  const AmcAndBvh both("07/07_01.amc", "02/02_01.bvh");
  const auto& [motions, settings, db] = both;
  const std::vector<SimdTarget> targets = available_simd_targets();
  ASSERT_GE(targets.size(), 1u);
  for (std::size_t i = 0; i < motions.size(); ++i) {
    const EncodedMotion& m = db.motions[i];
    const Codebook& cb = db.codebooks[m.codebook];
    ASSERT_GT(m.fixup_count(), 0u) << motions[i].name;
    const std::vector<std::uint8_t> bytes = write_motion_stream(m, cb);
    std::vector<double> reference;
    for (const SimdTarget target : targets) {
      const ForcedSimdTarget forced(target);
      EncodedMotion records = m, coded = m;
      read_motion_stream(bytes, cb, records);
      read_motion_stream(bytes, cb, coded, kLatestStreamVersion, nullptr, FixupReading::Coded);
      const std::vector<double> v = decode_motion(settings, cb, coded).values;
      EXPECT_EQ(decode_motion(settings, cb, records).values, v) << motions[i].name << " on " << simd_target_name(target);
      if (reference.empty()) {
        reference = v;
        continue;
      }
      ASSERT_EQ(v.size(), reference.size());
      for (std::size_t j = 0, shown = 0; j < v.size() && shown < 8; ++j)
        if (std::memcmp(&v[j], &reference[j], sizeof(double)) != 0)
          ++shown, ADD_FAILURE() << "value " << j << " (frame " << j / m.skeleton->channel_count() << ", channel "
                                 << j % m.skeleton->channel_count() << "): " << v[j] << " vs " << reference[j];
      EXPECT_EQ(0, std::memcmp(v.data(), reference.data(), v.size() * sizeof(double)))
          << motions[i].name << " on " << simd_target_name(target);
    }
  }
}

TEST(DecodeSimd, BasisProductIsExactOnEveryTargetIncludingWideSums) {
  // Random int16 bases and coefficients, against int64 sums; coefficients past int16 (the
  // int64 path) too.
  std::mt19937 rng(5);
  for (const int components : {1, 2, 7, 64, 213}) {
    const int D = 61;  // not a multiple of the panel height
    std::uniform_int_distribution<int> basis_value(-2048, 2047);
    std::vector<std::int16_t> basis(std::size_t(D) * components);
    for (std::int16_t& b : basis) b = static_cast<std::int16_t>(basis_value(rng));
    const BasisPanels panels(basis.data(), D, components);
    for (const int limit : {300, 40000}) {
      std::uniform_int_distribution<int> coefficient(-limit, limit);
      std::vector<std::vector<std::int32_t>> q(4, std::vector<std::int32_t>(components));
      for (auto& clip : q)
        for (std::int32_t& v : clip) v = coefficient(rng);
      std::vector<std::vector<std::int64_t>> want(4, std::vector<std::int64_t>(D, 0));
      for (int c = 0; c < 4; ++c)
        for (int d = 0; d < D; ++d)
          for (int j = 0; j < components; ++j) want[c][d] += std::int64_t(basis[std::size_t(j) * D + d]) * q[c][j];
      for (const SimdTarget target : available_simd_targets()) {
        const ForcedSimdTarget forced(target);
        std::vector<std::vector<std::int64_t>> got(4, std::vector<std::int64_t>(D, -1));
        const std::int32_t* in[4] = {q[0].data(), q[1].data(), q[2].data(), q[3].data()};
        std::int64_t* out[4] = {got[0].data(), got[1].data(), got[2].data(), got[3].data()};
        std::vector<std::int32_t> scratch;
        for (int count = 1; count <= 4; ++count) {
          panels.multiply(in, count, out, scratch);
          for (int c = 0; c < count; ++c) EXPECT_EQ(got[c], want[c]) << simd_target_name(target) << " p=" << components << " limit " << limit;
        }
      }
    }
  }
}

// The reader's check on decoded values (archive_reader.cpp): every NaN and infinity counted,
// no finite value (the largest, the smallest normal and subnormal, zeros of both signs), on
// every SIMD target this machine has.
TEST(DecodeCheck, CountNonFiniteCountsEveryNanAndInfinityAndNoFiniteValue) {
  for (const codec::SimdTarget target : codec::available_simd_targets()) {
    SCOPED_TRACE(codec::simd_target_name(target));
    const codec::ForcedSimdTarget forced(target);
    const double inf = std::numeric_limits<double>::infinity(), nan = std::numeric_limits<double>::quiet_NaN();
    const std::vector<double> finite = {0.0, -0.0, 1.0, -2.5, std::numeric_limits<double>::max(),
                                        -std::numeric_limits<double>::max(), std::numeric_limits<double>::min(),
                                        std::numeric_limits<double>::denorm_min(), 1e308, -1e-308};
    EXPECT_EQ(codec::count_non_finite(finite), 0u);
    std::vector<double> mixed = finite;
    mixed.insert(mixed.begin() + 3, {inf, -inf, nan, -nan, std::numeric_limits<double>::signaling_NaN(),
                                     std::bit_cast<double>(0x7ff0000000000001ULL), std::bit_cast<double>(0xfff8000000000000ULL)});
    EXPECT_EQ(codec::count_non_finite(mixed), 7u);
    for (std::size_t i = 0; i < 67; ++i) {  // one bad value anywhere in a vector of any length
      std::vector<double> v(67, 1.0);
      v[i] = nan;
      EXPECT_EQ(codec::count_non_finite(v), 1u) << i;
    }
  }
}
