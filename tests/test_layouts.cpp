// Real databases from other sources (issue 12): the same shared CMU motion rewritten into
// every BVH layout real exporters write (tests/bvh_layouts.hpp). Each must read back to the
// same joint positions, compress with the real job within the tolerance, and come back from
// the archive within it — never a silent breach.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <map>

#include "archive/archive.hpp"
#include "bvh_layouts.hpp"
#include "codec/error_metric.hpp"
#include "mocap/bvh.hpp"
#include "mocap/fk.hpp"
#include "pipeline/database_job.hpp"
#include "test_support.hpp"

using namespace mocapz;
namespace fs = std::filesystem;

namespace {

const Motion& source_motion() {
  static const Motion m = test::first_frames(read_bvh(test::shared_data_dir() + "/cmu-bvh/02/02_01.bvh"), 200);
  return m;
}

const std::vector<test::BvhLayout>& layouts() {
  static const std::vector<test::BvhLayout> l = test::bvh_layouts(source_motion());
  return l;
}

Motion parse_layout(const test::BvhLayout& l) {
  BvhOptions o;
  o.cm_per_unit = l.cm_per_unit;
  return parse_bvh(l.text, l.name + ".bvh", o);
}

}  // namespace

TEST(Layouts, EveryLayoutReadsBackToTheSameJointPositions) {
  MOCAPZ_REQUIRE_SHARED_DATA();
  const Motion& src = source_motion();
  const std::vector<Eigen::Vector3d> expected = joint_positions(src);
  const int n = static_cast<int>(src.skeleton->bones.size());
  ASSERT_EQ(layouts().size(), 19u);
  for (const test::BvhLayout& l : layouts()) {
    SCOPED_TRACE(l.name);
    const Motion m = parse_layout(l);
    ASSERT_EQ(m.frame_count, src.frame_count);
    if (!l.same_motion) continue;
    const std::vector<Eigen::Vector3d> got = joint_positions(m);
    const int bones = static_cast<int>(m.skeleton->bones.size());
    double worst = 0;
    for (int k = 0; k < n; ++k) {
      const int j = m.skeleton->find_bone(l.rename(src.skeleton->bones[k].name));
      ASSERT_GE(j, 0) << "joint " << src.skeleton->bones[k].name << " is missing";
      for (int f = 0; f < src.frame_count; ++f)
        worst = std::max(worst, (got[std::size_t(f) * bones + j] - expected[std::size_t(f) * n + k]).norm());
    }
    EXPECT_LT(worst, 1e-6) << "cm";
  }
}

namespace {
// One job over every layout, units told per input (input_overrides) or guessed ("auto").
void compress_all_layouts(bool guess_units) {
  const fs::path dir = fs::temp_directory_path() / ("mocapz_layouts_" + std::to_string(::getpid()));
  const fs::path folder = dir / "in";
  fs::create_directories(folder);
  pipeline::JobOptions job;
  for (const test::BvhLayout& l : layouts()) {
    std::ofstream(folder / (l.name + ".bvh"), std::ios::binary) << l.text;
    InputOverride o;
    o.match = l.name;
    o.bvh_cm_per_unit = l.cm_per_unit;
    if (!guess_units && l.cm_per_unit != 1.0) job.load.overrides.push_back(o);
  }
  job.inputs = {folder.string()};
  job.load.bvh_auto_unit = guess_units;
  const pipeline::JobResult result = pipeline::run_database_job(job);
  EXPECT_TRUE(result.failures.empty()) << result.failures.front().message;
  EXPECT_TRUE(result.over_tolerance.empty()) << result.over_tolerance.front();
  EXPECT_EQ(result.notes.size(), guess_units ? layouts().size() : 0u);
  const std::string path = (dir / "layouts.mcz.h5").string();
  archive::write_archive(path, result.contents);
  archive::ArchiveReader reader(path);
  ASSERT_EQ(reader.motion_count(), static_cast<int>(layouts().size()));
  for (int i = 0; i < reader.motion_count(); ++i) {
    const test::BvhLayout* l = nullptr;
    for (const test::BvhLayout& g : layouts())
      if (reader.names()[i] == g.name) l = &g;
    ASSERT_NE(l, nullptr) << reader.names()[i];
    SCOPED_TRACE(l->name);
    const Motion original = parse_layout(*l);
    const Motion decoded = reader.decode_motion(i);
    EXPECT_EQ(decoded.skeleton->cm_per_unit, l->cm_per_unit) << (guess_units ? "guessed" : "told");
    codec::ErrorAccumulator error;
    error.add_motion(original, decoded);
    const codec::ErrorStats e = error.stats();
    EXPECT_LE(e.max_cm, job.codec.tolerance_cm) << "worst frame " << e.worst_frame;
    EXPECT_EQ(e.max_cm, reader.stored_error(i).max_cm);
  }
  fs::remove_all(dir);
}
}  // namespace

TEST(Layouts, EveryLayoutCompressesAndExtractsWithinTheTolerance) {
  MOCAPZ_REQUIRE_SHARED_DATA();
  compress_all_layouts(false);
}

TEST(Layouts, UnitsGuessedFromTheSkeletonMatchMmCmInchesAndMetres) {
  MOCAPZ_REQUIRE_SHARED_DATA();
  compress_all_layouts(true);
  // Every shared BVH is a human in cm: guessed so, and sure of it.
  int checked = 0;
  for (const auto& entry : fs::recursive_directory_iterator(test::shared_data_dir() + "/cmu-bvh")) {
    if (entry.path().extension() != ".bvh" || checked >= 8) continue;
    const Motion m = read_bvh(entry.path().string());
    const BvhUnitGuess g = guess_bvh_unit(*m.skeleton, m.values.data());
    EXPECT_STREQ(g.unit, "cm") << entry.path();
    EXPECT_TRUE(g.sure) << entry.path() << ": extent " << g.extent_units;
    ++checked;
  }
  EXPECT_EQ(checked, 8);
  // A skeleton that is a point at rest is measured on its first frame; a child in cm and a
  // 30 cm cat in metres are guessed right but flagged unsure.
  Skeleton s;
  s.format = SkeletonFormat::Bvh;
  Bone root;
  root.dofs = {Channel::Tx, Channel::Ty, Channel::Tz};
  s.bones.push_back(root);
  Bone head;
  head.parent = 0;
  head.offset = Eigen::Vector3d(0, 110, 0);
  s.bones.push_back(head);
  EXPECT_STREQ(guess_bvh_unit(s).unit, "cm");
  EXPECT_FALSE(guess_bvh_unit(s).sure);
  s.bones[1].offset = Eigen::Vector3d(0, 0.3, 0);
  EXPECT_STREQ(guess_bvh_unit(s).unit, "m");
  EXPECT_FALSE(guess_bvh_unit(s).sure);
  s.bones[1].offset.setZero();
  const double frame[3] = {0, 0, 0};
  EXPECT_EQ(guess_bvh_unit(s, frame).extent_units, 0.0);
}
