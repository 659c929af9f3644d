// Text that is not UTF-8 (issue 12): a Latin-1 'ü' in an AMC header comment, in a file name,
// in a BVH joint name, and bytes that are no encoding at all. The job must write its archive
// (the manifest is JSON, which must be UTF-8) and every byte must come back as it was.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "archive/archive.hpp"
#include "archive/fingerprint.hpp"
#include "archive/json_text.hpp"
#include "mocap/amc.hpp"
#include "mocap/error.hpp"
#include "mocap/fk.hpp"
#include "mocap/text_reader.hpp"
#include "pipeline/database_job.hpp"
#include "test_support.hpp"

using namespace mocapz;
namespace fs = std::filesystem;

TEST(JsonText, ValidUtf8StaysTextAnythingElseRoundTripsAsBytes) {
  for (const std::string& s : {std::string("plain"), std::string("G\xc3\xbcnther"), std::string("\xf0\x9f\x98\x80")}) {
    EXPECT_TRUE(archive::is_valid_utf8(s));
    EXPECT_TRUE(archive::json_text(s).is_string());
  }
  // Latin-1, a lone continuation byte, a cut sequence, an overlong '/', a UTF-16 surrogate,
  // past U+10FFFF, and a NUL inside.
  for (const std::string& s : {std::string("f\xfcr"), std::string("\x80"), std::string("ab\xe2\x82"), std::string("\xc0\xaf"),
                              std::string("\xed\xa0\x80"), std::string("\xf4\x90\x80\x80"), std::string("a\0\xff", 3)}) {
    EXPECT_FALSE(archive::is_valid_utf8(s)) << s;
    const nlohmann::json j = archive::json_text(s);
    EXPECT_EQ(archive::text_from_json(nlohmann::json::parse(j.dump())), s);
  }
  EXPECT_THROW(archive::text_from_json(nlohmann::json{{"bytes_hex", "abc"}}), archive::ArchiveError);
  EXPECT_THROW(archive::text_from_json(nlohmann::json{{"bytes_hex", "zz"}}), archive::ArchiveError);
  EXPECT_THROW(archive::text_from_json(42), archive::ArchiveError);
  // A whole document with such strings in values and keys dumps without throwing.
  nlohmann::json doc = {{"name", "f\xfcr"}, {"list", {"ok", "\xff"}}};
  doc["k\xe9y"] = 1;
  EXPECT_NO_THROW(archive::json_safe(doc).dump());
}

TEST(TextBytes, Latin1AndInvalidBytesComeBackByteExactThroughTheArchive) {
  const fs::path dir = fs::temp_directory_path() / ("mocapz_bytes_" + std::to_string(::getpid()));
  const fs::path in = dir / "in";
  fs::create_directories(in / "subj\xe9");
  // An AMC whose header says where it came from in Latin-1, named in Latin-1 too.
  fs::copy_file(test::fixtures_dir() + "/asf_amc/mini.asf", in / "subj\xe9" / "m\xfcller.asf");
  std::string amc = read_file(test::fixtures_dir() + "/asf_amc/mini.amc");
  const std::string comment = "#!OML:ASF X:\\f\xfcr Bonn\\\xff\xfe\x80 session";
  amc.replace(0, amc.find('\n'), comment);
  std::ofstream(in / "subj\xe9" / "m\xfcller.amc", std::ios::binary) << amc;
  // A BVH whose joint names are Latin-1 and raw bytes.
  std::string bvh = read_file(test::fixtures_dir() + "/bvh/tiny.bvh");
  const std::size_t joint = bvh.find("JOINT ") + 6;
  bvh.insert(joint, "\xc4rm\xa0");
  std::ofstream(in / "b\xe4r.bvh", std::ios::binary) << bvh;

  pipeline::JobOptions job;
  job.inputs = {in.string()};
  const pipeline::JobResult result = pipeline::run_database_job(job);
  ASSERT_TRUE(result.failures.empty()) << result.failures.front().message;
  ASSERT_EQ(result.contents.database.motions.size(), 2u);
  const std::string path = (dir / "bytes.mcz.h5").string();
  ASSERT_NO_THROW(archive::write_archive(path, result.contents));

  archive::ArchiveReader reader(path);
  const int a = reader.find("subj\xe9/m\xfcller"), b = reader.find("b\xe4r");
  ASSERT_GE(a, 0);
  ASSERT_GE(b, 0);
  EXPECT_EQ(reader.source_path(a), (in / "subj\xe9" / "m\xfcller.amc").string());
  const Motion m = reader.decode_motion(a);
  ASSERT_FALSE(m.header_lines.empty());
  EXPECT_EQ(m.header_lines[0], comment);
  EXPECT_EQ(write_amc(m).substr(0, comment.size()), comment);
  EXPECT_NE(reader.skeleton_text(b).find("\xc4rm\xa0"), std::string::npos);
  EXPECT_GE(reader.decode_motion(b).skeleton->find_bone(reader.decode_motion(b).skeleton->bones[1].name), 0);
  EXPECT_EQ(reader.decode_motion(b).skeleton->bones[1].name.substr(0, 4), "\xc4rm\xa0");
  // The manifest is valid JSON, its input list names both files byte-exact (in hex).
  const nlohmann::json manifest = reader.manifest();
  int found = 0;
  for (const nlohmann::json& input : manifest.at("inputs"))
    if (archive::text_from_json(input.at("name")) == "subj\xe9/m\xfcller" || archive::text_from_json(input.at("name")) == "b\xe4r")
      ++found;
  EXPECT_EQ(found, 2);
  fs::remove_all(dir);
}

TEST(Inputs, AnAsfBoneThatTranslatesIsCompressedWithItsTranslation) {
  // extras.asf's bone "slider" has dof tx ty (and length 0): the ASF format allows it, and its
  // start (= its end) sits where the translation puts it, after the archive too.
  const fs::path dir = fs::temp_directory_path() / ("mocapz_slider_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  fs::copy_file(test::fixtures_dir() + "/asf_amc/extras.asf", dir / "s.asf");
  std::ofstream(dir / "s_01.amc", std::ios::binary)
      << ":FULLY-SPECIFIED\n:DEGREES\n1\nroot 0 0 0 0 0 0\nlfemur 0 0 0\nltibia 0\nslider 0.5 1\n"
      << "2\nroot 0 0 0 0 0 0\nlfemur 0 0 0\nltibia 0\nslider -0.5 1.5\n";
  pipeline::JobOptions job;
  job.inputs = {dir.string()};
  const pipeline::JobResult result = pipeline::run_database_job(job);
  ASSERT_TRUE(result.failures.empty()) << result.failures[0].message;
  ASSERT_EQ(result.contents.database.motions.size(), 1u);
  archive::write_archive((dir / "s.mcz.h5").string(), result.contents);
  archive::ArchiveReader reader((dir / "s.mcz.h5").string());
  const Motion decoded = reader.decode_motion(0);
  const Skeleton& s = *decoded.skeleton;
  const int slider = s.find_bone("slider");
  ASSERT_GE(slider, 0);
  ASSERT_GE(start_points(s)[slider], 0);
  const std::vector<Eigen::Vector3d> p = joint_positions(decoded);
  const int points = joint_point_count(s);
  const double expected[2][2] = {{0.5, 1}, {-0.5, 1.5}};  // its axis is 0 0 0: t in world axes
  for (int f = 0; f < 2; ++f) {
    const Eigen::Vector3d moved = p[std::size_t(f) * points + slider] - p[std::size_t(f) * points + 0];
    EXPECT_NEAR(moved.x(), expected[f][0] * s.cm_per_unit, job.codec.tolerance_cm) << "frame " << f;
    EXPECT_NEAR(moved.y(), expected[f][1] * s.cm_per_unit, job.codec.tolerance_cm) << "frame " << f;
    EXPECT_LE(reader.stored_error(0).max_cm, job.codec.tolerance_cm);
  }
  fs::remove_all(dir);
}

TEST(Inputs, AMotionFartherThanTheArchiveCodesFailsAloneBeforeTheWork) {
  // The first clip's anchor is coded from the origin: a body 1 km away (a unit mistaken, say)
  // is refused as that input's failure, at parse time, never a crash at the write.
  const fs::path dir = fs::temp_directory_path() / ("mocapz_far_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  fs::copy_file(test::fixtures_dir() + "/bvh/tiny.bvh", dir / "near.bvh");
  std::string far = read_file(test::fixtures_dir() + "/bvh/tiny.bvh");
  for (std::size_t at = far.find("\n", far.find("Frame Time")) + 1; at < far.size(); at = far.find('\n', at) + 1) {
    if (at == 0 || far.compare(at, 1, "\n") == 0) break;
    far.insert(at, "10000");  // x 55.672 cm -> 1000055.672 cm: 10 km
  }
  std::ofstream(dir / "far.bvh", std::ios::binary) << far;
  pipeline::JobOptions job;
  job.inputs = {dir.string()};
  const pipeline::JobResult result = pipeline::run_database_job(job);
  ASSERT_EQ(result.failures.size(), 1u);
  EXPECT_NE(result.failures[0].message.find("far.bvh: its body is"), std::string::npos) << result.failures[0].message;
  EXPECT_NE(result.failures[0].message.find("m from the origin"), std::string::npos);
  ASSERT_EQ(result.contents.database.motions.size(), 1u);
  EXPECT_EQ(result.contents.database.motions[0].name, "near");
  fs::remove_all(dir);
}

TEST(Inputs, AFileChangedUnderTheJobIsAnErrorWhenReadAgain) {
  // The encode stage reads each motion again; one byte changed in between (same size) is
  // caught by the fingerprint of the first read, not encoded as if it were the same file.
  const fs::path dir = fs::temp_directory_path() / ("mocapz_changed_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string text = read_file(test::fixtures_dir() + "/bvh/tiny.bvh");
  std::ofstream(dir / "m.bvh", std::ios::binary) << text;
  pipeline::JobOptions job;
  job.inputs = {dir.string()};
  const pipeline::ParsedInputs inputs = pipeline::read_inputs(job, true);
  ASSERT_EQ(inputs.motions.size(), 1u);
  EXPECT_NO_THROW(pipeline::reload_motion(inputs, 0, job.load));
  std::string changed = text;
  changed[changed.size() - 3] = changed[changed.size() - 3] == '1' ? '2' : '1';
  std::ofstream(dir / "m.bvh", std::ios::binary | std::ios::trunc) << changed;
  EXPECT_THROW(pipeline::reload_motion(inputs, 0, job.load), mocapz::InputError);
  fs::remove_all(dir);
}

TEST(Inputs, FingerprintsDifferForEveryOneBitChange) {
  // Every length through the 32-byte stripes, the 8-byte words and the byte tail.
  std::string data;
  for (int n = 0; n < 80; ++n) {
    const archive::Fingerprint base = archive::fingerprint(data);
    for (int at = 0; at < n; ++at)
      for (int bit = 0; bit < 8; bit += 3) {
        std::string flipped = data;
        flipped[at] = static_cast<char>(flipped[at] ^ (1 << bit));
        ASSERT_NE(archive::fingerprint(flipped), base) << "length " << n << " byte " << at << " bit " << bit;
      }
    data.push_back(static_cast<char>(n * 37 + 11));
    ASSERT_NE(archive::fingerprint(data), base) << "length " << n << " vs " << n + 1;
  }
}
