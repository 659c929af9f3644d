// ASF bones that translate (`tx ty tz`) or change length (`l`), issue 12: the shared CMU motion
// with such dofs added (tests/asf_layouts.hpp). At zero they must not move a joint; moving,
// the decoder must be exact on exact markers, conversion to BVH must keep every point, and
// the real job must bring every joint point (starts of translating bones included) back
// within the tolerance.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "archive/archive.hpp"
#include "asf_layouts.hpp"
#include "bvh_layouts.hpp"
#include "codec/error_metric.hpp"
#include "codec/markers.hpp"
#include "mocap/amc.hpp"
#include "mocap/asf.hpp"
#include "mocap/bvh.hpp"
#include "mocap/convert.hpp"
#include "mocap/fk.hpp"
#include "pipeline/database_job.hpp"
#include "test_support.hpp"

using namespace mocapz;
namespace fs = std::filesystem;

namespace {

const Motion& source_motion() {
  static const Motion m = [] {
    const std::string dir = test::shared_data_dir() + "/cmu/01";
    auto sk = std::make_shared<const Skeleton>(read_asf(dir + "/01.asf"));
    return test::first_frames(read_amc(dir + "/01_01.amc", sk, 120.0), 240);
  }();
  return m;
}

const std::vector<test::AsfLayout>& layouts() {
  static const std::vector<test::AsfLayout> l = test::asf_layouts(source_motion());
  return l;
}

Motion parse_layout(const test::AsfLayout& l) {
  auto sk = std::make_shared<const Skeleton>(parse_asf(l.asf, l.name + ".asf"));
  return parse_amc(l.amc, l.name + "_01.amc", sk, 120.0);
}

double worst_distance(const std::vector<Eigen::Vector3d>& a, const std::vector<Eigen::Vector3d>& b) {
  double worst = 0;
  for (std::size_t i = 0; i < a.size(); ++i) worst = std::max(worst, (a[i] - b[i]).norm());
  return worst;
}

}  // namespace

TEST(AsfLayouts, AddedDofsAtZeroKeepEveryJointExactly) {
  MOCAPZ_REQUIRE_SHARED_DATA();
  const Motion& src = source_motion();
  const Motion m = parse_layout(layouts()[0]);
  ASSERT_TRUE(layouts()[0].same_motion);
  const Skeleton& s = *m.skeleton;
  const int n = static_cast<int>(s.bones.size()), points = joint_point_count(s);
  EXPECT_EQ(points, n + 4);  // lowerback, head, lhipjoint, ltibia have a start point of their own
  EXPECT_EQ(joint_point_name(s, start_points(s)[s.find_bone("head")]), "head start");
  const std::vector<Eigen::Vector3d> expected = joint_positions(src), got = joint_positions(m);
  const std::vector<int> start = start_points(s);
  for (int f = 0; f < m.frame_count; ++f)
    for (int k = 0; k < n; ++k) {
      ASSERT_EQ(got[std::size_t(f) * points + k], expected[std::size_t(f) * n + k]) << s.bones[k].name << " frame " << f;
      if (start[k] >= 0) {  // zero translation: the start is the parent's end
        ASSERT_EQ(got[std::size_t(f) * points + start[k]], expected[std::size_t(f) * n + s.bones[k].parent]);
      }
    }
}

TEST(AsfLayouts, TranslationAndLengthDofsSurviveTheText) {
  MOCAPZ_REQUIRE_SHARED_DATA();
  for (const test::AsfLayout& l : layouts()) {
    SCOPED_TRACE(l.name);
    const Motion m = parse_layout(l);
    const Skeleton again = parse_asf(write_asf(*m.skeleton), "again.asf");
    ASSERT_EQ(again.bones.size(), m.skeleton->bones.size());
    for (std::size_t k = 0; k < again.bones.size(); ++k) EXPECT_EQ(again.bones[k].dofs, m.skeleton->bones[k].dofs);
    const int k = m.skeleton->find_bone("ltibia");
    EXPECT_EQ(m.skeleton->bones[k].dofs.front(), l.same_motion ? Channel::Tz : Channel::L);
    const Motion back = parse_amc(write_amc(m), "again.amc", m.skeleton, 120.0);
    EXPECT_EQ(back.values, m.values);
  }
}

TEST(AsfLayouts, MovingTranslationsAndLengthsMoveTheJoints) {
  MOCAPZ_REQUIRE_SHARED_DATA();
  const Motion m = parse_layout(layouts()[1]);
  const Skeleton& s = *m.skeleton;
  const int points = joint_point_count(s);
  const std::vector<Eigen::Vector3d> p = joint_positions(m);
  // lclavicle slides: its start leaves its parent's end (thorax) by up to 0.5·√3 units.
  const int clavicle = s.find_bone("lclavicle"), thorax = s.bones[clavicle].parent;
  double slide = 0;
  for (int f = 0; f < m.frame_count; ++f)
    slide = std::max(slide, (p[std::size_t(f) * points + start_points(s)[clavicle]] - p[std::size_t(f) * points + thorax]).norm());
  EXPECT_GT(slide, 0.3 * s.cm_per_unit);
  EXPECT_LT(slide, 0.5 * std::sqrt(3.0) * s.cm_per_unit + 1e-9);
  // lhumerus stretches along its direction: its length is length + l.
  const int humerus = s.find_bone("lhumerus"), radius_start = humerus;  // its end
  for (int f = 0; f < m.frame_count; f += 37) {
    const double l = m.frame(f)[s.channel_offsets()[humerus] + 3];
    const double length = (p[std::size_t(f) * points + radius_start] - p[std::size_t(f) * points + s.bones[humerus].parent]).norm();
    EXPECT_NEAR(length, (s.bones[humerus].length + l) * s.cm_per_unit, 1e-9);
  }
}

TEST(AsfLayouts, DecoderIsExactOnExactMarkers) {
  MOCAPZ_REQUIRE_SHARED_DATA();
  for (const test::AsfLayout& l : layouts()) {
    SCOPED_TRACE(l.name);
    const Motion m = parse_layout(l);
    for (bool use_constants : {false, true}) {
      const codec::ConstantChannels constants = codec::find_constant_channels(m);
      const codec::MarkerLayout layout(m.skeleton, 10.0, use_constants ? &constants : nullptr);
      ForwardKinematics fk(*m.skeleton);
      std::vector<Eigen::Vector3d> markers(layout.marker_count());
      Motion decoded = m;
      Pose pose;
      codec::MarkerLayout::Tracker tracker;
      for (int f = 0; f < m.frame_count; ++f) {
        fk.compute(m.frame(f), pose);
        layout.markers_from_pose(pose, markers.data());
        layout.channels_from_markers(markers.data(), decoded.frame(f), f > 0 ? decoded.frame(f - 1) : nullptr, &tracker);
      }
      EXPECT_LT(worst_distance(joint_positions(m), joint_positions(decoded)), 1e-6) << "constants " << use_constants;
    }
  }
}

TEST(AsfLayouts, ConvertToBvhKeepsEveryJointPoint) {
  MOCAPZ_REQUIRE_SHARED_DATA();
  for (const test::AsfLayout& l : layouts()) {
    SCOPED_TRACE(l.name);
    const Motion m = parse_layout(l);
    const Conversion c = amc_to_bvh(m);
    for (int q : c.point_of_source_bone) EXPECT_GE(q, 0);
    EXPECT_LT(conversion_error(m, c).max_cm, 1e-6);
    // And through the BVH text (joints come back depth-first: matched by name).
    Conversion reread = c;
    reread.motion = parse_bvh(write_bvh(c.motion), l.name + ".bvh");
    for (int& q : reread.point_of_source_bone) q = reread.motion.skeleton->find_bone(c.motion.skeleton->bones[q].name);
    EXPECT_LT(conversion_error(m, reread).max_cm, 1e-3);
  }
}

TEST(AsfLayouts, CompressAndExtractWithinTheTolerance) {
  MOCAPZ_REQUIRE_SHARED_DATA();
  const fs::path dir = fs::temp_directory_path() / ("mocapz_asf_layouts_" + std::to_string(::getpid()));
  pipeline::JobOptions job;
  for (const test::AsfLayout& l : layouts()) {
    fs::create_directories(dir / "in" / l.name);
    std::ofstream(dir / "in" / l.name / (l.name + ".asf"), std::ios::binary) << l.asf;
    std::ofstream(dir / "in" / l.name / (l.name + "_01.amc"), std::ios::binary) << l.amc;
  }
  job.inputs = {(dir / "in").string()};
  const pipeline::JobResult result = pipeline::run_database_job(job);
  ASSERT_TRUE(result.failures.empty()) << result.failures.front().message;
  EXPECT_TRUE(result.over_tolerance.empty()) << result.over_tolerance.front();
  const std::string path = (dir / "asf_layouts.mcz.h5").string();
  archive::write_archive(path, result.contents);
  archive::ArchiveReader reader(path);
  ASSERT_EQ(reader.motion_count(), static_cast<int>(layouts().size()));
  for (int i = 0; i < reader.motion_count(); ++i) {
    const test::AsfLayout* l = nullptr;
    for (const test::AsfLayout& g : layouts())
      if (reader.names()[i].find(g.name) != std::string::npos) l = &g;
    ASSERT_NE(l, nullptr) << reader.names()[i];
    SCOPED_TRACE(l->name);
    const Motion original = parse_layout(*l);
    const Motion decoded = reader.decode_motion(i);
    ASSERT_EQ(decoded.skeleton->bones.size(), original.skeleton->bones.size());
    for (std::size_t k = 0; k < decoded.skeleton->bones.size(); ++k)
      EXPECT_EQ(decoded.skeleton->bones[k].dofs, original.skeleton->bones[k].dofs);
    codec::ErrorAccumulator error;
    error.add_motion(original, decoded);
    const codec::ErrorStats e = error.stats();
    EXPECT_EQ(e.samples, std::int64_t(original.frame_count) * joint_point_count(*original.skeleton));
    EXPECT_LE(e.max_cm, job.codec.tolerance_cm) << "worst frame " << e.worst_frame << " point "
                                                << joint_point_name(*original.skeleton, e.worst_bone);
    EXPECT_EQ(e.max_cm, reader.stored_error(i).max_cm);
  }
  fs::remove_all(dir);
}
