// A frozen archive of each format version, decoded as it was when it was written (STYLE.md:
// ozz keeps archives of every old version and re-reads them in its tests). The decoder's
// numbers are part of the format: the fix-ups in an archive were computed against exactly
// them (docs/FORMAT.md, "Decoding a motion"), so a change to the decoder that moves them
// would quietly break every archive already written. This test fails first.
//
// tests/fixtures/archive/format1_two_motions.mcz.h5: `mocapz compress` of the fuzz seed's
// two 23-frame excerpts (07_01 AMC, 02_01 BVH; tests/fuzz/make_corpus.sh) at efb8d82,
// format_version 1; format1_two_motions/ holds what `mocapz extract --all` wrote from it at
// eae326e (the AMC and BVH texts carry every value as the shortest exact decimal).
//
// tests/fixtures/archive/format2_three_motions.mcz.h5: format_version 2, written and
// extracted on 2026-12-18 (issue 16's code) from three inputs that use what version 2 added:
// 07_01's first 30 frames (AMC; constant channels stored once in the stream),
// tests/fixtures/bvh/stretching_abdomen.bvh (position channels below the root that change)
// and tests/fixtures/asf_amc/mini.amc with a Latin-1 comment line first ("# capture: J\xfcrgen,
// studio \xb2", stored as bytes_hex) beside a copy of mini.asf.
//
// tests/fixtures/archive/format3_three_motions.mcz.h5: format_version 3, written and extracted
// on 2026-12-18 (issue 17's first part) from what format2_three_motions/ holds (each AMC in a
// folder of its own with its ASF). Format 3 promises the same bits on every machine, so its
// decode must match exactly (the texts hold shortest round-trip decimals).
//
// tests/fixtures/archive/format4_three_motions.mcz.h5: format_version 4, written and extracted
// (`--precision exact`) on 2026-12-20 (issue 13's first part) with `--set clusters=2` from
// the first 150 frames of 07_01 and the other two inputs above: 07_01's clips switch between
// two clusters, both with predicted coefficients and shifted basis components.
//
// tests/fixtures/archive/format4_no_components.mcz.h5: format_version 4, written and extracted
// (`--precision exact`) on 2026-12-22 (issue 13's second part) with the default settings from
// what format4_three_motions/ decodes to (extracted with its skeletons): the choice of
// components by bytes kept none for 07_01's topology (its estimates are in the manifest), the
// other two had none to begin with — every clip its cluster's mean, the fix-ups carry it.
//
// tests/fixtures/archive/format5_no_components.mcz.h5: format_version 5, written and extracted
// (`--precision exact`) on 2026-12-22 (issue 17) with the default settings from what
// format4_no_components/ decodes to (extracted with its skeletons): every clip without
// coefficients, so each frame is its cluster's mean clip solved once with the root solved again
// under the clip's anchor (07_01's ASF root, the BVH's root), and the shared frames of clips
// the later clip's; the fix-ups in segments starting from each codebook's fixup_priors.
//
// tests/fixtures/archive/format6_three_motions.mcz.h5: format_version 6, written and extracted
// (`--precision exact`) on 2026-12-24 (issue 17) with `--set clusters=2 --set
// components_by_bytes=0` from what format4_three_motions/ decodes to (extracted with its
// skeletons): 07_01's topology keeps 6 and 4 components in its two clusters (an entropy-coded
// basis stream per cluster), the fix-ups are format 6's symbols from learnt priors.
//
// tests/fixtures/archive/format7_three_motions.mcz.h5: format_version 7, written and extracted
// (`--precision exact`) on 2026-12-25 (issue 17) with `--set clusters=2 --set
// components_by_bytes=0` from what format4_three_motions.mcz.h5 decodes to (`extract --all
// --precision exact`): format 6's archive with each basis in two interleaved streams (6 and 4
// components) and no bytes for the two codebooks without components; it decodes to the same
// files as format6_three_motions/.
//
// tests/fixtures/archive/format8_three_motions.mcz.h5: format_version 8, written on 2026-12-25
// (issue 17) the same way from the same files: format 7's archive with the per-motion and
// per-skeleton columns as the members of /motions/table and /skeletons/table (41,577 →
// 38,774 bytes); it decodes to the same files as format7_three_motions/.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "archive/archive.hpp"
#include "archive/hdf5.hpp"
#include "mocap/amc.hpp"
#include "mocap/bvh.hpp"
#include "test_support.hpp"

using namespace mocapz;

namespace {

// Largest |a - b| over two motions' values (same frames and channels, or +inf).
double max_difference(const Motion& a, const Motion& b) {
  if (a.frame_count != b.frame_count || a.values.size() != b.values.size()) return INFINITY;
  double worst = 0;
  for (std::size_t i = 0; i < a.values.size(); ++i) worst = std::max(worst, std::abs(a.values[i] - b.values[i]));
  return worst;
}

// Every motion of a frozen archive decodes to the values extract wrote from it then.
// `files`: the folder of what it decoded to (by default the archive's own name).
void expect_decodes_as_when_written(const std::string& name, std::int64_t version, double tolerance = 1e-9,
                                    const std::string& files = "") {
  const std::string path = test::fixtures_dir() + "/archive/" + name + ".mcz.h5";
  const std::string expected_dir = test::fixtures_dir() + "/archive/" + (files.empty() ? name : files) + "/";
  {
    archive::Handle f = archive::open_file(path);
    ASSERT_EQ(archive::get_integer_attribute(f.get(), "format_version"), version);
  }
  archive::ArchiveReader reader(path);
  for (int i = 0; i < reader.motion_count(); ++i) {
    const Motion decoded = reader.decode_motion(i);
    const std::string file = reader.names()[i].substr(reader.names()[i].rfind('/') + 1);
    const Motion expected = reader.format(i) == MotionFormat::Amc
                                ? read_amc(expected_dir + file + ".amc", decoded.skeleton, decoded.fps)
                                : read_bvh(expected_dir + file + ".bvh");
    // Rounding noise (libm's last bit, ~1e-13) passes; a changed method (a Newton step more
    // or less, another projection: ~1e-6 and up) does not. Degrees, and cm for translations.
    EXPECT_LE(max_difference(decoded, expected), tolerance) << name << ": " << reader.names()[i];
  }
}

}  // namespace

TEST(FrozenArchive, FormatVersion1DecodesAsWhenItWasWritten) {
  archive::ArchiveReader reader(test::fixtures_dir() + "/archive/format1_two_motions.mcz.h5");
  ASSERT_EQ(reader.motion_count(), 2);
  expect_decodes_as_when_written("format1_two_motions", 1);
}

TEST(FrozenArchive, FormatVersion2DecodesAsWhenItWasWritten) {
  archive::ArchiveReader reader(test::fixtures_dir() + "/archive/format2_three_motions.mcz.h5");
  ASSERT_EQ(reader.motion_count(), 3);
  // What version 2 added is really in it: a Latin-1 header line, byte for byte, and a BVH
  // joint below the root with position channels.
  const int mini = reader.find("mini_latin1"), bvh = reader.find("stretching_abdomen");
  ASSERT_GE(mini, 0);
  ASSERT_GE(bvh, 0);
  EXPECT_EQ(reader.decode_motion(mini).header_lines.at(0), "# capture: J\xfcrgen, studio \xb2");
  const Motion stretching = reader.decode_motion(bvh);
  bool translates_below_root = false;
  for (std::size_t k = 1; k < stretching.skeleton->bones.size(); ++k)
    for (const Channel c : stretching.skeleton->bones[k].dofs) translates_below_root |= is_translation(c);
  EXPECT_TRUE(translates_below_root);
  expect_decodes_as_when_written("format2_three_motions", 2);
}

TEST(FrozenArchive, FormatVersion3DecodesBitForBitAsWhenItWasWritten) {
  archive::ArchiveReader reader(test::fixtures_dir() + "/archive/format3_three_motions.mcz.h5");
  ASSERT_EQ(reader.motion_count(), 3);
  expect_decodes_as_when_written("format3_three_motions", 3, 0.0);
}

TEST(FrozenArchive, FormatVersion4DecodesBitForBitAsWhenItWasWritten) {
  archive::ArchiveReader reader(test::fixtures_dir() + "/archive/format4_three_motions.mcz.h5");
  ASSERT_EQ(reader.motion_count(), 3);
  // What version 4 added is really in it: shifted basis components, predicted coefficients and
  // a motion whose clips change cluster.
  archive::Handle f = archive::open_file(test::fixtures_dir() + "/archive/format4_three_motions.mcz.h5");
  const std::vector<std::uint8_t> shifts = archive::read_vector<std::uint8_t>(f.get(), "codebooks/0/basis_shift");
  const std::vector<std::uint8_t> predicted = archive::read_vector<std::uint8_t>(f.get(), "codebooks/0/coefficient_predicted");
  EXPECT_GT(*std::max_element(shifts.begin(), shifts.end()), 0);
  EXPECT_GT(std::count(predicted.begin(), predicted.end(), 1), 1);
  expect_decodes_as_when_written("format4_three_motions", 4, 0.0);
}

TEST(FrozenArchive, FormatVersion4WithoutComponentsDecodesBitForBit) {
  archive::ArchiveReader reader(test::fixtures_dir() + "/archive/format4_no_components.mcz.h5");
  ASSERT_EQ(reader.motion_count(), 3);
  archive::Handle f = archive::open_file(test::fixtures_dir() + "/archive/format4_no_components.mcz.h5");
  for (const char* codebook : {"codebooks/0/components", "codebooks/1/components", "codebooks/2/components"}) {
    const std::vector<std::int32_t> components = archive::read_vector<std::int32_t>(f.get(), codebook);
    EXPECT_TRUE(std::all_of(components.begin(), components.end(), [](std::int32_t p) { return p == 0; })) << codebook;
  }
  expect_decodes_as_when_written("format4_no_components", 4, 0.0);
}

TEST(FrozenArchive, FormatVersion5DecodesBitForBit) {
  archive::ArchiveReader reader(test::fixtures_dir() + "/archive/format5_no_components.mcz.h5");
  ASSERT_EQ(reader.motion_count(), 3);
  archive::Handle f = archive::open_file(test::fixtures_dir() + "/archive/format5_no_components.mcz.h5");
  EXPECT_GT(archive::read_vector<std::uint8_t>(f.get(), "codebooks/0/fixup_priors").size(), 100u);
  expect_decodes_as_when_written("format5_no_components", 5, 0.0);
}

TEST(FrozenArchive, FormatVersion6DecodesBitForBit) {
  const std::string path = test::fixtures_dir() + "/archive/format6_three_motions.mcz.h5";
  archive::ArchiveReader reader(path);
  ASSERT_EQ(reader.motion_count(), 3);
  archive::Handle f = archive::open_file(path);
  const std::vector<std::int32_t> components = archive::read_vector<std::int32_t>(f.get(), "codebooks/0/components");
  EXPECT_EQ(components, (std::vector<std::int32_t>{6, 4}));
  EXPECT_GT(archive::read_vector<std::uint8_t>(f.get(), "codebooks/0/basis_stream").size(), 100u);
  EXPECT_GT(archive::read_vector<std::uint8_t>(f.get(), "codebooks/0/fixup_priors").size(), 100u);
  expect_decodes_as_when_written("format6_three_motions", 6, 0.0);
}

TEST(FrozenArchive, FormatVersion7DecodesBitForBit) {
  const std::string path = test::fixtures_dir() + "/archive/format7_three_motions.mcz.h5";
  archive::ArchiveReader reader(path);
  ASSERT_EQ(reader.motion_count(), 3);
  archive::Handle f = archive::open_file(path);
  EXPECT_EQ(archive::read_vector<std::int32_t>(f.get(), "codebooks/0/components"), (std::vector<std::int32_t>{6, 4}));
  EXPECT_GT(archive::read_vector<std::uint8_t>(f.get(), "codebooks/0/basis_stream").size(), 100u);
  EXPECT_TRUE(archive::read_vector<std::uint8_t>(f.get(), "codebooks/1/basis_stream").empty());
  expect_decodes_as_when_written("format7_three_motions", 7, 0.0);
}

TEST(FrozenArchive, FormatVersion8DecodesBitForBit) {
  const std::string path = test::fixtures_dir() + "/archive/format8_three_motions.mcz.h5";
  archive::ArchiveReader reader(path);
  ASSERT_EQ(reader.motion_count(), 3);
  {
    archive::Handle f = archive::open_file(path);
    EXPECT_FALSE(archive::exists(f.get(), "motions/frames"));  // a member of /motions/table now
    EXPECT_TRUE(archive::exists(f.get(), "motions/table"));
    EXPECT_TRUE(archive::exists(f.get(), "skeletons/table"));
  }
  for (int i = 0; i < reader.motion_count(); ++i) EXPECT_GT(reader.frames(i), 0);
  EXPECT_GT(reader.stored_max_error(0), 0.0);
  expect_decodes_as_when_written("format8_three_motions", 8, 0.0, "format7_three_motions");
}
