// Components chosen by bytes (codec/component_choice.cpp, docs/CODEC.md): on real CMU motions,
// in both layouts (ASF/AMC and the BVH conversion), the choice follows the bytes — none at a
// tight tolerance, the fitted model at a loose one on a set of similar motions (walks) —, the kept archive honours the tolerance
// when decoded, and the choice and streams are the same at one and two threads.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <set>

#include "codec/basis_coding.hpp"
#include "codec/decoder.hpp"
#include "codec/encoder.hpp"
#include "codec/error_metric.hpp"
#include "codec/streams.hpp"
#include "mocap/motion_io.hpp"
#include "test_support.hpp"

using namespace mocapz;
using namespace mocapz::codec;

namespace {

std::vector<NamedMotion> load(const std::string& folder, std::size_t at_most) {
  const Discovery d = discover_motions({test::shared_data_dir() + folder});
  std::vector<NamedMotion> out;
  SkeletonCache cache;
  for (const MotionSource& s : d.sources)
    if (out.size() < at_most) out.push_back({s.name, load_motion(s, {}, cache)});
  return out;
}

struct Encoded {
  EncodedDatabase db;
  EncodeReport report;
};

Encoded encode(const std::vector<NamedMotion>& motions, double tolerance_cm, int threads = 2) {
  CodecSettings settings;
  settings.tolerance_cm = tolerance_cm;
  settings.components_by_bytes = 1;
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
  Encoded e;
  e.db = encode_database(motions, settings, &e.report);
  return e;
}

int components(const Codebook& cb) {
  int p = 0;
  for (const ClusterModel& m : cb.clusters) p += m.components;
  return p;
}

// What the two choices change: the bases and the motion streams.
std::size_t stored_bytes(const EncodedDatabase& db) {
  std::size_t bytes = 0;
  for (const Codebook& cb : db.codebooks)
    for (const ClusterModel& m : cb.clusters) bytes += write_basis_stream(m, cb.dimension(), cb.rows_per_clip()).size();
  for (const EncodedMotion& m : db.motions) bytes += write_motion_stream(m, db.codebooks[m.codebook]).size();
  return bytes;
}

// Every motion decoded (the decoder's own path) against its original, FK in cm.
double max_decoded_error(const std::vector<NamedMotion>& motions, const EncodedDatabase& db) {
  ErrorAccumulator error;
  for (std::size_t i = 0; i < motions.size(); ++i) {
    const EncodedMotion& m = db.motions[i];
    error.add_motion(motions[i].motion, decode_motion(db.settings, db.codebooks[m.codebook], m));
  }
  return error.stats().max_cm;
}

void check_follows_the_bytes(const std::vector<NamedMotion>& motions, double loose_cm) {
  const Encoded tight = encode(motions, 0.1);
  ASSERT_EQ(tight.report.component_choice.size(), 1u);
  const ComponentChoice& t = tight.report.component_choice[0];
  ASSERT_TRUE(t.tried);
  EXPECT_GT(t.sample_frames, 0);
  EXPECT_LE(t.sample_frames, t.frames);
  // At 0.1 cm the fix-ups carry the motion whatever the model: the basis does not pay.
  EXPECT_TRUE(t.none) << t.fitted_bytes << " vs " << t.none_bytes;
  EXPECT_LT(t.none_bytes, t.fitted_bytes);
  EXPECT_EQ(components(tight.db.codebooks[0]), 0);
  EXPECT_LE(max_decoded_error(motions, tight.db), 0.1);
  // And the estimate was right: the fitted model's archive, made for real, is bigger.
  CodecSettings fitted;
  fitted.tolerance_cm = 0.1;
  fitted.components_by_bytes = 0;
  EXPECT_LT(stored_bytes(tight.db), stored_bytes(encode_database(motions, fitted)));

  const Encoded loose = encode(motions, loose_cm);
  const ComponentChoice& l = loose.report.component_choice.at(0);
  ASSERT_TRUE(l.tried);
  EXPECT_FALSE(l.none) << l.fitted_bytes << " vs " << l.none_bytes;
  EXPECT_GT(components(loose.db.codebooks[0]), 0);
  EXPECT_LE(max_decoded_error(motions, loose.db), loose_cm);
}

}  // namespace

TEST(ComponentChoice, FollowsTheBytesOnAsfAmc) {
  MOCAPZ_REQUIRE_SHARED_DATA();
  check_follows_the_bytes(load("/cmu/07", 6), 2.0);
}

TEST(ComponentChoice, FollowsTheBytesOnBvh) {
  MOCAPZ_REQUIRE_SHARED_DATA();
  // Measured: on the BVH conversion of the same walks the basis pays only from a looser
  // tolerance (or more motions: 6 walks at 2 cm keep none).
  check_follows_the_bytes(load("/cmu-bvh/07", 12), 4.0);
}

TEST(ComponentChoice, SameChoiceAndStreamsAtOneAndTwoThreads) {
  MOCAPZ_REQUIRE_SHARED_DATA();
  const std::vector<NamedMotion> motions = load("/cmu/07", 3);
  const Encoded one = encode(motions, 0.5, 1), two = encode(motions, 0.5, 2);
  ASSERT_TRUE(one.report.component_choice.at(0).tried);
  EXPECT_EQ(one.report.component_choice[0].fitted_bytes, two.report.component_choice[0].fitted_bytes);
  EXPECT_EQ(one.report.component_choice[0].none_bytes, two.report.component_choice[0].none_bytes);
  ASSERT_EQ(one.db.motions.size(), two.db.motions.size());
  for (std::size_t i = 0; i < one.db.motions.size(); ++i)
    EXPECT_EQ(write_motion_stream(one.db.motions[i], one.db.codebooks[0]),
              write_motion_stream(two.db.motions[i], two.db.codebooks[0]));
}

TEST(ComponentChoice, OnByDefaultOffWhenAskedAndWithFixedComponents) {
  MOCAPZ_REQUIRE_SHARED_DATA();
  const std::vector<NamedMotion> motions = load("/cmu/07", 1);
  EncodeReport report;
  CodecSettings settings;
  settings.tolerance_cm = 0.1;
  encode_database(motions, settings, &report);
  EXPECT_TRUE(report.component_choice.at(0).tried);
  settings.components_by_bytes = 0;
  encode_database(motions, settings, &report);
  EXPECT_FALSE(report.component_choice.at(0).tried);
  settings.components_by_bytes = 1;
  settings.fixed_components = 5;
  const EncodedDatabase db = encode_database(motions, settings, &report);
  EXPECT_FALSE(report.component_choice.at(0).tried);
  EXPECT_EQ(components(db.codebooks[0]), 5);
}

// Without components every bone of every frame is corrected, and the rounding of a chain
// piles up at its end (fingers, wrists, toes) a few percent past the tolerance; the finder
// aims and steps those points in (fixups.cpp) rather than leaving the frame out, which would
// refine the steps of the whole motion. Measured: 5 of these 6 walks refined before, 1 after.
TEST(ComponentChoice, ChainEndsAreBroughtInAtThePlainSteps) {
  MOCAPZ_REQUIRE_SHARED_DATA();
  const std::vector<NamedMotion> motions = load("/cmu/07", 6);
  CodecSettings settings;
  settings.components_by_bytes = 1;
  settings.fixup_step_fraction = 0.5;
  EncodeReport report;
  const EncodedDatabase db = encode_database(motions, settings, &report);
  ASSERT_TRUE(report.component_choice.at(0).none);
  int refined = 0;
  for (const EncodedMotion& m : db.motions) refined += m.fixup_refinement > 0;
  EXPECT_LE(refined, 1);
  EXPECT_LE(max_decoded_error(motions, db), settings.tolerance_cm);
}

// K chosen by bytes (setting clusters_by_bytes): on six walks, with the rows-per-dimension
// gate lowered so that K = 2, 4 and 8 are fitted too, the kept model is the smallest
// estimate of all those tried, the codebook has that K, every joint decodes within the
// tolerance, and the choice and streams are the same at one and two threads. At the default
// gate a set this small fits K = clusters alone.
TEST(ComponentChoice, ClustersChosenByBytesKeepTheSmallestEstimate) {
  MOCAPZ_REQUIRE_SHARED_DATA();
  const std::vector<NamedMotion> motions = load("/cmu/07", 6);
  auto encode_k = [&](int threads, double rows_per_dimension) {
    CodecSettings settings;
    settings.tolerance_cm = 1.0;
    settings.clusters_by_bytes = rows_per_dimension;
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
    Encoded e;
    e.db = encode_database(motions, settings, &e.report);
    return e;
  };
  const Encoded one = encode_k(1, 0.02), two = encode_k(2, 0.02);
  const ComponentChoice& c = one.report.component_choice.at(0);
  ASSERT_TRUE(c.tried);
  std::set<int> tried;
  for (const ModelEstimate& m : c.models) tried.insert(m.clusters);
  EXPECT_EQ(tried, (std::set<int>{1, 2, 4, 8}));
  const auto smallest = std::min_element(c.models.begin(), c.models.end(),
                                         [](const ModelEstimate& a, const ModelEstimate& b) { return a.bytes < b.bytes; });
  EXPECT_EQ(c.clusters, smallest->clusters);
  EXPECT_EQ(c.none, smallest->none);
  EXPECT_EQ(static_cast<int>(one.db.codebooks[0].clusters.size()), c.clusters);
  EXPECT_LE(max_decoded_error(motions, one.db), one.db.settings.tolerance_cm);
  const ComponentChoice& d = two.report.component_choice.at(0);
  ASSERT_EQ(c.models.size(), d.models.size());
  for (std::size_t i = 0; i < c.models.size(); ++i) EXPECT_EQ(c.models[i].bytes, d.models[i].bytes) << i;
  ASSERT_EQ(one.db.motions.size(), two.db.motions.size());
  for (std::size_t i = 0; i < one.db.motions.size(); ++i) {
    EXPECT_EQ(one.db.motions[i].cluster, two.db.motions[i].cluster);
    EXPECT_EQ(write_motion_stream(one.db.motions[i], one.db.codebooks[0]),
              write_motion_stream(two.db.motions[i], two.db.codebooks[0]));
  }
  const Encoded gated = encode_k(2, CodecSettings{}.clusters_by_bytes);
  for (const ModelEstimate& m : gated.report.component_choice.at(0).models) EXPECT_EQ(m.clusters, 1);
}
