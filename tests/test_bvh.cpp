// BVH reader/writer: fixtures derived from the shared CMU BVH files, a hand-written file with
// unusual channel layouts, and every shared file (frame counts, skeleton, bit-exact round
// trip, parse speed).
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>

#include "mocap/bvh.hpp"
#include "mocap/error.hpp"
#include "mocap/text_reader.hpp"
#include "test_support.hpp"

namespace mocapz {
namespace {

using C = Channel;

std::string bvh_fixture(const std::string& name) { return test::fixtures_dir() + "/bvh/" + name; }
std::string shared_bvh_dir() { return test::shared_data_dir() + "/cmu-bvh"; }

#define MOCAPZ_REQUIRE_SHARED_BVH()                                                   \
  do {                                                                                \
    MOCAPZ_REQUIRE_SHARED_DATA();                                                     \
    if (!std::filesystem::is_directory(shared_bvh_dir()))                             \
      GTEST_SKIP() << "SKIPPED: shared BVH data missing at " << shared_bvh_dir();     \
  } while (0)

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// Model equality, bit for bit (so -0.0 differs from 0.0), except the skeleton name.
void expect_same_motion(const Motion& a, const Motion& b, const std::string& what) {
  SCOPED_TRACE(what);
  ASSERT_TRUE(a.skeleton && b.skeleton);
  const Skeleton& sa = *a.skeleton;
  const Skeleton& sb = *b.skeleton;
  EXPECT_EQ(sa.format, sb.format);
  EXPECT_EQ(sa.cm_per_unit, sb.cm_per_unit);
  ASSERT_EQ(sa.bones.size(), sb.bones.size());
  for (std::size_t i = 0; i < sa.bones.size(); ++i) {
    const Bone& x = sa.bones[i];
    const Bone& y = sb.bones[i];
    EXPECT_EQ(x.name, y.name) << "bone " << i;
    EXPECT_EQ(x.parent, y.parent) << x.name;
    EXPECT_EQ(x.end_site, y.end_site) << x.name;
    EXPECT_EQ(x.dofs, y.dofs) << x.name;
    for (int k = 0; k < 3; ++k) EXPECT_TRUE(same_bits(x.offset[k], y.offset[k])) << x.name;
  }
  EXPECT_EQ(a.fps, b.fps);
  EXPECT_EQ(a.frame_count, b.frame_count);
  ASSERT_EQ(a.values.size(), b.values.size());
  std::size_t differing = 0;
  for (std::size_t i = 0; i < a.values.size(); ++i)
    if (!same_bits(a.values[i], b.values[i])) ++differing;
  EXPECT_EQ(differing, 0u) << "values differ in their bits";
}

void expect_round_trip(const Motion& m, const std::string& path) {
  const std::string text = write_bvh(m);
  Motion back = parse_bvh(text, path);
  expect_same_motion(m, back, "round trip of " + path);
  EXPECT_EQ(write_bvh(back), text) << "writing is not idempotent for " << path;
}

std::vector<C> dofs(std::initializer_list<C> list) { return list; }

// ---- fixtures ---------------------------------------------------------------------------

TEST(BvhTest, TinyFixtureModel) {
  Motion m = read_bvh(bvh_fixture("tiny.bvh"));
  const Skeleton& s = *m.skeleton;
  EXPECT_EQ(s.format, SkeletonFormat::Bvh);
  EXPECT_EQ(s.name, "tiny");
  EXPECT_EQ(s.cm_per_unit, 1.0);
  ASSERT_EQ(s.bones.size(), 4u);
  EXPECT_EQ(s.bones[0].name, "hip");
  EXPECT_EQ(s.bones[0].parent, -1);
  EXPECT_EQ(s.bones[0].dofs, dofs({C::Tx, C::Ty, C::Tz, C::Rz, C::Ry, C::Rx}));
  EXPECT_EQ(s.bones[1].name, "abdomen");
  EXPECT_EQ(s.bones[1].parent, 0);
  EXPECT_EQ(s.bones[1].dofs, dofs({C::Rz, C::Rx, C::Ry}));
  EXPECT_EQ(s.bones[1].offset, Eigen::Vector3d(0, 20.6881, -0.73152));
  EXPECT_EQ(s.bones[2].name, "chest");
  EXPECT_EQ(s.bones[2].parent, 1);
  EXPECT_FALSE(s.bones[2].end_site);
  EXPECT_EQ(s.bones[3].name, "chest_End");
  EXPECT_EQ(s.bones[3].parent, 2);
  EXPECT_TRUE(s.bones[3].end_site);
  EXPECT_TRUE(s.bones[3].dofs.empty());
  EXPECT_EQ(s.bones[3].offset, Eigen::Vector3d(0, 22.1894, -2.19456));
  EXPECT_EQ(s.channel_count(), 12);

  EXPECT_EQ(m.fps, 120.0);  // 1 / 0.00833333, snapped exactly
  EXPECT_EQ(m.frame_count, 4);
  ASSERT_EQ(m.header_lines.size(), 1u);
  EXPECT_EQ(m.header_lines[0], "0.00833333");
  ASSERT_EQ(m.values.size(), 48u);
  EXPECT_EQ(m.frame(0)[0], 57.4159);
  EXPECT_EQ(m.frame(0)[11], 0.0215805);
  EXPECT_EQ(m.frame(3)[0], 55.6625);
  EXPECT_EQ(m.frame(3)[4], -10.1104);
  EXPECT_EQ(m.frame(3)[11], 1.22373);
}

TEST(BvhTest, CrlfFixtureEqualsLf) {
  Motion lf = read_bvh(bvh_fixture("tiny.bvh"));
  Motion crlf = read_bvh(bvh_fixture("tiny_crlf.bvh"));
  // Guard against a checkout that normalised the line ends away.
  ASSERT_NE(read_file(bvh_fixture("tiny_crlf.bvh")).find("\r\n"), std::string::npos);
  ASSERT_EQ(read_file(bvh_fixture("tiny.bvh")).find('\r'), std::string::npos);
  EXPECT_EQ(crlf.skeleton->name, "tiny_crlf");
  expect_same_motion(lf, crlf, "CRLF vs LF");
}

TEST(BvhTest, UnusualChannelOrdersZeroChannelJointChildTranslation) {
  Motion m = read_bvh(bvh_fixture("unusual.bvh"));
  const Skeleton& s = *m.skeleton;
  ASSERT_EQ(s.bones.size(), 6u);
  EXPECT_EQ(s.bones[0].name, "Root");
  EXPECT_EQ(s.bones[0].offset, Eigen::Vector3d(1.5, -2, 30));
  EXPECT_EQ(s.bones[0].dofs, dofs({C::Tz, C::Rx, C::Tx, C::Ry, C::Ty, C::Rz}));
  EXPECT_EQ(s.bones[1].name, "Spine");  // '{' on the JOINT line
  EXPECT_TRUE(s.bones[1].dofs.empty());  // CHANNELS 0
  EXPECT_FALSE(s.bones[1].end_site);
  EXPECT_EQ(s.bones[2].name, "Arm");
  EXPECT_EQ(s.bones[2].parent, 1);
  EXPECT_EQ(s.bones[2].dofs, dofs({C::Ty, C::Rx, C::Rz, C::Ry}));  // translation on a child
  // Two End Sites under Arm; "Arm_End" is a real joint, so they become _End2 and _End3.
  EXPECT_EQ(s.bones[3].name, "Arm_End2");
  EXPECT_EQ(s.bones[4].name, "Arm_End3");
  EXPECT_TRUE(s.bones[3].end_site && s.bones[4].end_site);
  EXPECT_EQ(s.bones[3].parent, 2);
  EXPECT_EQ(s.bones[4].parent, 2);
  EXPECT_EQ(s.bones[4].offset, Eigen::Vector3d(0, 1, 0));
  EXPECT_EQ(s.bones[5].name, "Arm_End");
  EXPECT_FALSE(s.bones[5].end_site);
  EXPECT_EQ(s.bones[5].parent, 1);
  EXPECT_EQ(s.bones[5].dofs, dofs({C::Rx, C::Tz}));
  EXPECT_EQ(s.channel_count(), 12);
  EXPECT_EQ(s.channel_offsets(), (std::vector<int>{0, 6, 6, 10, 10, 10}));

  EXPECT_EQ(m.fps, 25.0);
  EXPECT_EQ(m.header_lines.at(0), "0.04");
  ASSERT_EQ(m.frame_count, 3);
  EXPECT_EQ(m.frame(0)[11], 12.0);
  EXPECT_EQ(m.frame(1)[0], 0.0);
  EXPECT_TRUE(std::signbit(m.frame(1)[0]));  // "-0.0" stays negative zero
  EXPECT_EQ(m.frame(1)[1], 2.5);             // "+2.5"
  EXPECT_EQ(m.frame(1)[2], 1e-3);
  EXPECT_EQ(m.frame(1)[3], -100.0);  // "-1E2"
  EXPECT_EQ(m.frame(2)[4], 1e300);
  EXPECT_EQ(m.frame(2)[5], -1e-300);
  EXPECT_EQ(m.frame(2)[11], 123456789.125);
  expect_round_trip(m, "unusual.bvh");
}

TEST(BvhTest, RealExcerptMatchesSharedSkeleton) {
  Motion m = read_bvh(bvh_fixture("cmu_02_01_first3.bvh"));
  const Skeleton& s = *m.skeleton;
  int joints = 0, end_sites = 0;
  for (std::size_t i = 0; i < s.bones.size(); ++i) {
    const Bone& b = s.bones[i];
    b.end_site ? ++end_sites : ++joints;
    if (i > 0) {
      EXPECT_GE(b.parent, 0);
      EXPECT_LT(b.parent, static_cast<int>(i)) << "parents come first";
      EXPECT_FALSE(s.bones[b.parent].end_site);
      if (!b.end_site) {
        EXPECT_EQ(b.dofs, dofs({C::Rz, C::Rx, C::Ry})) << b.name;
      }
    }
  }
  EXPECT_EQ(joints, 43);
  EXPECT_EQ(end_sites, 14);
  EXPECT_EQ(s.channel_count(), 132);
  EXPECT_EQ(s.bones[0].name, "hip");
  EXPECT_EQ(s.bones[0].dofs, dofs({C::Tx, C::Ty, C::Tz, C::Rz, C::Ry, C::Rx}));
  EXPECT_EQ(s.bones[s.find_bone("leftEye_End")].parent, s.find_bone("leftEye"));
  EXPECT_EQ(s.bones[s.find_bone("lFoot")].offset, Eigen::Vector3d(-0.73152, -45.1104, -5.12064))
      << "the last joint of the file";
  EXPECT_EQ(s.bones.back().name, "lFoot_End");
  EXPECT_EQ(m.fps, 120.0);
  ASSERT_EQ(m.frame_count, 3);
  EXPECT_EQ(m.frame(0)[0], 57.4159);
  EXPECT_EQ(m.frame(0)[12], -2.47945e-15);
  EXPECT_EQ(m.frame(2)[131], 7.51819);
  expect_round_trip(m, "cmu_02_01_first3.bvh");

  // With the shared data present: the excerpt is exactly the first frames of 02_01.
  if (std::filesystem::exists(shared_bvh_dir() + "/02/02_01.bvh")) {
    Motion full = read_bvh(shared_bvh_dir() + "/02/02_01.bvh");
    ASSERT_EQ(full.skeleton->bones.size(), s.bones.size());
    for (std::size_t i = 0; i < s.bones.size(); ++i)
      EXPECT_EQ(full.skeleton->bones[i].offset, s.bones[i].offset);
    for (std::size_t i = 0; i < m.values.size(); ++i) ASSERT_EQ(full.values[i], m.values[i]);
  }
}

TEST(BvhTest, RoundTripFixturesBitExact) {
  for (const char* name : {"tiny.bvh", "tiny_crlf.bvh", "unusual.bvh", "cmu_02_01_first3.bvh"}) {
    Motion m = read_bvh(bvh_fixture(name));
    expect_round_trip(m, name);
  }
}

TEST(BvhTest, WrittenLayout) {
  Motion m = read_bvh(bvh_fixture("tiny_crlf.bvh"));
  std::string text = write_bvh(m);
  EXPECT_EQ(text.find('\r'), std::string::npos);
  EXPECT_EQ(text.rfind("HIERARCHY\nROOT hip\n{\n\tOFFSET 0 0 0\n\tCHANNELS 6 Xposition Yposition "
                       "Zposition Zrotation Yrotation Xrotation\n\tJOINT abdomen\n\t{\n",
                       0),
            0u)
      << text.substr(0, 200);
  EXPECT_NE(text.find("\t\t\tEnd Site\n\t\t\t{\n\t\t\t\tOFFSET 0 22.1894 -2.19456\n\t\t\t}\n"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("\n}\nMOTION\nFrames: 4\nFrame Time: 0.00833333\n"
                      "57.4159 85.1527 -161.151 0 0 0 0.451125 -0.00265138 0.0129081 0.124554 "
                      "-0.00414978 0.0215805\n"),
            std::string::npos)
      << text;
}

Motion parse_text(const std::string& text, const std::string& path = "mem.bvh") {
  return parse_bvh(text, path);
}

std::string one_joint_bvh(const std::string& frame_time, const std::string& frames = "1",
                          const std::string& lines = "1 2 3\n") {
  return "HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 3 Xrotation Yrotation Zrotation\n}\n"
         "MOTION\nFrames: " + frames + "\nFrame Time: " + frame_time + "\n" + lines;
}

TEST(BvhTest, FpsSnapsOnlyNearIntegers) {
  EXPECT_EQ(parse_text(one_joint_bvh("0.0333333")).fps, 30.0);
  EXPECT_EQ(parse_text(one_joint_bvh("0.0166667")).fps, 60.0);
  EXPECT_EQ(parse_text(one_joint_bvh("0.008333333333333333")).fps, 120.0);
  EXPECT_EQ(parse_text(one_joint_bvh("1")).fps, 1.0);
  double ntsc = parse_text(one_joint_bvh("0.0333667")).fps;  // 29.97 Hz is not 30
  EXPECT_NE(ntsc, 30.0);
  EXPECT_NEAR(ntsc, 29.97, 1e-3);
  EXPECT_EQ(parse_text(one_joint_bvh("0.0333")).fps, 1 / 0.0333);  // 30.03: too far from 30
}

TEST(BvhTest, WriterFrameTimeFollowsFps) {
  Motion m = read_bvh(bvh_fixture("tiny.bvh"));
  // Kept text: written verbatim.
  EXPECT_NE(write_bvh(m).find("Frame Time: 0.00833333\n"), std::string::npos);
  // fps changed: the kept text no longer applies; the written value reads back exactly.
  // Integer rates come back exactly (snapped); others within an ulp or two (not every double
  // is 1/t of a double t).
  for (double fps : {60.0, 24.0, 0.5, 29.97, 1000.0 / 7.0, 59.94}) {
    m.fps = fps;
    std::string text = write_bvh(m);
    EXPECT_EQ(text.find("Frame Time: 0.00833333\n"), std::string::npos);
    const double back = parse_text(text).fps;
    if (fps == std::round(fps) || fps == 0.5) {
      EXPECT_EQ(back, fps);
    } else {
      EXPECT_NEAR(back, fps, fps * 5e-16) << text.substr(text.find("Frame Time"), 40);
    }
  }
  m.fps = 60;
  EXPECT_NE(write_bvh(m).find("Frame Time: 0.016666666666666666\n"), std::string::npos);
  // A motion not read from BVH (no header line) gets the shortest exact 1/fps.
  m.header_lines.clear();
  m.fps = 120;
  EXPECT_NE(write_bvh(m).find("Frame Time: 0.008333333333333333\n"), std::string::npos);
}

TEST(BvhTest, WriterReordersANonDepthFirstModel) {
  // Parents-first but not depth-first: root, A, B, A1 (child of A). BVH needs root, A, A1, B.
  auto s = std::make_shared<Skeleton>();
  s->format = SkeletonFormat::Bvh;
  s->name = "order";
  auto add = [&](const char* name, int parent, std::vector<C> d, bool end = false) {
    Bone b;
    b.name = name;
    b.parent = parent;
    b.dofs = std::move(d);
    b.end_site = end;
    b.offset = Eigen::Vector3d(parent + 1, 2, 3);
    s->bones.push_back(b);
  };
  add("root", -1, {C::Tx, C::Rz});
  add("A", 0, {C::Rx});
  add("B", 0, {C::Ry, C::Rz});
  add("A1", 1, {C::Rz});
  Motion m;
  m.skeleton = s;
  m.fps = 60;
  m.frame_count = 2;
  // root(2) A(1) B(2) A1(1) per frame.
  m.values = {1, 2, 3, 4, 5, 6, 11, 12, 13, 14, 15, 16};
  Motion back = parse_text(write_bvh(m), "order.bvh");
  const Skeleton& t = *back.skeleton;
  ASSERT_EQ(t.bones.size(), 4u);
  EXPECT_EQ(t.bones[0].name, "root");
  EXPECT_EQ(t.bones[1].name, "A");
  EXPECT_EQ(t.bones[2].name, "A1");
  EXPECT_EQ(t.bones[2].parent, 1);
  EXPECT_EQ(t.bones[3].name, "B");
  EXPECT_EQ(t.bones[3].parent, 0);
  EXPECT_EQ(t.bones[3].dofs, dofs({C::Ry, C::Rz}));
  EXPECT_EQ(back.values, (std::vector<double>{1, 2, 3, 6, 4, 5, 11, 12, 13, 16, 14, 15}));
}

TEST(BvhTest, WriterRejectsModelsBvhCannotHold) {
  Motion good = read_bvh(bvh_fixture("tiny.bvh"));
  auto with = [&](auto edit) {
    Motion m = good;
    auto s = std::make_shared<Skeleton>(*good.skeleton);
    edit(m, *s);
    m.skeleton = s;
    return m;
  };
  EXPECT_THROW(write_bvh(Motion{}), ContractViolation);
  EXPECT_THROW(write_bvh(with([](Motion& m, Skeleton&) { m.values.pop_back(); })),
               ContractViolation);
  EXPECT_THROW(write_bvh(with([](Motion& m, Skeleton&) { m.fps = 0; })), ContractViolation);
  EXPECT_THROW(write_bvh(with([](Motion&, Skeleton& s) { s.bones[2].name = "abdomen"; })),
               FormatLimitError);
  EXPECT_THROW(write_bvh(with([](Motion&, Skeleton& s) { s.bones[2].name = "two  spaces"; })),
               FormatLimitError);
  EXPECT_THROW(write_bvh(with([](Motion&, Skeleton& s) { s.bones[1].name = "a{b"; })),
               FormatLimitError);
  EXPECT_THROW(write_bvh(with([](Motion&, Skeleton& s) { s.bones[1].parent = -1; })),
               ContractViolation);
  EXPECT_THROW(write_bvh(with([](Motion& m, Skeleton& s) {
                 s.bones[3].dofs = {C::Rx};  // End Site with a channel
                 m.values.resize(m.values.size() + 4);
               })),
               ContractViolation);
  EXPECT_THROW(write_bvh(with([](Motion&, Skeleton& s) {
                 Bone b;
                 b.name = "under_end";
                 b.parent = 3;  // a child of an End Site
                 s.bones.push_back(b);
               })),
               ContractViolation);
  EXPECT_NO_THROW(write_bvh(good));
}

TEST(BvhTest, AcceptsLayoutAndCapitalisationVariants) {
  // BOM, lowercase keywords, '{' on the keyword line, a one-line End Site, a two-word name,
  // mixed line ends and tabs, Frames: 0 with trailing blank lines.
  const std::string text =
      "\xEF\xBB\xBFhierarchy\r\nroot Hips {\n\toffset 1 2 3\r\n\tchannels 3 XPOSITION yrotation "
      "Zrotation\n\tjoint Left Arm\n\t{ OFFSET 4 5 6\n CHANNELS 1 xROTATION\n\t\tend site { "
      "OFFSET 7 8 9 }\n\t}\n}\nmotion\nframes:\t0\nframe time:\t0.1\n\n\r\n";
  Motion m = parse_text(text, "dir.with.dots/variants.bvh");
  const Skeleton& s = *m.skeleton;
  EXPECT_EQ(s.name, "variants");
  ASSERT_EQ(s.bones.size(), 3u);
  EXPECT_EQ(s.bones[0].name, "Hips");
  EXPECT_EQ(s.bones[0].dofs, dofs({C::Tx, C::Ry, C::Rz}));
  EXPECT_EQ(s.bones[1].name, "Left Arm");
  EXPECT_EQ(s.bones[1].offset, Eigen::Vector3d(4, 5, 6));
  EXPECT_EQ(s.bones[1].dofs, dofs({C::Rx}));
  EXPECT_EQ(s.bones[2].name, "Left Arm_End");
  EXPECT_EQ(s.bones[2].offset, Eigen::Vector3d(7, 8, 9));
  EXPECT_EQ(m.frame_count, 0);
  EXPECT_TRUE(m.values.empty());
  EXPECT_EQ(m.fps, 10.0);
  expect_round_trip(m, "variants.bvh");
}

TEST(BvhTest, OptionsAndName) {
  BvhOptions inches;
  inches.cm_per_unit = 2.54;
  Motion m = parse_bvh(one_joint_bvh("0.01"), "/some/where/walk_03.bvh", inches);
  EXPECT_EQ(m.skeleton->name, "walk_03");
  EXPECT_EQ(m.skeleton->cm_per_unit, 2.54);
  EXPECT_EQ(m.fps, 100.0);
  BvhOptions bad;
  bad.cm_per_unit = 0;
  EXPECT_THROW(parse_bvh(one_joint_bvh("0.01"), "x.bvh", bad), ContractViolation);
}

TEST(BvhTest, MissingFileIsInputError) {
  EXPECT_THROW(read_bvh(bvh_fixture("does_not_exist.bvh")), InputError);
}

// ---- the shared CMU BVH set ---------------------------------------------------------------

// Frames per file: the first 17 as in PROVENANCE.md's table, all 64 equal to the number of
// motion lines (counted independently of the `Frames:` header).
const std::map<std::string, int>& expected_frames() {
  static const std::map<std::string, int> table = {
      {"01_01", 2752}, {"01_08", 2611}, {"01_14", 2339}, {"02_01", 344},  {"02_02", 299},
      {"02_03", 174},  {"02_04", 484},  {"02_05", 1855}, {"02_06", 2236}, {"02_07", 2252},
      {"02_08", 1501}, {"02_09", 1034}, {"02_10", 2646}, {"03_01", 433},  {"03_02", 366},
      {"05_01", 599},  {"05_02", 1124}, {"05_03", 435},  {"05_04", 1200}, {"05_05", 916},
      {"05_06", 886},  {"05_07", 1192}, {"05_08", 722},  {"05_09", 1144}, {"05_10", 818},
      {"05_11", 592},  {"05_12", 1355}, {"05_13", 1096}, {"05_14", 643},  {"05_15", 541},
      {"05_16", 526},  {"05_17", 1044}, {"05_18", 1830}, {"05_19", 861},  {"05_20", 1096},
      {"06_02", 722},  {"06_06", 403},  {"06_08", 343},  {"06_14", 480},  {"06_15", 546},
      {"07_01", 317},  {"07_02", 330},  {"07_03", 416},  {"07_04", 450},  {"07_05", 518},
      {"07_06", 418},  {"07_07", 380},  {"07_08", 363},  {"07_09", 307},  {"07_10", 302},
      {"07_11", 316},  {"07_12", 264},  {"09_01", 149},  {"09_02", 131},  {"09_03", 129},
      {"09_04", 138},  {"09_05", 144},  {"09_06", 142},  {"09_07", 139},  {"09_08", 129},
      {"09_09", 153},  {"09_10", 133},  {"09_11", 166},  {"09_12", 1919},
  };
  return table;
}

std::vector<std::string> shared_bvh_files() {
  std::vector<std::string> files;
  for (const auto& e : std::filesystem::recursive_directory_iterator(shared_bvh_dir()))
    if (e.is_regular_file() && e.path().extension() == ".bvh") files.push_back(e.path().string());
  std::sort(files.begin(), files.end());
  return files;
}

TEST(BvhSharedData, EveryFileParsesWithExpectedFramesAndSkeleton) {
  MOCAPZ_REQUIRE_SHARED_BVH();
  const auto files = shared_bvh_files();
  ASSERT_EQ(files.size(), 64u);
  EXPECT_EQ(expected_frames().size(), 64u);
  long long total = 0;
  std::shared_ptr<const Skeleton> first;
  for (const std::string& path : files) {
    SCOPED_TRACE(path);
    Motion m = read_bvh(path);
    const Skeleton& s = *m.skeleton;
    auto it = expected_frames().find(s.name);
    ASSERT_NE(it, expected_frames().end()) << "unexpected file " << s.name;
    EXPECT_EQ(m.frame_count, it->second);
    total += m.frame_count;
    EXPECT_EQ(m.fps, 120.0);
    EXPECT_EQ(m.header_lines.at(0), "0.00833333");
    EXPECT_EQ(s.channel_count(), 132);
    EXPECT_EQ(m.values.size(), std::size_t(m.frame_count) * 132);
    int joints = 0;
    for (const Bone& b : s.bones) joints += b.end_site ? 0 : 1;
    EXPECT_EQ(joints, 43);
    EXPECT_EQ(s.bones.size(), 43u + 14u);
    EXPECT_EQ(s.bones[0].name, "hip");
    EXPECT_EQ(s.bones[0].dofs, dofs({C::Tx, C::Ty, C::Tz, C::Rz, C::Ry, C::Rx}));
    // "One shared skeleton": same names, parents and offsets in every file.
    if (!first) {
      first = m.skeleton;
    } else {
      ASSERT_EQ(s.bones.size(), first->bones.size());
      for (std::size_t i = 0; i < s.bones.size(); ++i) {
        EXPECT_EQ(s.bones[i].name, first->bones[i].name);
        EXPECT_EQ(s.bones[i].parent, first->bones[i].parent);
        EXPECT_EQ(s.bones[i].offset, first->bones[i].offset);
      }
    }
    // Hip height of frame 1 in the plausible centimetre range (docs/METHOD.md §2.3: ~85 cm).
    // Data fact: 07_12 and 09_10 start with the hip ~1 m *below* the floor (Y ~ -94 / -101,
    // rising to ~0 / +24 later): their root translation is offset in the source files.
    if (s.name == "07_12" || s.name == "09_10") {
      EXPECT_LT(m.frame(0)[1], -90.0);
    } else {
      EXPECT_GT(m.frame(0)[1], 50.0);
      EXPECT_LT(m.frame(0)[1], 120.0);
    }
  }
  EXPECT_EQ(total, 50293);
}

TEST(BvhSharedData, ProvenanceTableAgrees) {
  MOCAPZ_REQUIRE_SHARED_BVH();
  std::ifstream in(shared_bvh_dir() + "/PROVENANCE.md");
  ASSERT_TRUE(in) << "PROVENANCE.md missing";
  std::string line;
  int rows = 0;
  while (std::getline(in, line)) {
    // | 02/02_01.bvh | 448810 | 344 | CRLF | ...
    if (line.rfind("| 0", 0) != 0 || line.find(".bvh") == std::string::npos) continue;
    std::istringstream row(line);
    std::string bar, file, bytes, frames;
    row >> bar >> file >> bar >> bytes >> bar >> frames;
    std::string stem = std::filesystem::path(file).stem().string();
    ASSERT_TRUE(expected_frames().count(stem)) << line;
    EXPECT_EQ(expected_frames().at(stem), std::stoi(frames)) << line;
    EXPECT_EQ(read_bvh(shared_bvh_dir() + "/" + file).frame_count, std::stoi(frames)) << line;
    ++rows;
  }
  EXPECT_EQ(rows, 17);
}

TEST(BvhSharedData, RoundTripEveryFileBitExact) {
  MOCAPZ_REQUIRE_SHARED_BVH();
  for (const std::string& path : shared_bvh_files()) {
    Motion m = read_bvh(path);
    const std::string text = write_bvh(m);
    Motion back = parse_bvh(text, path);
    expect_same_motion(m, back, path);
    if (HasFailure()) break;  // one file's report is enough
  }
}

TEST(BvhTest, WriterIndentationStopsGrowingAt32Levels) {
  // A 40-deep chain: one tab per level up to 32, then 32 (the output was depth squared:
  // 1 GB for a 20,000-deep chain). It reads back the same.
  std::string text = "HIERARCHY\nROOT j0\n{\nOFFSET 0 0 0\nCHANNELS 3 Zrotation Yrotation Xrotation\n";
  const int depth = 40;
  for (int i = 1; i < depth; ++i) text += "JOINT j" + std::to_string(i) + "\n{\nOFFSET 0 1 0\nCHANNELS 1 Xrotation\n";
  for (int i = 0; i < depth; ++i) text += "}\n";
  text += "MOTION\nFrames: 1\nFrame Time: 0.01\n" + std::string(2 * (depth + 2), ' ') + "\n";
  for (int i = 0; i < depth + 2; ++i) text[text.size() - 2 - 2 * i] = '0';
  const Motion m = parse_text(text);
  const std::string written = write_bvh(m);
  EXPECT_NE(written.find("\n" + std::string(31, '\t') + "JOINT j31\n"), std::string::npos);
  EXPECT_NE(written.find("\n" + std::string(32, '\t') + "JOINT j32\n"), std::string::npos);
  EXPECT_NE(written.find("\n" + std::string(32, '\t') + "JOINT j39\n"), std::string::npos);
  EXPECT_EQ(written.find(std::string(33, '\t')), std::string::npos);
  const Motion again = parse_text(written, "again.bvh");
  ASSERT_EQ(again.skeleton->bones.size(), m.skeleton->bones.size());
  for (std::size_t i = 0; i < m.skeleton->bones.size(); ++i) EXPECT_EQ(again.skeleton->bones[i].parent, m.skeleton->bones[i].parent);
  EXPECT_EQ(write_bvh(again), written);
}

// Parse speed is measured by bench/bench_parse, not by a timed test.

}  // namespace
}  // namespace mocapz
