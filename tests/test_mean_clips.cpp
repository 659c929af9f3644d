// Format 5's decoder (docs/FORMAT.md "Format 5"): a frame whose covering clips all lack
// coefficients is its cluster's mean clip (the later clip's, at a shared boundary), solved once,
// with the rigid bone (the root, or the hips under a dummy root) solved again under the clip's
// anchor. That rests on the solve commuting with a rigid move of the whole pose but for that
// bone's channels; checked here against solving those very markers frame by frame, on CMU
// motions, every exporter layout and random skeletons: the joints must be where the frame's own
// solve puts them (to rounding). Motions where no bone takes the move alone are solved frame by
// frame, from markers by the same rule.
#include <gtest/gtest.h>


#include "codec/bezier.hpp"
#include "codec/clips.hpp"
#include "codec/decoder.hpp"
#include "codec/encoder.hpp"
#include "codec/error_metric.hpp"
#include "codec/markers.hpp"
#include "layout_motions.hpp"
#include "mocap/amc.hpp"
#include "mocap/asf.hpp"
#include "mocap/bvh.hpp"
#include "mocap/rotation.hpp"
#include "test_support.hpp"

using namespace mocapz;
using namespace mocapz::codec;

namespace {

struct Tally {
  int reused = 0;    // motions whose decode took frames from a solved mean clip
  int unmoved = 0;   // motions no bone of which can take the move alone: every frame solved
  int below_root = 0;  // motions whose rigid bone is below a dummy root
  int encoded = 0;
};

// Per clip: all its coefficients 0.
std::vector<char> mean_only_clips(const Codebook& cb, const EncodedMotion& m) {
  std::vector<char> mean_only(m.clip_count(), 1);
  for (int c = 0, q = 0; c < m.clip_count(); ++c)
    for (int j = 0; j < cb.clusters[m.cluster[c]].components; ++j) mean_only[c] = mean_only[c] && m.coefficients[q++] == 0;
  return mean_only;
}

// Frame f's markers by format 5's rule for a frame whose covering clips are all mean-only:
// the later clip's mean clip at the frame's t, moved by that clip's anchor.
std::vector<Eigen::Vector3d> mean_clip_markers(const CodecSettings& settings, const Codebook& cb, const EncodedMotion& m,
                                               int f, int markers) {
  const int L = cb.clip_frames, clip = std::min(f / (L - 1), m.clip_count() - 1), t = f - clip * (L - 1);
  const ClusterModel& cl = cb.clusters[m.cluster[clip]];
  const BezierFit bezier(L);
  const ClipAnchor anchor = clip_anchor(settings, m, clip);
  const Eigen::Matrix3d turn = axis_rotation(1, anchor.yaw_deg, AngleMath::Portable);
  std::vector<Eigen::Vector3d> out(markers);
  for (int k = 0; k < markers; ++k) {
    Eigen::Vector3d p = Eigen::Vector3d::Zero();
    for (int a = 0; a < 3; ++a)
      for (int r = 0; r < (cb.bezier ? 4 : 1); ++r) {
        const int row = cb.bezier ? r : t;
        const double weight = cb.bezier ? bezier.basis()(t, r) : 1.0;
        p[a] += weight * cl.mean_q[std::size_t(row) * 3 * markers + 3 * k + a] * cb.mean_step_cm;
      }
    out[k] = turn * p + Eigen::Vector3d(anchor.x_cm, 0, anchor.z_cm);
  }
  return out;
}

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
  ASSERT_GE(m.stream_version, 5);  // stream 5 brought the rule; 6 keeps it
  const MarkerLayout layout(m.skeleton, cb.marker_offset_cm, &m.constants);
  Motion decoded = decode_motion(settings, cb, m);
  decoded.values = decode_channels(settings, cb, m);  // before fix-ups
  tally.unmoved += layout.rigid_bone() < 0;  // solved frame by frame, the markers by the same rule
  // Every frame whose clips are all mean-only, solved on its own from its markers.
  const std::vector<char> mean_only = mean_only_clips(cb, m);
  const int L = cb.clip_frames, channels = decoded.channel_count();
  Motion own = decoded;
  int reused = 0;
  for (int f = 0; f < m.frame_count; ++f) {
    const int clip = std::min(f / (L - 1), m.clip_count() - 1);
    const bool shared = f > 0 && f % (L - 1) == 0 && f / (L - 1) < m.clip_count();
    if (!mean_only[clip] || (shared && !mean_only[clip - 1])) continue;
    const std::vector<Eigen::Vector3d> markers = mean_clip_markers(settings, cb, m, f, layout.marker_count());
    layout.channels_from_markers(markers.data(), own.values.data() + std::size_t(f) * channels);
    ++reused;
  }
  if (reused == 0) return;
  ErrorAccumulator apart;
  apart.add_motion(own, decoded);
  EXPECT_LE(apart.stats().max_cm, 1e-6) << name << ": frame " << apart.stats().worst_frame << ", point "
                                        << apart.stats().worst_bone;
  tally.reused += layout.rigid_bone() >= 0;
  tally.below_root += layout.rigid_bone() > 0;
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
  const int tried = test::for_each_layout_motion(
      [&](const std::string& name, const Motion& motion) { expect_mean_clips_solve_as_every_frame(name, motion, layouts); });
  EXPECT_EQ(layouts.encoded, tried);
  // A root that only turns, the body's translation on its child: no bone takes the move alone.
  EXPECT_GE(layouts.unmoved, 1);
  // A dummy root (MotionBuilder) and Mixamo's armature: the hips take it.
  EXPECT_GE(layouts.below_root, 2);
  EXPECT_GE(layouts.reused, tried - 2) << "the other layouts must reuse mean clips, or the test checks little";
  Tally random;
  test::for_each_random_motion(
      20, [&](const std::string& name, const Motion& motion) { expect_mean_clips_solve_as_every_frame(name, motion, random); });
  EXPECT_GE(random.reused, 5);
  EXPECT_GE(random.encoded, 36);
}
