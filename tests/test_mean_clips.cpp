// Format 5's decoder (docs/FORMAT.md "Format 5"): a frame that a clip without coefficients
// covers alone is its cluster's mean clip, solved once, with the root solved again under the
// clip's anchor. That rests on the solve commuting with a rigid move of the whole pose but
// for the root's channels; checked here against format 4's full solve of every frame, on CMU
// motions, every exporter layout and random skeletons: the joints must be where the full solve
// puts them (to rounding), and motions whose root cannot take the move alone must decode to
// format 4's bits.
#include <gtest/gtest.h>

#include <cstring>

#include "asf_layouts.hpp"
#include "bvh_layouts.hpp"
#include "codec/decoder.hpp"
#include "codec/encoder.hpp"
#include "codec/error_metric.hpp"
#include "codec/markers.hpp"
#include "mocap/amc.hpp"
#include "mocap/asf.hpp"
#include "mocap/bvh.hpp"
#include "random_motion.hpp"
#include "test_support.hpp"

using namespace mocapz;
using namespace mocapz::codec;

namespace {

struct Tally {
  int reused = 0;    // motions whose decode took frames from a solved mean clip
  int unmoved = 0;   // motions whose root cannot take the move: format 4's bits
  int encoded = 0;
};

void expect_mean_clips_solve_as_every_frame(const std::string& name, const Motion& motion, Tally& tally) {
  const CodecSettings settings;
  EncodedDatabase db;
  try {
    db = encode_database({{name, motion}}, settings);
  } catch (const std::exception&) {
    return;  // a motion the format cannot hold (reported by the job)
  }
  if (db.motions.empty()) return;
  ++tally.encoded;
  const EncodedMotion& m = db.motions[0];
  const Codebook& cb = db.codebooks[m.codebook];
  ASSERT_EQ(m.stream_version, 5);
  EncodedMotion full = m;  // the same stream decoded by format 4's rules: every frame solved
  full.stream_version = 4;
  const Motion reused = decode_motion(settings, cb, m), solved = decode_motion(settings, cb, full);
  const MarkerLayout layout(m.skeleton, cb.marker_offset_cm, &m.constants);
  int mean_only = 0;
  for (int c = 0, q = 0; c < m.clip_count(); ++c) {
    const int p = cb.clusters[m.cluster[c]].components;
    bool zero = true;
    for (int j = 0; j < p; ++j) zero = zero && m.coefficients[q + j] == 0;
    mean_only += zero;
    q += p;
  }
  if (!layout.root_takes_rigid_moves() || mean_only == 0) {
    ASSERT_EQ(reused.values.size(), solved.values.size());
    EXPECT_EQ(0, std::memcmp(reused.values.data(), solved.values.data(), reused.values.size() * sizeof(double))) << name;
    tally.unmoved += !layout.root_takes_rigid_moves();
    return;
  }
  ErrorAccumulator apart;
  apart.add_motion(solved, reused);
  EXPECT_LE(apart.stats().max_cm, 1e-6) << name << ": frame " << apart.stats().worst_frame << ", point "
                                        << apart.stats().worst_bone;
  ++tally.reused;
}

}  // namespace

TEST(MeanClips, CmuMotionsDecodeTheirMeanOnlyClipsAsTheFullSolve) {
  MOCAPZ_REQUIRE_SHARED_DATA();
  const std::string dir = test::shared_data_dir();
  Tally tally;
  auto skeleton = std::make_shared<const Skeleton>(read_asf(dir + "/cmu/135/135.asf"));
  expect_mean_clips_solve_as_every_frame("135_06", read_amc(dir + "/cmu/135/135_06.amc", skeleton, 120.0), tally);
  expect_mean_clips_solve_as_every_frame("02_01", read_bvh(dir + "/cmu-bvh/02/02_01.bvh"), tally);
  EXPECT_EQ(tally.reused, 2) << "both motions must hold clips without coefficients, or the test checks little";
}

TEST(MeanClips, EveryExporterLayoutAndRandomSkeletonDecodesAsTheFullSolve) {
  MOCAPZ_REQUIRE_SHARED_DATA();
  Tally layouts;
  const Motion bvh_source = test::first_frames(read_bvh(test::shared_data_dir() + "/cmu-bvh/02/02_01.bvh"), 150);
  int tried = 0;
  for (const test::BvhLayout& l : test::bvh_layouts(bvh_source)) {
    BvhOptions o;
    o.cm_per_unit = l.cm_per_unit;
    expect_mean_clips_solve_as_every_frame(l.name, parse_bvh(l.text, l.name + ".bvh", o), layouts);
    ++tried;
  }
  const std::string dir = test::shared_data_dir() + "/cmu/01";
  auto cmu = std::make_shared<const Skeleton>(read_asf(dir + "/01.asf"));
  const Motion amc_source = test::first_frames(read_amc(dir + "/01_01.amc", cmu, 120.0), 150);
  for (const test::AsfLayout& l : test::asf_layouts(amc_source)) {
    auto skeleton = std::make_shared<const Skeleton>(parse_asf(l.asf, l.name + ".asf"));
    expect_mean_clips_solve_as_every_frame(l.name, parse_amc(l.amc, l.name + "_01.amc", skeleton, 120.0), layouts);
    ++tried;
  }
  EXPECT_EQ(layouts.encoded, tried);
  // A dummy root, a root that only turns, Mixamo's armature: the root cannot take the move.
  EXPECT_GE(layouts.unmoved, 2);
  EXPECT_GE(layouts.reused, tried - 4) << "the other layouts must reuse mean clips, or the test checks little";
  Tally random;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    const test::RandomMotion bvh = test::random_bvh(seed);
    BvhOptions o;
    o.cm_per_unit = bvh.cm_per_unit;
    expect_mean_clips_solve_as_every_frame("random bvh " + bvh.description, parse_bvh(bvh.text, "random.bvh", o), random);
    const test::RandomMotion amc = test::random_asf_amc(seed);
    auto skeleton = std::make_shared<const Skeleton>(parse_asf(amc.asf, "random.asf"));
    expect_mean_clips_solve_as_every_frame("random asf " + amc.description,
                                           parse_amc(amc.text, "random.amc", skeleton, amc.fps), random);
  }
  EXPECT_GE(random.reused, 5);
  EXPECT_GE(random.encoded, 36);
}
