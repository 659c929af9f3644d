// The whole codec on real CMU motions: every motion decodes within the tolerance (docs/METHOD.md
// §6.1 metric), through the entropy-coded motion bytes, identically at 1 and 2 threads.
#include <gtest/gtest.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include "codec/decoder.hpp"
#include "codec/encoder.hpp"
#include "codec/error_metric.hpp"
#include "codec/streams.hpp"
#include "mocap/bvh.hpp"
#include "mocap/channel_solver.hpp"
#include "mocap/error.hpp"
#include "mocap/motion_io.hpp"
#include "test_support.hpp"

using namespace mocapz;
using namespace mocapz::codec;

namespace {
std::vector<NamedMotion> load_folder(const std::string& folder, const std::string& only = "") {
  const Discovery d = discover_motions({folder});
  std::vector<NamedMotion> out;
  SkeletonCache cache;
  for (const MotionSource& s : d.sources)
    if (only.empty() || s.name.find(only) != std::string::npos) out.push_back({s.name, load_motion(s, {}, cache)});
  return out;
}

std::vector<std::vector<std::uint8_t>> all_streams(const EncodedDatabase& db) {
  std::vector<std::vector<std::uint8_t>> out;
  for (const Codebook& c : db.codebooks)
    for (const ClusterModel& m : c.clusters) {
      for (const auto* q : {&m.mean_q, &m.basis_q})
        out.emplace_back(reinterpret_cast<const std::uint8_t*>(q->data()),
                         reinterpret_cast<const std::uint8_t*>(q->data() + q->size()));
    }
  for (const EncodedMotion& m : db.motions) out.push_back(write_motion_stream(m, db.codebooks[m.codebook]));
  return out;
}
}  // namespace

TEST(Codec, EveryCmuMotionDecodesWithinTheToleranceThroughItsBytes) {
  MOCAPZ_REQUIRE_SHARED_DATA();
  std::vector<NamedMotion> motions = load_folder(test::shared_data_dir() + "/cmu");
  ASSERT_EQ(motions.size(), 36u);
  motions = test::data_subset(std::move(motions));
  const CodecSettings settings;  // defaults: max joint error <= 1 cm
  EncodeReport report;
  const EncodedDatabase db = encode_database(motions, settings, &report);
  EXPECT_EQ(report.frames_over_tolerance, 0);
  ASSERT_EQ(db.codebooks.size(), 1u);  // one topology

  const Codebook& codebook = db.codebooks[0];
  std::vector<ErrorStats> stats(motions.size());
  tbb::parallel_for(std::size_t(0), motions.size(), [&](std::size_t i) {
    EncodedMotion m = db.motions[i];
    read_motion_stream(write_motion_stream(db.motions[i], db.codebooks[0]), codebook, m);
    EXPECT_EQ(m.coefficients, db.motions[i].coefficients);
    EXPECT_EQ(m.anchor_q, db.motions[i].anchor_q);
    EXPECT_EQ(m.fixups.size(), db.motions[i].fixup_count());
    EXPECT_TRUE(db.motions[i].fixups_packed()) << "the encoder packs each motion's fix-ups as it finishes";
    const Motion decoded = decode_motion(settings, codebook, m);
    ErrorAccumulator error;
    error.add_motion(motions[i].motion, decoded);
    stats[i] = error.stats();
  });
  for (std::size_t i = 0; i < motions.size(); ++i) {
    EXPECT_LE(stats[i].max_cm, settings.tolerance_cm) << motions[i].name;
    EXPECT_GT(stats[i].rms_cm, 0.0) << motions[i].name;  // it is lossy: a zero means nothing was measured
    EXPECT_LE(stats[i].p99_cm, stats[i].max_cm);
  }
}

TEST(Codec, ArchiveBytesAreIdenticalAtOneAndTwoThreads) {
  MOCAPZ_REQUIRE_SHARED_DATA();
  const std::vector<NamedMotion> motions = load_folder(test::shared_data_dir() + "/cmu", "/07_0");
  ASSERT_GE(motions.size(), 5u);
  CodecSettings settings;
  settings.clusters = 3;  // exercise K-means with more than one cluster
  std::vector<std::vector<std::uint8_t>> one, two;
  {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 1);
    one = all_streams(encode_database(motions, settings));
  }
  {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 2);
    two = all_streams(encode_database(motions, settings));
  }
  EXPECT_EQ(one, two);
}

TEST(Codec, ToleranceIsHonouredAtOtherSettings) {
  MOCAPZ_REQUIRE_SHARED_DATA();
  const std::vector<NamedMotion> motions = load_folder(test::shared_data_dir() + "/cmu", "/49_0");
  ASSERT_EQ(motions.size(), 1u);  // 49_08: cartwheels
  for (double tolerance : {0.5, 2.0}) {
    CodecSettings settings;
    settings.tolerance_cm = tolerance;
    settings.clip_frames = 8;
    const EncodedDatabase db = encode_database(motions, settings);
    ErrorAccumulator error;
    error.add_motion(motions[0].motion, decode_motion(settings, db.codebooks[0], db.motions[0]));
    EXPECT_LE(error.stats().max_cm, tolerance) << tolerance;
  }
}

TEST(Codec, CorruptStreamsAreRejectedNotMisread) {
  MOCAPZ_REQUIRE_SHARED_DATA();
  const std::vector<NamedMotion> motions = load_folder(test::shared_data_dir() + "/cmu", "/09_06");
  const CodecSettings settings;
  const EncodedDatabase db = encode_database(motions, settings);
  std::vector<std::uint8_t> bytes = write_motion_stream(db.motions[0], db.codebooks[0]);
  bytes.resize(bytes.size() / 2);
  EncodedMotion m = db.motions[0];
  EXPECT_THROW(read_motion_stream(bytes, db.codebooks[0], m), CorruptStreamError);
}

TEST(CodecSettings, ValidateNamesTheKeyAndHashIsStable) {
  CodecSettings s;
  EXPECT_EQ(s.validate(), "");
  EXPECT_EQ(s.hash(), CodecSettings().hash());
  s.clip_frames = 3;
  EXPECT_NE(s.validate().find("clip_frames = 3: expected a value in [4, 64]"), std::string::npos) << s.validate();
  CodecSettings t;
  EXPECT_EQ(t.set("tolerance_cm", "0.5"), "");
  EXPECT_NE(t.hash(), CodecSettings().hash());
  EXPECT_NE(t.set("tolerance", "1").find("unknown setting 'tolerance'"), std::string::npos);
  EXPECT_NE(t.set("clusters", "2.5").find("expected an integer"), std::string::npos);
}

TEST(ErrorMetric, RmsP99AndMaxOfKnownErrors) {
  ErrorAccumulator a, b;
  for (int i = 1; i <= 100; ++i) (i <= 50 ? a : b).add_error(i * 0.01, i, 0);  // 0.01 … 1.00 cm
  a.merge(b);
  const ErrorStats s = a.stats();
  EXPECT_EQ(s.samples, 100);
  EXPECT_NEAR(s.max_cm, 1.0, 1e-12);
  EXPECT_EQ(s.worst_frame, 100);
  EXPECT_NEAR(s.p99_cm, 0.99, 0.0011);
  double squares = 0;
  for (int i = 1; i <= 100; ++i) squares += (i * 0.01) * (i * 0.01);
  EXPECT_NEAR(s.rms_cm, std::sqrt(squares / 100), 1e-12);
  ErrorAccumulator nan;
  nan.add_error(std::nan(""));
  EXPECT_GT(nan.stats().max_cm, 1e100);  // a NaN decode is never hidden
}

TEST(Codec, DecodeRunsStartOnTheOriginalsBranchAndStayContinuous) {
  // Format 3 decodes runs of kDecodeRunFrames on their own, each turned onto its stored branch:
  // the first frame must be the branch and turns nearest to the original's, every other frame
  // (run starts included) the branch nearest to the frame before, and no join may jump more
  // than the decoded motion does inside a run (or the original anywhere). 09_06 (a run) and subject 135's martial arts turn through ±180° and pass near
  // gimbal lock (where the originals themselves flip by ~180°).
  MOCAPZ_REQUIRE_SHARED_DATA();
  std::vector<NamedMotion> motions = load_folder(test::shared_data_dir() + "/cmu", "/135_0");
  for (NamedMotion& m : load_folder(test::shared_data_dir() + "/cmu", "/09_06")) motions.push_back(std::move(m));
  ASSERT_GE(motions.size(), 5u);
  const CodecSettings settings;
  const EncodedDatabase db = encode_database(motions, settings);
  int joins = 0, stored = 0;
  auto is_identity = [](const std::vector<EulerContinuation>& b) {
    for (const EulerContinuation& e : b)
      if (e.flip || e.turns[0] != 0 || e.turns[1] != 0 || e.turns[2] != 0) return false;
    return true;
  };
  for (std::size_t i = 0; i < motions.size(); ++i) {
    const Motion& original = motions[i].motion;
    const EncodedMotion& encoded = db.motions[i];
    const std::vector<double> v = decode_channels(settings, db.codebooks[encoded.codebook], encoded);
    const ChannelSolver solver(*original.skeleton, AngleMath::Portable);
    const std::uint8_t* fixed = encoded.constants.any() ? encoded.constants.fixed.data() : nullptr;
    const int channels = original.channel_count();
    std::vector<EulerContinuation> branch(solver.bone_count());
    for (const EulerContinuation& e : encoded.run_branches) stored += e.flip || e.turns[0] != 0 || e.turns[1] != 0 || e.turns[2] != 0;
    double worst_join = 0, worst_inside = 0, worst_original = 0;
    for (int f = 1; f < original.frame_count; ++f)
      for (int c = 0; c < channels; ++c)
        worst_original = std::max(worst_original, std::abs(original.frame(f)[c] - original.frame(f - 1)[c]));
    for (int f = 0; f < original.frame_count; ++f) {
      const double* frame = v.data() + std::size_t(f) * channels;
      const double* previous = frame - channels;
      solver.nearest_branches(f == 0 ? original.frame(0) : previous, frame, fixed, branch.data());
      ASSERT_TRUE(is_identity(branch)) << motions[i].name << " frame " << f;
      if (f == 0) continue;
      double step = 0;
      for (int c = 0; c < channels; ++c) step = std::max(step, std::abs(frame[c] - previous[c]));
      if (f % kDecodeRunFrames == 0)
        ++joins, worst_join = std::max(worst_join, step);
      else
        worst_inside = std::max(worst_inside, step);
    }
    // (Near gimbal lock the original itself flips by ~180° from one frame to the next: a join
    // at such a frame may jump as far as the original does.)
    EXPECT_LE(worst_join, std::max(worst_inside, worst_original)) << motions[i].name;
  }
  EXPECT_GT(joins, 50);
  EXPECT_GT(stored, 0);  // some runs are off the canonical branch: the test sees them
}

TEST(Codec, AJointOutOfRangeIsAFormatLimitNamingFramesNotAnInternalError) {
  // tests/fixtures/bvh/unusual.bvh (a parser fixture) puts its root 10^300 cm up in its last
  // frame: the clip stage must refuse the motion (the job then reports it and goes on), where
  // the infinities used to reach K-means' contract check (exit 1, the whole job lost).
  const Motion m = read_bvh(test::fixtures_dir() + "/bvh/unusual.bvh");
  try {
    (void)build_clip_block(m, CodecSettings{});
    FAIL() << "accepted";
  } catch (const FormatLimitError& e) {
    EXPECT_NE(std::string(e.what()).find("frames 0..2"), std::string::npos) << e.what();
  }
}
