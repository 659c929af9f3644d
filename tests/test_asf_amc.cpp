// ASF/AMC reader and writer: real CMU data (frame counts, skeleton facts, exact round
// trips) and small fixtures (CRLF/LF, radians, keyword variations, bone reordering).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <memory>
#include <numbers>
#include <set>
#include <string>
#include <vector>

#include "mocap/amc.hpp"
#include "mocap/asf.hpp"
#include "mocap/error.hpp"
#include "mocap/text_reader.hpp"
#include "test_support.hpp"

namespace fs = std::filesystem;
using mocapz::Bone;
using mocapz::Channel;
using mocapz::Motion;
using mocapz::Skeleton;

namespace {

std::string cmu_dir() { return mocapz::test::shared_data_dir() + "/cmu"; }
std::string fixture(const std::string& name) {
  return mocapz::test::fixtures_dir() + "/asf_amc/" + name;
}

// Frame counts from the table in ../shared/data/cmu/PROVENANCE.md.
const std::map<std::string, int>& expected_frames() {
  static const std::map<std::string, int> table = {
      {"01_01", 2751},  {"05_01", 598},   {"05_02", 1123},  {"05_03", 434},   {"05_04", 1199},
      {"05_05", 915},   {"05_07", 1191},  {"05_11", 591},   {"07_01", 316},   {"07_02", 415},
      {"07_04", 449},   {"07_05", 517},   {"07_06", 417},   {"07_07", 379},   {"07_08", 362},
      {"07_09", 306},   {"07_10", 301},   {"07_11", 315},   {"09_06", 141},   {"11_01", 597},
      {"35_01", 358},   {"49_08", 575},   {"49_18", 1102},  {"49_19", 957},   {"49_20", 898},
      {"55_02", 2180},  {"135_02", 5202}, {"135_03", 2749}, {"135_04", 1316}, {"135_05", 2460},
      {"135_06", 3261}, {"135_07", 1472}, {"135_08", 291},  {"135_09", 2150}, {"135_10", 2001},
      {"135_11", 2446}};
  return table;
}

struct AmcFile {
  std::string stem;  // 01_01
  std::string amc;   // full path
  std::string asf;   // its subject's skeleton
};

std::vector<AmcFile> shared_amc_files() {
  std::vector<AmcFile> files;
  for (const auto& subject : fs::directory_iterator(cmu_dir())) {
    if (!subject.is_directory()) continue;
    const std::string name = subject.path().filename().string();
    for (const auto& f : fs::directory_iterator(subject.path()))
      if (f.path().extension() == ".amc")
        files.push_back({f.path().stem().string(), f.path().string(),
                         (subject.path() / (name + ".asf")).string()});
  }
  std::sort(files.begin(), files.end(),
            [](const AmcFile& a, const AmcFile& b) { return a.stem < b.stem; });
  return files;
}

std::vector<std::string> shared_asf_files() {
  std::vector<std::string> files;
  for (const auto& subject : fs::directory_iterator(cmu_dir())) {
    if (!subject.is_directory()) continue;
    for (const auto& f : fs::directory_iterator(subject.path()))
      if (f.path().extension() == ".asf") files.push_back(f.path().string());
  }
  std::sort(files.begin(), files.end());
  return files;
}

// Exact equality of every field the ASF carries (NaN never occurs: the reader rejects it).
void expect_same_skeleton(const Skeleton& a, const Skeleton& b, double angle_tol = 0.0) {
  auto near = [&](double x, double y) {
    if (angle_tol == 0.0 || std::isinf(x) || std::isinf(y)) return x == y;
    return std::abs(x - y) <= angle_tol;
  };
  EXPECT_EQ(a.format, b.format);
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.cm_per_unit, b.cm_per_unit);
  EXPECT_EQ(a.asf_version, b.asf_version);
  EXPECT_EQ(a.asf_mass, b.asf_mass);
  EXPECT_EQ(a.asf_length, b.asf_length);
  EXPECT_EQ(a.asf_angle_radians, b.asf_angle_radians);
  EXPECT_EQ(a.asf_documentation, b.asf_documentation);
  EXPECT_EQ(a.header_comments, b.header_comments);
  EXPECT_EQ(a.root_position, b.root_position);
  ASSERT_EQ(a.bones.size(), b.bones.size());
  for (std::size_t i = 0; i < a.bones.size(); ++i) {
    const Bone& x = a.bones[i];
    const Bone& y = b.bones[i];
    SCOPED_TRACE("bone " + x.name);
    EXPECT_EQ(x.name, y.name);
    EXPECT_EQ(x.parent, y.parent);
    EXPECT_EQ(x.dofs, y.dofs);
    EXPECT_EQ(x.asf_id, y.asf_id);
    EXPECT_EQ(x.direction, y.direction);
    EXPECT_EQ(x.length, y.length);
    for (int k = 0; k < 3; ++k) EXPECT_TRUE(near(x.axis_deg[k], y.axis_deg[k])) << k;
    EXPECT_EQ(x.axis_order, y.axis_order);
    ASSERT_EQ(x.limits.size(), y.limits.size());
    for (std::size_t k = 0; k < x.limits.size(); ++k) {
      EXPECT_TRUE(near(x.limits[k].min, y.limits[k].min)) << k;
      EXPECT_TRUE(near(x.limits[k].max, y.limits[k].max)) << k;
    }
    EXPECT_EQ(x.extra_lines, y.extra_lines);
  }
}

void expect_parents_first(const Skeleton& sk) {
  ASSERT_FALSE(sk.bones.empty());
  EXPECT_EQ(sk.bones[0].name, "root");
  EXPECT_EQ(sk.bones[0].parent, -1);
  for (std::size_t i = 1; i < sk.bones.size(); ++i) {
    EXPECT_GE(sk.bones[i].parent, 0) << sk.bones[i].name;
    EXPECT_LT(sk.bones[i].parent, static_cast<int>(i)) << sk.bones[i].name;
  }
}

const Bone& bone(const Skeleton& sk, const std::string& name) {
  int i = sk.find_bone(name);
  if (i < 0) throw std::runtime_error("no bone " + name);
  return sk.bones[static_cast<std::size_t>(i)];
}

double value(const Motion& m, int frame, const std::string& bone_name, int dof) {
  const Skeleton& sk = *m.skeleton;
  int b = sk.find_bone(bone_name);
  return m.frame(frame)[sk.channel_offsets()[static_cast<std::size_t>(b)] + dof];
}

std::shared_ptr<const Skeleton> load_skeleton(const std::string& path) {
  return std::make_shared<const Skeleton>(mocapz::read_asf(path));
}

}  // namespace

// ---------------------------------------------------------------- real CMU data

TEST(AsfSharedData, EverySkeletonParsesWithCmuFacts) {
  MOCAPZ_REQUIRE_SHARED_DATA();
  const auto files = shared_asf_files();
  ASSERT_EQ(files.size(), 9u) << "expected 9 subject skeletons in " << cmu_dir();
  for (const std::string& path : files) {
    SCOPED_TRACE(path);
    const Skeleton sk = mocapz::read_asf(path);
    EXPECT_EQ(sk.format, mocapz::SkeletonFormat::Asf);
    EXPECT_EQ(sk.name, "VICON");
    EXPECT_EQ(sk.asf_version, "1.10");
    EXPECT_EQ(sk.bones.size(), 31u);  // root + 30
    expect_parents_first(sk);
    EXPECT_DOUBLE_EQ(sk.cm_per_unit, 2.54 / 0.45);
    EXPECT_NEAR(sk.cm_per_unit, 5.6444, 1e-4);
    EXPECT_FALSE(sk.asf_angle_radians);
    EXPECT_EQ(sk.channel_count(), 62);
    const std::vector<Channel> root_order = {Channel::Tx, Channel::Ty, Channel::Tz,
                                             Channel::Rx, Channel::Ry, Channel::Rz};
    EXPECT_EQ(sk.bones[0].dofs, root_order);
    EXPECT_EQ(sk.bones[0].axis_order, "XYZ");
    int with_dofs = 0;
    for (const Bone& b : sk.bones) {
      if (!b.dofs.empty()) ++with_dofs;
      if (&b != &sk.bones[0]) {
        EXPECT_TRUE(b.limits.empty() || b.limits.size() == b.dofs.size()) << b.name;
        EXPECT_NEAR(b.direction.norm(), 1.0, 1e-4) << b.name;
        EXPECT_GT(b.length, 0) << b.name;
      }
    }
    EXPECT_EQ(with_dofs, 29);  // root + 28 bones have AMC lines
    EXPECT_TRUE(bone(sk, "lhipjoint").dofs.empty());
    EXPECT_EQ(sk.bones[static_cast<std::size_t>(bone(sk, "lfemur").parent)].name, "lhipjoint");
    EXPECT_EQ(sk.bones[static_cast<std::size_t>(bone(sk, "head").parent)].name, "upperneck");
    EXPECT_EQ(sk.header_comments.size(), 2u);
    EXPECT_EQ(sk.asf_documentation.size(), 2u);
  }
}

TEST(AsfSharedData, Subject01Details) {
  MOCAPZ_REQUIRE_SHARED_DATA();
  const Skeleton sk = mocapz::read_asf(cmu_dir() + "/01/01.asf");
  EXPECT_EQ(sk.cm_per_unit, 2.54 / 0.45);
  EXPECT_EQ(sk.asf_length, 0.45);
  EXPECT_EQ(sk.asf_mass, 1.0);
  const Bone& lfemur = bone(sk, "lfemur");
  EXPECT_EQ(lfemur.asf_id, 2);
  EXPECT_EQ(lfemur.dofs, (std::vector<Channel>{Channel::Rx, Channel::Ry, Channel::Rz}));
  ASSERT_EQ(lfemur.limits.size(), 3u);
  EXPECT_EQ(lfemur.limits[0].min, -160.0);
  EXPECT_EQ(lfemur.limits[0].max, 20.0);
  EXPECT_EQ(lfemur.limits[1].min, -70.0);
  EXPECT_EQ(lfemur.limits[1].max, 70.0);
  EXPECT_EQ(lfemur.limits[2].min, -60.0);
  EXPECT_EQ(lfemur.limits[2].max, 70.0);
  EXPECT_EQ(lfemur.direction, Eigen::Vector3d(0.34202, -0.939693, 0));
  EXPECT_EQ(lfemur.length, 7.1578);
  EXPECT_EQ(lfemur.axis_deg, Eigen::Vector3d(0, 0, 20));
  const Bone& lfoot = bone(sk, "lfoot");
  EXPECT_EQ(lfoot.dofs, (std::vector<Channel>{Channel::Rx, Channel::Rz}));
  EXPECT_EQ(lfoot.axis_deg, Eigen::Vector3d(-90, 7.62852e-016, 20));
  EXPECT_EQ(bone(sk, "lclavicle").dofs, (std::vector<Channel>{Channel::Ry, Channel::Rz}));
  EXPECT_EQ(sk.bones[1].name, "lhipjoint");  // :bonedata order kept (already parents-first)
  EXPECT_EQ(sk.header_comments[0], "# AST/ASF file generated using VICON BodyLanguage");
}

TEST(AsfSharedData, WriteReadRoundTripIsExact) {
  MOCAPZ_REQUIRE_SHARED_DATA();
  for (const std::string& path : shared_asf_files()) {
    SCOPED_TRACE(path);
    const Skeleton a = mocapz::read_asf(path);
    const std::string text = mocapz::write_asf(a);
    EXPECT_EQ(text.find('\r'), std::string::npos);
    const Skeleton b = mocapz::parse_asf(text, path + " (rewritten)");
    expect_same_skeleton(a, b);
    // And the rewrite is a fixed point.
    EXPECT_EQ(mocapz::write_asf(b), text);
  }
}

TEST(AmcSharedData, EveryMotionParsesWithProvenanceFrameCounts) {
  MOCAPZ_REQUIRE_SHARED_DATA();
  const auto files = shared_amc_files();
  ASSERT_EQ(files.size(), 36u) << "expected 36 motions in " << cmu_dir();
  std::set<std::string> seen;
  long long total = 0;
  for (const AmcFile& f : files) {
    SCOPED_TRACE(f.amc);
    auto it = expected_frames().find(f.stem);
    ASSERT_NE(it, expected_frames().end()) << "motion not in the PROVENANCE table";
    seen.insert(f.stem);
    auto sk = load_skeleton(f.asf);
    const Motion m = mocapz::read_amc(f.amc, sk, 120.0);
    EXPECT_EQ(m.frame_count, it->second);
    EXPECT_EQ(m.values.size(), static_cast<std::size_t>(m.frame_count) * 62);
    EXPECT_EQ(m.first_frame_number, 1);
    EXPECT_EQ(m.fps, 120.0);
    EXPECT_EQ(m.skeleton, sk);
    EXPECT_EQ(m.amc_line_order.size(), 29u);
    ASSERT_EQ(m.header_lines.size(), 3u);
    EXPECT_EQ(m.header_lines[0].rfind("#!OML:ASF ", 0), 0u);
    EXPECT_EQ(m.header_lines[1], ":FULLY-SPECIFIED");
    EXPECT_EQ(m.header_lines[2], ":DEGREES");
    for (double v : m.values) ASSERT_TRUE(std::isfinite(v));
    total += m.frame_count;
  }
  EXPECT_EQ(seen.size(), expected_frames().size());
  EXPECT_EQ(total, 42735);
}

TEST(AmcSharedData, Motion01_01Values) {
  MOCAPZ_REQUIRE_SHARED_DATA();
  auto sk = load_skeleton(cmu_dir() + "/01/01.asf");
  const Motion m = mocapz::read_amc(cmu_dir() + "/01/01_01.amc", sk, 120.0);
  ASSERT_EQ(m.frame_count, 2751);
  EXPECT_NEAR(m.seconds(), 2751 / 120.0, 1e-12);
  // Frame 1: "root 9.37216 17.8693 -17.3198 -2.01677 -7.59696 -3.23164"
  const double root1[] = {9.37216, 17.8693, -17.3198, -2.01677, -7.59696, -3.23164};
  for (int i = 0; i < 6; ++i) EXPECT_EQ(m.frame(0)[i], root1[i]);
  // Values land in skeleton order even though the AMC lists lfemur near the end.
  EXPECT_EQ(value(m, 0, "lfemur", 0), 4.00236);
  EXPECT_EQ(value(m, 0, "lfemur", 1), 1.20472);
  EXPECT_EQ(value(m, 0, "lfemur", 2), -13.8412);
  EXPECT_EQ(value(m, 0, "lowerback", 2), 1.17299);
  EXPECT_EQ(value(m, 0, "rclavicle", 0), 3.64024e-015);
  EXPECT_EQ(value(m, 1, "root", 0), 9.37285);
  EXPECT_EQ(value(m, 2750, "ltoes", 0), -4.49574);
  // The AMC line order: root, lowerback, upperback, ... , ltoes.
  EXPECT_EQ(sk->bones[static_cast<std::size_t>(m.amc_line_order.front())].name, "root");
  EXPECT_EQ(sk->bones[static_cast<std::size_t>(m.amc_line_order[1])].name, "lowerback");
  EXPECT_EQ(sk->bones[static_cast<std::size_t>(m.amc_line_order.back())].name, "ltoes");
}

TEST(AmcSharedData, WriteReadRoundTripIsBitExact) {
  MOCAPZ_REQUIRE_SHARED_DATA();
  for (const AmcFile& f : shared_amc_files()) {
    SCOPED_TRACE(f.amc);
    auto sk = load_skeleton(f.asf);
    const Motion a = mocapz::read_amc(f.amc, sk, 120.0);
    const std::string text = mocapz::write_amc(a);
    ASSERT_EQ(text.find('\r'), std::string::npos);
    const Motion b = mocapz::parse_amc(text, f.amc + " (rewritten)", sk, 120.0);
    EXPECT_EQ(b.frame_count, a.frame_count);
    EXPECT_EQ(b.header_lines, a.header_lines);
    EXPECT_EQ(b.amc_line_order, a.amc_line_order);
    EXPECT_EQ(b.first_frame_number, a.first_frame_number);
    ASSERT_EQ(b.values.size(), a.values.size());
    std::size_t differing = 0;
    for (std::size_t i = 0; i < a.values.size(); ++i)
      if (a.values[i] != b.values[i]) ++differing;
    EXPECT_EQ(differing, 0u);
    EXPECT_EQ(mocapz::write_amc(b), text);
  }
}

TEST(AmcSharedData, MotionOnAnotherSubjectsSkeletonStillParses) {
  // Same topology: a 135 motion reads on the 01 skeleton (the AMC does not name the ASF).
  MOCAPZ_REQUIRE_SHARED_DATA();
  auto sk = load_skeleton(cmu_dir() + "/01/01.asf");
  const Motion m = mocapz::read_amc(cmu_dir() + "/135/135_08.amc", sk, 120.0);
  EXPECT_EQ(m.frame_count, 291);
}

// ---------------------------------------------------------------- fixtures

TEST(AsfFixture, CrlfAndLfGiveTheSameSkeleton) {
  const Skeleton crlf = mocapz::read_asf(fixture("mini.asf"));
  const Skeleton lf = mocapz::read_asf(fixture("mini_lf.asf"));
  ASSERT_NE(mocapz::read_file(fixture("mini.asf")).find("\r\n"), std::string::npos);
  ASSERT_EQ(mocapz::read_file(fixture("mini_lf.asf")).find('\r'), std::string::npos);
  expect_same_skeleton(crlf, lf);
  ASSERT_EQ(crlf.bones.size(), 6u);
  expect_parents_first(crlf);
  EXPECT_EQ(crlf.bones[5].name, "lowerback");
  EXPECT_EQ(crlf.bones[5].parent, 0);
  EXPECT_EQ(crlf.bones[5].asf_id, 11);
  EXPECT_EQ(crlf.channel_count(), 6 + 3 + 1 + 2 + 3);
  for (const std::string& d : crlf.asf_documentation) EXPECT_EQ(d.find('\r'), std::string::npos);
}

TEST(AsfFixture, AngleRadGivesTheSameDegrees) {
  const Skeleton deg = mocapz::read_asf(fixture("mini.asf"));
  const Skeleton rad = mocapz::read_asf(fixture("mini_rad.asf"));
  EXPECT_TRUE(rad.asf_angle_radians);
  EXPECT_FALSE(deg.asf_angle_radians);
  Skeleton rad_as_deg = rad;
  rad_as_deg.asf_angle_radians = false;
  expect_same_skeleton(deg, rad_as_deg, 1e-9);
  EXPECT_NEAR(bone(rad, "lfemur").axis_deg.z(), 20.0, 1e-12);
  EXPECT_NEAR(bone(rad, "lfemur").limits[0].min, -160.0, 1e-12);
  // Written back in radians, and read back to the same degrees.
  const std::string text = mocapz::write_asf(rad);
  EXPECT_NE(text.find("angle rad"), std::string::npos);
  EXPECT_NE(text.find("0.3490658503988659"), std::string::npos);  // 20 degrees
  expect_same_skeleton(rad, mocapz::parse_asf(text, "rad rewritten"));
}

TEST(AsfFixture, KeywordVariationsExtrasAndReordering) {
  const Skeleton sk = mocapz::read_asf(fixture("extras.asf"));
  EXPECT_EQ(sk.name, "test skeleton");
  EXPECT_EQ(sk.asf_mass, 2.5);
  EXPECT_EQ(sk.header_comments.size(), 2u);
  ASSERT_EQ(sk.asf_documentation.size(), 1u);
  EXPECT_EQ(sk.asf_documentation[0], "   cut down from CMU 01.asf");
  EXPECT_EQ(sk.bones[0].dofs, (std::vector<Channel>{Channel::Tx, Channel::Ty, Channel::Tz,
                                                    Channel::Rz, Channel::Ry, Channel::Rx}));
  EXPECT_EQ(sk.bones[0].axis_order, "ZYX");
  EXPECT_EQ(sk.bones[0].axis_deg, Eigen::Vector3d(0, 0, -90));
  EXPECT_EQ(sk.root_position, Eigen::Vector3d(1, 2, 3));
  // :bonedata lists ltibia before its parent lfemur: stable topological order.
  ASSERT_EQ(sk.bones.size(), 4u);
  EXPECT_EQ(sk.bones[1].name, "lfemur");
  EXPECT_EQ(sk.bones[2].name, "ltibia");
  EXPECT_EQ(sk.bones[3].name, "slider");
  expect_parents_first(sk);
  EXPECT_EQ(sk.bones[2].parent, 1);
  EXPECT_EQ(sk.bones[3].parent, 0);
  const Bone& ltibia = sk.bones[2];
  EXPECT_EQ(ltibia.asf_id, 3);
  EXPECT_EQ(ltibia.axis_order, "XYZ");
  EXPECT_EQ(ltibia.extra_lines, (std::vector<std::string>{"bodymass 3.5", "cofmass 1.25"}));
  ASSERT_EQ(ltibia.limits.size(), 1u);
  EXPECT_EQ(ltibia.limits[0].min, -10.0);
  EXPECT_EQ(ltibia.limits[0].max, 170.0);
  const Bone& lfemur = sk.bones[1];
  ASSERT_EQ(lfemur.limits.size(), 3u);
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(lfemur.limits[0].min, -inf);
  EXPECT_EQ(lfemur.limits[0].max, inf);
  EXPECT_EQ(lfemur.limits[1].min, -70.0);
  EXPECT_EQ(lfemur.limits[2].max, inf);
  EXPECT_EQ(sk.bones[3].dofs, (std::vector<Channel>{Channel::Tx, Channel::Ty}));
  EXPECT_EQ(sk.bones[3].length, 0.0);

  const std::string text = mocapz::write_asf(sk);
  EXPECT_NE(text.find("(-inf inf)"), std::string::npos);
  EXPECT_NE(text.find("bodymass 3.5"), std::string::npos);
  expect_same_skeleton(sk, mocapz::parse_asf(text, "extras rewritten"));
}

TEST(AmcFixture, CrlfAndLfGiveTheSameMotion) {
  auto sk = load_skeleton(fixture("mini.asf"));
  const Motion crlf = mocapz::read_amc(fixture("mini.amc"), sk, 120.0);
  const Motion lf = mocapz::read_amc(fixture("mini_lf.amc"), sk, 60.0);
  ASSERT_NE(mocapz::read_file(fixture("mini.amc")).find("\r\n"), std::string::npos);
  EXPECT_EQ(crlf.frame_count, 3);
  EXPECT_EQ(lf.frame_count, 3);
  EXPECT_EQ(crlf.values, lf.values);
  EXPECT_EQ(crlf.header_lines, lf.header_lines);
  EXPECT_EQ(crlf.fps, 120.0);
  EXPECT_EQ(lf.fps, 60.0);
  for (const std::string& h : crlf.header_lines) EXPECT_EQ(h.find('\r'), std::string::npos);
  // Skeleton order root, lhipjoint, lfemur, ltibia, lfoot, lowerback; AMC order differs.
  std::vector<std::string> names;
  for (int b : crlf.amc_line_order) names.push_back(sk->bones[static_cast<std::size_t>(b)].name);
  EXPECT_EQ(names, (std::vector<std::string>{"root", "lowerback", "lfemur", "ltibia", "lfoot"}));
  EXPECT_EQ(value(crlf, 0, "lowerback", 0), 2.30193);
  EXPECT_EQ(value(crlf, 2, "lfoot", 1), 6.62697);
  EXPECT_EQ(crlf.values.size(), 3u * 15u);
}

TEST(AmcFixture, RadiansGiveTheSameDegreesAndRoundTrip) {
  auto sk = load_skeleton(fixture("mini.asf"));
  const Motion deg = mocapz::read_amc(fixture("mini.amc"), sk, 120.0);
  const Motion rad = mocapz::read_amc(fixture("mini_rad.amc"), sk, 120.0);
  ASSERT_EQ(rad.values.size(), deg.values.size());
  for (std::size_t i = 0; i < deg.values.size(); ++i)
    EXPECT_NEAR(rad.values[i], deg.values[i], 1e-9) << i;
  // Translations are not angles: untouched.
  EXPECT_EQ(rad.frame(0)[0], 9.37216);
  const std::string text = mocapz::write_amc(rad);
  EXPECT_NE(text.find(":RADIANS"), std::string::npos);
  const Motion again = mocapz::parse_amc(text, "rad rewritten", sk, 120.0);
  EXPECT_EQ(again.values, rad.values);
}

TEST(AmcFixture, WriterFormat) {
  auto sk = load_skeleton(fixture("micro.asf"));
  const Motion m = mocapz::read_amc(fixture("micro.amc"), sk, 120.0);
  const std::string text = mocapz::write_amc(m);
  const std::string lf = mocapz::read_file(fixture("micro.amc"));
  EXPECT_EQ(text, lf);  // shortest round-trip form reproduces this file byte for byte
}

TEST(AmcFixture, LaterFramesMayListBonesInAnotherOrder) {
  auto sk = load_skeleton(fixture("micro.asf"));
  const std::string text =
      ":FULLY-SPECIFIED\n:DEGREES\n"
      "7\nroot 1 2 3 4 5 6\nlfemur 7 8 9\nltibia 10\n"
      "\n"
      "8  \nltibia 20\t\nroot 11 12 13 14 15 16\n  lfemur +17 1.8e1 -1.9E+1   \n";
  const Motion m = mocapz::parse_amc(text, "inline", sk, 120.0);
  EXPECT_EQ(m.frame_count, 2);
  EXPECT_EQ(m.first_frame_number, 7);
  EXPECT_EQ(value(m, 1, "ltibia", 0), 20.0);
  EXPECT_EQ(value(m, 1, "lfemur", 0), 17.0);
  EXPECT_EQ(value(m, 1, "lfemur", 2), -19.0);
  EXPECT_EQ(value(m, 1, "root", 5), 16.0);
  // The writer uses the first frame's order and the first frame number.
  const std::string out = mocapz::write_amc(m);
  EXPECT_EQ(out.rfind(":FULLY-SPECIFIED\n:DEGREES\n7\nroot 1 2 3 4 5 6\nlfemur 7 8 9\nltibia 10\n8\n", 0),
            0u)
      << out;
  EXPECT_NE(out.find("\n8\nroot 11 12"), std::string::npos);
}

TEST(AmcFixture, WithoutAngleKeywordTheAsfUnitApplies) {
  auto sk = load_skeleton(fixture("mini_rad.asf"));
  ASSERT_TRUE(sk->asf_angle_radians);
  const std::string text =
      "1\nroot 1 2 3 0 0 3.141592653589793\nlowerback 0 0 0\nlfemur 0 0 0\nltibia "
      "1.5707963267948966\nlfoot 0 0\n";
  const Motion m = mocapz::parse_amc(text, "inline", sk, 120.0);
  EXPECT_TRUE(m.header_lines.empty());
  EXPECT_NEAR(value(m, 0, "root", 5), 180.0, 1e-12);
  EXPECT_NEAR(value(m, 0, "ltibia", 0), 90.0, 1e-12);
  EXPECT_EQ(value(m, 0, "root", 2), 3.0);
}

TEST(AsfFixture, ReadMissingFileIsInputError) {
  EXPECT_THROW(mocapz::read_asf(fixture("no_such_file.asf")), mocapz::InputError);
  auto sk = load_skeleton(fixture("micro.asf"));
  EXPECT_THROW(mocapz::read_amc(fixture("no_such_file.amc"), sk, 120.0), mocapz::InputError);
}
