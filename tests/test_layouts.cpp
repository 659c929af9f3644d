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

TEST(Layouts, EveryLayoutCompressesAndExtractsWithinTheTolerance) {
  MOCAPZ_REQUIRE_SHARED_DATA();
  const fs::path dir = fs::temp_directory_path() / ("mocapz_layouts_" + std::to_string(::getpid()));
  // One job per unit (a job reads every BVH in one unit).
  std::map<double, std::vector<const test::BvhLayout*>> by_unit;
  for (const test::BvhLayout& l : layouts()) by_unit[l.cm_per_unit].push_back(&l);
  int checked = 0;
  for (const auto& [unit, group] : by_unit) {
    const fs::path folder = dir / std::to_string(checked);
    fs::create_directories(folder);
    for (const test::BvhLayout* l : group) std::ofstream(folder / (l->name + ".bvh"), std::ios::binary) << l->text;
    pipeline::JobOptions job;
    job.inputs = {folder.string()};
    job.load.bvh_cm_per_unit = unit;
    const pipeline::JobResult result = pipeline::run_database_job(job);
    EXPECT_TRUE(result.failures.empty()) << result.failures.front().message;
    EXPECT_TRUE(result.over_tolerance.empty()) << result.over_tolerance.front();
    const std::string path = (dir / ("layouts_" + std::to_string(checked) + ".mcz.h5")).string();
    archive::write_archive(path, result.contents);
    archive::ArchiveReader reader(path);
    ASSERT_EQ(reader.motion_count(), static_cast<int>(group.size()));
    for (int i = 0; i < reader.motion_count(); ++i) {
      const test::BvhLayout* l = nullptr;
      for (const test::BvhLayout* g : group)
        if (reader.names()[i] == g->name) l = g;
      ASSERT_NE(l, nullptr) << reader.names()[i];
      SCOPED_TRACE(l->name);
      const Motion original = parse_layout(*l);
      const Motion decoded = reader.decode_motion(i);
      codec::ErrorAccumulator error;
      error.add_motion(original, decoded);
      const codec::ErrorStats e = error.stats();
      EXPECT_LE(e.max_cm, job.codec.tolerance_cm) << "worst frame " << e.worst_frame;
      EXPECT_EQ(e.max_cm, reader.stored_error(i).max_cm);
      ++checked;
    }
  }
  EXPECT_EQ(checked, static_cast<int>(layouts().size()));
  fs::remove_all(dir);
}
