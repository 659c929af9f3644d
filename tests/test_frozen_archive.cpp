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

const std::string kArchive = test::fixtures_dir() + "/archive/format1_two_motions.mcz.h5";
const std::string kExpected = test::fixtures_dir() + "/archive/format1_two_motions/";

// Largest |a - b| over two motions' values (same frames and channels, or +inf).
double max_difference(const Motion& a, const Motion& b) {
  if (a.frame_count != b.frame_count || a.values.size() != b.values.size()) return INFINITY;
  double worst = 0;
  for (std::size_t i = 0; i < a.values.size(); ++i) worst = std::max(worst, std::abs(a.values[i] - b.values[i]));
  return worst;
}

}  // namespace

TEST(FrozenArchive, FormatVersion1DecodesAsWhenItWasWritten) {
  {
    archive::Handle f = archive::open_file(kArchive);
    ASSERT_EQ(archive::get_integer_attribute(f.get(), "format_version"), 1);
  }
  archive::ArchiveReader reader(kArchive);
  ASSERT_EQ(reader.motion_count(), 2);
  for (int i = 0; i < reader.motion_count(); ++i) {
    const Motion decoded = reader.decode_motion(i);
    const std::string name = reader.names()[i].substr(reader.names()[i].rfind('/') + 1);
    const Motion expected = reader.format(i) == MotionFormat::Amc
                                ? read_amc(kExpected + name + ".amc", decoded.skeleton, decoded.fps)
                                : read_bvh(kExpected + name + ".bvh");
    // Rounding noise (libm's last bit, ~1e-13) passes; a changed method (a Newton step more
    // or less, another projection: ~1e-6 and up) does not. Degrees, and cm for translations.
    EXPECT_LT(max_difference(decoded, expected), 1e-9) << reader.names()[i];
  }
}
