// Archives from others (docs/SECURITY.md): stored names that could point outside the output
// folder make an archive corrupt; sizes the stored bytes cannot back are refused before they
// allocate; --max-memory bounds what one archive may make a reader allocate.
#include <hdf5.h>
#include <unistd.h>

#include <filesystem>
#include <functional>

#include "archive/archive.hpp"
#include "archive/hdf5.hpp"
#include "archive/stored_name.hpp"
#include "test_support.hpp"

namespace fs = std::filesystem;
using namespace mocapz;

TEST(StoredName, NamesMocapzWritesAreAccepted) {
  for (const std::string name : {"07_01", "cmu/07/07_01", "cmu-bvh/02/02_01", "a b/c", "..a/b..", ".hidden/x",
                                 "x.y/z", "caf\xe9/\xff\x80", "ab:c", "9:x", "a/C:x"})
    EXPECT_EQ(archive::stored_name_problem(name), "") << name;
  EXPECT_EQ(archive::stored_name_problem(std::string(250, 'a')), "");
  std::string long_ok;
  while (long_ok.size() + 251 <= archive::kMaxStoredNameBytes) long_ok += std::string(250, 'b') + "/";
  long_ok += "c";
  EXPECT_EQ(archive::stored_name_problem(long_ok), "");
}

TEST(StoredName, EveryWayOutIsRefusedWithItsRule) {
  const std::pair<std::string, std::string> cases[] = {
      {"", "empty name"},
      {"../x", "'..' component"},
      {"a/../../x", "'..' component"},
      {"..", "'..' component"},
      {"a/..", "'..' component"},
      {"/abs/x", "absolute path"},
      {"/", "absolute path"},
      {"a\\..\\x", "backslash"},
      {"C:x", "drive letter ('C:')"},
      {"c:/x", "drive letter"},
      {"a//b", "empty component"},
      {"a/", "empty component"},
      {"./a", "'.' component"},
      {"a/./b", "'.' component"},
      {std::string("a\0b", 3), "NUL byte"},
      {"a\nb", "control byte (\\x0a)"},
      {"a\rb", "control byte"},
      {"a\x1b[2Jb", "control byte (\\x1b)"},
      {"a\x7f", "control byte (\\x7f)"},
      {std::string(251, 'a'), "component longer than 250 bytes (251)"},
      {std::string(archive::kMaxStoredNameBytes + 1, 'a'), "longer than 4096 bytes (4097)"},
      {std::string(65536, 'a'), "longer than 4096 bytes (65536)"}};
  for (const auto& [name, rule] : cases) {
    const std::string why = archive::stored_name_problem(name);
    EXPECT_NE(why.find(rule), std::string::npos) << archive::printable_name(name) << ": " << why;
  }
}

TEST(StoredName, PrintableNameCannotRewriteTheTerminal) {
  EXPECT_EQ(archive::printable_name("a\nb\x1b[0m\\"), "a\\x0ab\\x1b[0m\\x5c");
  EXPECT_EQ(archive::printable_name(std::string("x\0y", 3)), "x\\x00y");
  const std::string shown = archive::printable_name(std::string(65536, 'a'));
  EXPECT_LT(shown.size(), 100u);
  EXPECT_NE(shown.find("(65536 bytes)"), std::string::npos);
}

namespace {

const std::string& frozen() {
  static const std::string path = test::fixtures_dir() + "/archive/format1_two_motions.mcz.h5";
  return path;
}

// A copy of the frozen two-motion archive changed by `edit` (on the open file), as h5py
// would change it: the file stays valid HDF5 with its checksums recomputed.
std::string crafted(const std::string& tag, const std::function<void(hid_t)>& edit) {
  const std::string path = (fs::temp_directory_path() / ("untrusted_" + tag + "_" + std::to_string(::getpid()) + ".h5")).string();
  fs::copy_file(frozen(), path, fs::copy_options::overwrite_existing);
  archive::Handle f(H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT));
  EXPECT_TRUE(f);
  edit(f.get());
  return path;
}

void replace_names(hid_t file, const std::vector<std::string>& names) {
  H5Ldelete(file, "motions/name", H5P_DEFAULT);
  archive::Handle g = archive::open_group(file, "motions");
  archive::write_strings(g.get(), "name", names);
}

// The ArchiveError message of opening `path` and decoding every motion, or "" if accepted.
std::string refusal(const std::string& path, std::uint64_t memory_limit = archive::kDefaultMemoryLimit) {
  try {
    archive::ArchiveReader r(path, memory_limit);
    r.check_all_datasets();
    r.manifest();
    for (int i = 0; i < r.motion_count(); ++i) r.decode_motion(i);
  } catch (const archive::ArchiveError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(UntrustedArchive, TheFrozenArchiveIsAccepted) { EXPECT_EQ(refusal(frozen()), ""); }

TEST(UntrustedArchive, NamesThatLeaveTheFolderMakeTheArchiveCorrupt) {
  const std::pair<std::string, std::string> cases[] = {
      {"../x", "'..' component"},        {"a/../../x", "'..' component"}, {"/abs/x", "absolute path"},
      {"a\\..\\x", "backslash"},         {"C:x", "drive letter"},        {"a\nb", "control byte"},
      {std::string(65536, 'n'), "longer than 4096 bytes"}, {"../../..", "'..' component"}};
  int k = 0;
  for (const auto& [name, rule] : cases) {
    const std::string path = crafted("name" + std::to_string(k++), [&](hid_t f) { replace_names(f, {"02_01", name}); });
    const std::string why = refusal(path);
    EXPECT_NE(why.find("/motions/name[1]"), std::string::npos) << why;
    EXPECT_NE(why.find("not a safe motion name"), std::string::npos) << why;
    EXPECT_NE(why.find(rule), std::string::npos) << archive::printable_name(name) << ": " << why;
    fs::remove(path);
  }
}

TEST(UntrustedArchive, ANulInsideANameIsSeenNotCutOff) {
  // HDF5 pads fixed-length strings with NULs; one followed by more bytes is part of the name
  // (h5py shows it so), and refused, where reading up to the first NUL would have given "x".
  const std::string path = crafted("nul", [](hid_t f) { replace_names(f, {"02_01", std::string("x\0/../../y", 10)}); });
  const std::string why = refusal(path);
  EXPECT_NE(why.find("NUL byte"), std::string::npos) << why;
  EXPECT_NE(why.find("x\\x00/../../y"), std::string::npos) << why;
  fs::remove(path);
}

TEST(UntrustedArchive, MoreFramesThanTheStreamCanCodeAreRefusedBeforeDecoding) {
  // Motion 0 has 69 stream bytes: at most 364 x (69 + 5) frames can be coded in them.
  const std::string path = crafted("frames", [](hid_t f) {
    archive::Handle g = archive::open_group(f, "motions");
    std::vector<std::int32_t> frames = archive::read_vector<std::int32_t>(g.get(), "frames");
    frames[0] = 364 * 74 + 1;
    H5Ldelete(g.get(), "frames", H5P_DEFAULT);
    archive::write_vector(g.get(), "frames", frames);
  });
  const std::string why = refusal(path);
  EXPECT_NE(why.find("claims 26937 frames in 69 stream bytes"), std::string::npos) << why;
  fs::remove(path);
}

TEST(UntrustedArchive, ADatasetLargerThanItsStoredBytesCanInflateToIsRefused) {
  // 2^24 sources of 256 bytes (4 GB) in 256 chunks, each chunk written as 16 stored bytes
  // (direct chunk writes, as a crafted file can have them): every chunk is there, so only
  // the bound on deflate's ratio keeps this from sizing a 4 GB read buffer.
  const std::string path = crafted("inflate", [](hid_t f) {
    H5Ldelete(f, "motions/source", H5P_DEFAULT);
    const hsize_t n = hsize_t(1) << 24, chunk = 1 << 16;
    archive::Handle type(H5Tcopy(H5T_C_S1));
    H5Tset_size(type.get(), 256);
    archive::Handle space(H5Screate_simple(1, &n, nullptr));
    archive::Handle dcpl(H5Pcreate(H5P_DATASET_CREATE));
    H5Pset_chunk(dcpl.get(), 1, &chunk);
    H5Pset_deflate(dcpl.get(), 9);
    archive::Handle ds(H5Dcreate2(f, "motions/source", type.get(), space.get(), H5P_DEFAULT, dcpl.get(), H5P_DEFAULT));
    ASSERT_TRUE(ds);
    const char bytes[16] = {};
    for (hsize_t c = 0; c < n / chunk; ++c) {
      const hsize_t offset = c * chunk;
      ASSERT_GE(H5Dwrite_chunk(ds.get(), H5P_DEFAULT, 0, &offset, sizeof bytes, bytes), 0);
    }
  });
  const std::string why = refusal(path);
  EXPECT_NE(why.find("deflate inflates at most 1032:1"), std::string::npos) << why;
  fs::remove(path);
}

TEST(UntrustedArchive, TheMemoryLimitRefusesBeforeAllocating) {
  // The same archive, accepted at the default limit, refused at 4 KB: each read and decode
  // is checked against the limit first, with a message naming --max-memory.
  const std::string why = refusal(frozen(), 4096);
  EXPECT_NE(why.find("--max-memory"), std::string::npos) << why;
  EXPECT_EQ(refusal(frozen(), std::uint64_t(64) << 20), "");
}

TEST(UntrustedArchive, ExternalLinksAndExternalStorageAreNotFollowed) {
  const std::string outside = (fs::temp_directory_path() / ("untrusted_outside_" + std::to_string(::getpid()))).string();
  {
    std::FILE* f = std::fopen(outside.c_str(), "wb");
    std::fputs("secret text from another file", f);
    std::fclose(f);
  }
  // /skeletons/text kept in an external raw file: extract would copy that file's bytes out.
  const std::string external = crafted("external", [&](hid_t f) {
    H5Ldelete(f, "skeletons/text", H5P_DEFAULT);
    const hsize_t n = 29;
    archive::Handle space(H5Screate_simple(1, &n, nullptr));
    archive::Handle dcpl(H5Pcreate(H5P_DATASET_CREATE));
    H5Pset_external(dcpl.get(), outside.c_str(), 0, n);
    archive::Handle ds(H5Dcreate2(f, "skeletons/text", H5T_NATIVE_UINT8, space.get(), H5P_DEFAULT, dcpl.get(), H5P_DEFAULT));
    ASSERT_TRUE(ds);
  });
  EXPECT_NE(refusal(external).find("stored in external files"), std::string::npos) << refusal(external);
  // /manifest as an external link to another HDF5 file: not opened.
  const std::string linked = crafted("elink", [&](hid_t f) {
    H5Ldelete(f, "manifest", H5P_DEFAULT);
    H5Lcreate_external(frozen().c_str(), "/manifest", f, "manifest", H5P_DEFAULT, H5P_DEFAULT);
  });
  EXPECT_NE(refusal(linked).find("soft or external link"), std::string::npos) << refusal(linked);
  fs::remove(external);
  fs::remove(linked);
  fs::remove(outside);
}
