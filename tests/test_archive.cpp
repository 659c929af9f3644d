// The archive on real CMU motions: what is decoded from the file is what the job encoded,
// the manifest accounts for every input (with checksums matching the data's SHA256SUMS),
// random access needs only the motion asked for, and damage is reported, not decoded.
#include <gtest/gtest.h>

#include <random>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <limits>
#include <sstream>

#include "archive/archive.hpp"
#include "archive/hdf5.hpp"
#include "archive/sha256.hpp"
#include "codec/decoder.hpp"
#include "codec/streams.hpp"
#include "mocap/error.hpp"
#include "mocap/text_reader.hpp"
#include "pipeline/database_job.hpp"
#include "test_support.hpp"

using namespace mocapz;
namespace fs = std::filesystem;

namespace {
struct Built {
  pipeline::JobResult result;
  std::string path;
};

// One archive of subject 07 (10 walks) and a BVH, built once for every test here.
const Built& built() {
  static const Built b = [] {
    Built out;
    pipeline::JobOptions job;
    job.inputs = {test::shared_data_dir() + "/cmu/07", test::shared_data_dir() + "/cmu-bvh/02/02_01.bvh"};
    out.result = pipeline::run_database_job(job);
    out.path = (fs::temp_directory_path() / ("test_archive_" + std::to_string(::getpid()) + ".mcz.h5")).string();
    archive::write_archive(out.path, out.result.contents);
    static std::string to_remove = out.path;
    std::atexit([] { std::remove(to_remove.c_str()); });
    return out;
  }();
  return b;
}
}  // namespace

TEST(Sha256, KnownVectorsAndTheSharedDataChecksums) {
  EXPECT_EQ(archive::sha256_hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(archive::sha256_hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(archive::sha256_hex(std::string(1000, 'a')), "41edece42d63e8d9bf515a9ba6932e1c20cbc9f5a5d134645adb5db1b9737ea3");
  // The SHA-extensions path (where the CPU has it) and the plain code: every length around
  // the block and padding boundaries, and many blocks at once.
  std::mt19937 rng(7);
  for (std::size_t n : {0, 1, 55, 56, 63, 64, 65, 119, 120, 127, 128, 129, 1000, 100003}) {
    std::string text(n, '\0');
    for (char& c : text) c = static_cast<char>(rng());
    EXPECT_EQ(archive::sha256_hex(text), archive::sha256_hex(text, true)) << n;
  }
  EXPECT_EQ(archive::sha256_hex("abc", true), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  MOCAPZ_REQUIRE_SHARED_DATA();
  std::ifstream sums(test::shared_data_dir() + "/cmu/SHA256SUMS");
  int checked = 0;
  for (std::string line; std::getline(sums, line) && checked < 5;) {
    std::istringstream in(line);
    std::string hash, file;
    in >> hash >> file;
    if (file.rfind("./", 0) == 0) file = file.substr(2);
    if (!fs::exists(test::shared_data_dir() + "/cmu/" + file)) continue;
    EXPECT_EQ(archive::sha256_hex(read_file(test::shared_data_dir() + "/cmu/" + file)), hash) << file;
    ++checked;
  }
  EXPECT_EQ(checked, 5);
}

TEST(Archive, DecodesWhatTheJobEncodedAndAccountsForEveryInput) {
  MOCAPZ_REQUIRE_SHARED_DATA();
  const Built& b = built();
  ASSERT_TRUE(b.result.failures.empty());
  archive::ArchiveReader reader(b.path);
  const codec::EncodedDatabase& db = b.result.contents.database;
  ASSERT_EQ(reader.motion_count(), static_cast<int>(db.motions.size()));
  ASSERT_EQ(reader.motion_count(), 11);
  for (int i = 0; i < reader.motion_count(); ++i) {
    const codec::EncodedMotion m = reader.read_motion(i);
    EXPECT_EQ(m.name, db.motions[i].name);
    EXPECT_EQ(m.coefficients, db.motions[i].coefficients);
    EXPECT_EQ(m.anchor_q, db.motions[i].anchor_q);
    const Motion from_file = reader.decode_motion(i);
    const Motion in_memory = codec::decode_motion(db.settings, db.codebooks[db.motions[i].codebook], db.motions[i]);
    EXPECT_EQ(from_file.values, in_memory.values) << m.name;  // bit for bit
    EXPECT_LE(reader.stored_error(i).max_cm, reader.settings().tolerance_cm);
  }
  const nlohmann::json manifest = reader.manifest();
  EXPECT_EQ(manifest["inputs"].size(), 11u);
  for (const auto& input : manifest["inputs"]) {
    EXPECT_EQ(input["status"], "compressed");
    EXPECT_EQ(input["sha256"].get<std::string>(), archive::sha256_hex(read_file(input["path"].get<std::string>())));
  }
  ASSERT_GE(reader.find("07_01"), 0);
  EXPECT_EQ(reader.names()[reader.find("07_01")], "07_01");
  ASSERT_GE(reader.find("02_01"), 0);
  EXPECT_EQ(reader.names()[reader.find("02_01")], "02_01");
  EXPECT_EQ(reader.find("nope"), -1);
}

TEST(Archive, AMemoryBoundLeavesTheArchiveTheSameBytes) {
  // memory_mb puts the clip vectors in a scratch file (docs/PIPELINE.md "Memory"): K-means
  // (K = 3 here), PCA and the encoder then read them from there, to the same bits. Two
  // topologies (ASF and BVH) and the temporary folder the scratch file goes in.
  MOCAPZ_REQUIRE_SHARED_DATA();
  std::string bytes[2];
  for (int bounded = 0; bounded < 2; ++bounded) {
    pipeline::JobOptions job;
    job.inputs = {test::shared_data_dir() + "/cmu/07", test::shared_data_dir() + "/cmu-bvh/02"};
    job.codec.clusters = 3;
    job.memory_mb = bounded ? 64 : 0;
    const pipeline::JobResult result = pipeline::run_database_job(job);
    ASSERT_EQ(result.contents.database.motions.size(), 20u);
    const std::string path =
        (fs::temp_directory_path() / ("test_bound_" + std::to_string(::getpid()) + ".mcz.h5")).string();
    archive::write_archive(path, result.contents);
    bytes[bounded] = read_file(path);
    std::remove(path.c_str());
  }
  EXPECT_TRUE(bytes[0] == bytes[1]) << "the archive changed with memory_mb";
  // A scratch folder that cannot hold the file fails the job before any input is read.
  pipeline::JobOptions job;
  job.inputs = {test::shared_data_dir() + "/cmu/07"};
  job.memory_mb = 64;
  job.scratch_folder = "/nonexistent-mocapz-scratch";
  EXPECT_THROW(pipeline::run_database_job(job), std::runtime_error);
}

TEST(Archive, AWindowOfALongMotionDecodesAsTheWholeMotionsFrames) {
  // Format 5: ArchiveReader::decode_motion of a window reads only the fix-up segments that
  // hold it (codec/streams.hpp); its frames must be the whole decode's, bit for bit.
  MOCAPZ_REQUIRE_SHARED_DATA();
  pipeline::JobOptions job;
  job.inputs = {test::shared_data_dir() + "/cmu/135/135_06.amc"};
  const pipeline::JobResult result = pipeline::run_database_job(job);
  const std::string path = (fs::temp_directory_path() / ("test_window_" + std::to_string(::getpid()) + ".mcz.h5")).string();
  archive::write_archive(path, result.contents);
  archive::ArchiveReader reader(path);
  ASSERT_EQ(reader.motion_count(), 1);
  const Motion whole = reader.decode_motion(0);
  const int channels = whole.channel_count();
  ASSERT_GT(whole.frame_count, 3 * codec::kFixupSegmentFrames);
  for (const codec::FrameWindow w : {codec::FrameWindow{0, 10}, codec::FrameWindow{codec::kFixupSegmentFrames - 5, 10},
                                     codec::FrameWindow{2500, 100}, codec::FrameWindow{whole.frame_count - 1, 1}}) {
    EXPECT_LT(reader.read_motion(0, w).fixups.size(), reader.read_motion(0).fixups.size());
    const Motion part = reader.decode_motion(0, w);
    ASSERT_EQ(part.values.size(), std::size_t(w.count) * channels);
    EXPECT_TRUE(std::equal(part.values.begin(), part.values.end(), whole.values.begin() + std::size_t(w.first) * channels))
        << w.first << "+" << w.count;
  }
  std::remove(path.c_str());
}

TEST(Archive, RejectsWhatIsNotAnArchiveOrIsNewer) {
  MOCAPZ_REQUIRE_SHARED_DATA();
  const Built& b = built();
  EXPECT_THROW(archive::ArchiveReader(test::shared_data_dir() + "/cmu/07/07.asf"), archive::ArchiveError);
  // A copy whose format_version is from the future.
  const std::string newer = b.path + ".newer.h5";
  fs::copy_file(b.path, newer, fs::copy_options::overwrite_existing);
  {
    archive::Handle f(H5Fopen(newer.c_str(), H5F_ACC_RDWR, H5P_DEFAULT));
    ASSERT_TRUE(f);
    H5Adelete(f.get(), "format_version");
    archive::set_attribute(f.get(), "format_version", std::int64_t(99));
  }
  try {
    archive::ArchiveReader r(newer);
    FAIL() << "a newer format was accepted";
  } catch (const archive::ArchiveError& e) {
    EXPECT_NE(std::string(e.what()).find("format_version 99"), std::string::npos) << e.what();
  }
  fs::remove(newer);
}

TEST(Archive, MissingDatasetOrWrongLengthsAreErrors) {
  MOCAPZ_REQUIRE_SHARED_DATA();
  const Built& b = built();
  const std::string damaged = b.path + ".damaged.h5";
  for (const char* what : {"delete-table", "short-table", "table-without-stream-offset", "frames-as-double",
                           "a-string-column", "delete-skeleton-table", "delete-basis", "delete-basis-offsets", "delete-shifts",
                           "short-predicted"}) {
    fs::copy_file(b.path, damaged, fs::copy_options::overwrite_existing);
    {
      archive::Handle f(H5Fopen(damaged.c_str(), H5F_ACC_RDWR, H5P_DEFAULT));
      ASSERT_TRUE(f);
      const std::string w = what;
      const std::size_t motions = archive::dataset_length(f.get(), "motions/name");
      if (w == "delete-table" || w == "short-table" || w == "table-without-stream-offset" || w == "frames-as-double" ||
          w == "a-string-column") {
        // Format 8's table of motions, rebuilt with one thing wrong (the values matter not: it fails first).
        H5Ldelete(f.get(), "motions/table", H5P_DEFAULT);
        const std::size_t rows = w == "short-table" ? 1 : motions;
        const std::vector<std::int32_t> ints(rows, 0);
        const std::vector<double> reals(rows, 120.0);
        const std::vector<std::uint64_t> offsets(rows, 0);
        std::vector<archive::TableColumn> columns;
        for (const char* c : {"skeleton", "codebook", "format", "frames", "first_frame_number", "layout_index"})
          columns.push_back({c, w == "frames-as-double" && std::string(c) == "frames" ? H5T_NATIVE_DOUBLE : H5T_NATIVE_INT32,
                             w == "frames-as-double" && std::string(c) == "frames" ? static_cast<const void*>(reals.data())
                                                                                   : ints.data()});
        for (const char* c : {"fps", "error_rms_cm", "error_p99_cm", "error_max_cm"})
          columns.push_back({c, H5T_NATIVE_DOUBLE, reals.data()});
        if (w != "table-without-stream-offset") columns.push_back({"stream_offset", H5T_NATIVE_UINT64, offsets.data()});
        archive::Handle text(H5Tcopy(H5T_C_S1));  // a member no reader asks for, but not numbers
        H5Tset_size(text.get(), 8);
        const std::vector<char> notes(rows * 8, 'x');
        if (w == "a-string-column") columns.push_back({"note", text.get(), notes.data()});
        archive::Handle g(H5Gopen2(f.get(), "motions", H5P_DEFAULT));
        if (w != "delete-table") archive::write_table(g.get(), "table", rows, columns);
      }
      if (w == "delete-skeleton-table") H5Ldelete(f.get(), "skeletons/table", H5P_DEFAULT);
      if (w == "delete-basis") H5Ldelete(f.get(), "codebooks/0/basis_stream", H5P_DEFAULT);
      if (w == "delete-basis-offsets") H5Ldelete(f.get(), "codebooks/0/basis_stream_offset", H5P_DEFAULT);
      if (w == "delete-shifts") H5Ldelete(f.get(), "codebooks/0/basis_shift", H5P_DEFAULT);
      if (w == "short-predicted") {
        H5Ldelete(f.get(), "codebooks/0/coefficient_predicted", H5P_DEFAULT);
        archive::Handle g(H5Gopen2(f.get(), "codebooks/0", H5P_DEFAULT));
        archive::write_vector<std::uint8_t>(g.get(), "coefficient_predicted", {0, 1});
      }
    }
    EXPECT_THROW(
        {
          archive::ArchiveReader r(damaged);
          for (int i = 0; i < r.motion_count(); ++i) r.decode_motion(i);
        },
        archive::ArchiveError)
        << what;
  }
  fs::remove(damaged);
}

TEST(Archive, FlippedBitsInTheStreamsAreCaughtByChecksums) {
  MOCAPZ_REQUIRE_SHARED_DATA();
  const Built& b = built();
  const std::string damaged = b.path + ".flipped.h5";
  const std::uintmax_t size = fs::file_size(b.path);
  std::vector<std::vector<double>> intact;
  {
    archive::ArchiveReader r(b.path);
    for (int i = 0; i < r.motion_count(); ++i) intact.push_back(r.decode_motion(i).values);
  }
  int caught = 0, tried = 0, harmless = 0;
  for (std::uintmax_t at = size / 10; at < size * 9 / 10; at += size / 16) {
    fs::copy_file(b.path, damaged, fs::copy_options::overwrite_existing);
    {
      std::fstream f(damaged, std::ios::in | std::ios::out | std::ios::binary);
      f.seekg(static_cast<std::streamoff>(at));
      char c = 0;
      f.read(&c, 1);
      c = static_cast<char>(c ^ 0x5a);
      f.seekp(static_cast<std::streamoff>(at));
      f.write(&c, 1);
    }
    ++tried;
    try {
      archive::ArchiveReader r(damaged);
      r.check_all_datasets();
      bool same = r.motion_count() == static_cast<int>(intact.size());
      for (int i = 0; same && i < r.motion_count(); ++i) same = r.decode_motion(i).values == intact[i];
      EXPECT_TRUE(same) << "a flipped byte at " << at << " changed what decodes, unreported";
      harmless += same;
    } catch (const archive::ArchiveError&) {
      ++caught;
    }
  }
  fs::remove(damaged);
  // A flipped byte in checksummed raw data or HDF5 metadata is reported; one in the slack of
  // HDF5's metadata blocks (zeros nothing reads) changes nothing. Most land in data.
  EXPECT_EQ(caught + harmless, tried);
  EXPECT_GE(caught, tried - 2);
}

TEST(Archive, ReadingOneMotionLoadsOnlyTheClustersItUses) {
  // With several clusters, random access reads the mean and basis of the clusters the motion
  // uses (hyperslabs), not the whole codebook; the decode is still what the job encoded.
  MOCAPZ_REQUIRE_SHARED_DATA();
  pipeline::JobOptions job;
  job.inputs = {test::shared_data_dir() + "/cmu/07"};
  job.codec.clusters = 12;
  const pipeline::JobResult result = pipeline::run_database_job(job);
  const std::string path = (fs::temp_directory_path() / ("test_clusters_" + std::to_string(::getpid()) + ".mcz.h5")).string();
  archive::write_archive(path, result.contents);
  const codec::EncodedDatabase& db = result.contents.database;
  ASSERT_EQ(db.codebooks.at(0).clusters.size(), 12u);
  int partial = 0;
  for (int i = 0; i < static_cast<int>(db.motions.size()); ++i) {
    archive::ArchiveReader reader(path);
    const Motion decoded = reader.decode_motion(i);
    const std::set<int> used(db.motions[i].cluster.begin(), db.motions[i].cluster.end());
    const codec::Codebook& cb = reader.codebook_of(i);
    for (int c = 0; c < 12; ++c) EXPECT_EQ(cb.clusters[c].loaded(), used.count(c) == 1) << "motion " << i << " cluster " << c;
    partial += used.size() < 12 ? 1 : 0;
    const Motion expected = codec::decode_motion(db.settings, db.codebooks[0], db.motions[i]);
    EXPECT_EQ(decoded.values, expected.values) << db.motions[i].name;
  }
  EXPECT_GT(partial, 0);  // some motion uses fewer than all clusters
  std::remove(path.c_str());
}

TEST(Job, ValuesDroppedAfterTheirClipsAreReadAgainAndAChangedFileIsRefused) {
  // The job builds each motion's clips as soon as it is parsed and drops its values; the
  // encode stage reads the file again, and refuses one that changed meanwhile.
  MOCAPZ_REQUIRE_SHARED_DATA();
  const fs::path dir = fs::temp_directory_path() / ("test_reload_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  fs::copy_file(test::shared_data_dir() + "/cmu/07/07.asf", dir / "07.asf", fs::copy_options::overwrite_existing);
  fs::copy_file(test::shared_data_dir() + "/cmu/07/07_01.amc", dir / "07_01.amc", fs::copy_options::overwrite_existing);
  pipeline::JobOptions job;
  job.inputs = {dir.string()};
  pipeline::ParsedInputs inputs = pipeline::read_inputs(job, true);
  ASSERT_EQ(inputs.motions.size(), 1u);
  EXPECT_TRUE(inputs.motions[0].motion.values.empty());
  ASSERT_EQ(inputs.clip_blocks.size(), 1u);
  EXPECT_FALSE(inputs.clip_blocks[0].rows.empty());
  const Motion again = pipeline::reload_motion(inputs, 0, job.load);
  const pipeline::ParsedInputs kept = pipeline::read_inputs(job);
  EXPECT_EQ(again.values, kept.motions[0].motion.values);
  EXPECT_EQ(again.skeleton, inputs.motions[0].motion.skeleton);  // the same skeleton object
  { std::ofstream(dir / "07_01.amc", std::ios::app) << "\n"; }   // one byte more
  EXPECT_THROW(pipeline::reload_motion(inputs, 0, job.load), InputError);
  fs::remove_all(dir);
}

namespace {
// Element `index` of a 1-D dataset set to `value` (converted by HDF5 to the dataset's type).
template <typename T>
void set_element(hid_t file, const char* dataset, hsize_t index, T value, hid_t type) {
  // "motions/table.frames": the member of a format-8 table (written alone: HDF5 keeps the others)
  const std::string path = dataset;
  const std::size_t dot = path.find('.', path.rfind('/') + 1);
  archive::Handle ds(H5Dopen2(file, path.substr(0, dot).c_str(), H5P_DEFAULT));
  archive::Handle member(H5Tcreate(H5T_COMPOUND, H5Tget_size(type)));
  if (dot != std::string::npos) H5Tinsert(member.get(), path.substr(dot + 1).c_str(), 0, type);
  archive::Handle space(H5Dget_space(ds.get()));
  const hsize_t one = 1;
  H5Sselect_hyperslab(space.get(), H5S_SELECT_SET, &index, nullptr, &one, nullptr);
  archive::Handle memory(H5Screate_simple(1, &one, nullptr));
  ASSERT_GE(H5Dwrite(ds.get(), dot != std::string::npos ? member.get() : type, memory.get(), space.get(), H5P_DEFAULT,
                     &value), 0) << dataset;
}
}  // namespace

// What tests/fuzz/fuzz_archive found (docs/RELIABILITY.md): values the checks let through
// that then crashed, overflowed or escaped as another exception type further on.
TEST(Archive, DamageFoundByFuzzingIsAnArchiveError) {
  MOCAPZ_REQUIRE_SHARED_DATA();
  const Built& b = built();
  int bvh_motion = -1, bvh_skeleton = -1;
  {
    archive::ArchiveReader r(b.path);
    for (int i = 0; i < r.motion_count(); ++i)
      if (r.format(i) == MotionFormat::Bvh) bvh_motion = i;
    ASSERT_GE(bvh_motion, 0);
    archive::Handle f = archive::open_file(b.path);
    const archive::StoredDataset table = archive::open_stored_dataset(f.get(), "motions/table");
    archive::read_column_into(archive::read_stored_table(table, "motions/table"), "motions/table", "skeleton",
                              H5T_NATIVE_INT32, bvh_motion, 1, &bvh_skeleton);
  }
  const std::string damaged = b.path + ".fuzzed.h5";
  const std::pair<std::string, std::string> cases[] = {
      {"fps-denormal", "bad index row"},          {"frames-past-2^30", "bad index row"},
      {"first-frame-at-int-max", "bad index row"}, {"frames-not-stored", "not all stored"},
      {"bvh-cm-per-unit-nan", "cm_per_unit"},     {"bvh-cm-per-unit-denormal", "cm_per_unit"},
      {"skeleton-format-7", "neither 0 (ASF) nor 1 (BVH)"},
      {"manifest-is-an-array", "not a JSON object"}, {"format-version-two-values", "expected one value"},
      {"line-order-8.26e101", "not a bone index"}, {"line-order-2.5", "not a bone index"},
      {"line-order-4294967297", "not a bone index"}, {"line-order-{}", "not a bone index"},
      {"line-order-as-object", "not an array"},
      {"clip-frames-2^32+12", "clip_frames = 4294967308 is outside [4, 64]"},
      {"layout-index-past-the-layouts", "is not a row of /motions/layout"},
      {"layout-index-negative", "is not a row of /motions/layout"}};
  for (const auto& [what, message] : cases) {
    fs::copy_file(b.path, damaged, fs::copy_options::overwrite_existing);
    {
      archive::Handle f(H5Fopen(damaged.c_str(), H5F_ACC_RDWR, H5P_DEFAULT));
      ASSERT_TRUE(f);
      const hid_t id = f.get();
      if (what == "fps-denormal") set_element(id, "motions/table.fps", 0, 5e-324, H5T_NATIVE_DOUBLE);  // 1/fps = inf
      if (what == "frames-past-2^30") set_element(id, "motions/table.frames", 0, (1 << 30) + 1, H5T_NATIVE_INT);
      if (what == "first-frame-at-int-max")  // AMC frame numbers first + i overflowed in write_amc
        set_element(id, "motions/table.first_frame_number", 0, std::numeric_limits<int>::max(), H5T_NATIVE_INT);
      if (what == "frames-not-stored") {  // 2^31 rows claimed, one chunk written: was an 8 GB allocation
        archive::Handle row_type;
        {
          archive::Handle old(H5Dopen2(id, "motions/table", H5P_DEFAULT));
          row_type = archive::Handle(H5Dget_type(old.get()));
        }
        H5Ldelete(id, "motions/table", H5P_DEFAULT);
        const hsize_t n = hsize_t(1) << 31, unlimited = H5S_UNLIMITED, chunk = 1024;
        archive::Handle space(H5Screate_simple(1, &n, &unlimited));
        archive::Handle dcpl(H5Pcreate(H5P_DATASET_CREATE));
        H5Pset_chunk(dcpl.get(), 1, &chunk);
        archive::Handle ds(H5Dcreate2(id, "motions/table", row_type.get(), space.get(), H5P_DEFAULT, dcpl.get(), H5P_DEFAULT));
        ASSERT_TRUE(ds);
        set_element(id, "motions/table.frames", 0, 100, H5T_NATIVE_INT);
      }
      if (what == "bvh-cm-per-unit-nan")  // was std::invalid_argument from parse_bvh's options
        set_element(id, "skeletons/table.cm_per_unit", hsize_t(bvh_skeleton), std::nan(""), H5T_NATIVE_DOUBLE);
      if (what == "bvh-cm-per-unit-denormal")  // a skeleton scaled to nothing decoded to NaN
        set_element(id, "skeletons/table.cm_per_unit", hsize_t(bvh_skeleton), 1e-321, H5T_NATIVE_DOUBLE);
      if (what == "skeleton-format-7")  // was read as BVH
        set_element(id, "skeletons/table.format", hsize_t(bvh_skeleton), 7, H5T_NATIVE_INT);
      if (what == "format-version-two-values") {  // H5Aread wrote 16 bytes into an int64 on the stack
        H5Adelete(id, "format_version");
        const hsize_t two = 2;
        archive::Handle space(H5Screate_simple(1, &two, nullptr));
        archive::Handle attr(H5Acreate2(id, "format_version", H5T_NATIVE_INT64, space.get(), H5P_DEFAULT, H5P_DEFAULT));
        const std::int64_t values[2] = {1, 1};
        ASSERT_GE(H5Awrite(attr.get(), H5T_NATIVE_INT64, values), 0);
      }
      if (what.rfind("line-order-", 0) == 0) {  // 8.26e101 was UB in get<int>() (fuzz_archive, UBSan)
        const std::string order = what == "line-order-as-object" ? R"({"0": 0})" : "[0, " + what.substr(11) + "]";
        const int n = static_cast<int>(archive::dataset_length(id, "motions/layout"));
        H5Ldelete(id, "motions/layout", H5P_DEFAULT);
        archive::Handle g = archive::open_group(id, "motions");
        archive::write_strings(g.get(), "layout",
                               std::vector<std::string>(n, R"({"header": [], "line_order": )" + order + "}"));
      }
      if (what == "clip-frames-2^32+12") {  // was narrowed to int first: 12, accepted
        archive::Handle g = archive::open_group(id, "codebooks/0");
        H5Adelete(g.get(), "clip_frames");
        archive::set_attribute(g.get(), "clip_frames", (std::int64_t(1) << 32) + 12);
      }
      if (what == "layout-index-past-the-layouts")  // format 7: a layout per distinct one, indexed
        set_element(id, "motions/table.layout_index", 0, 1 << 20, H5T_NATIVE_INT);
      if (what == "layout-index-negative") set_element(id, "motions/table.layout_index", 0, -1, H5T_NATIVE_INT);
      if (what == "manifest-is-an-array") {  // `info` took a type_error from manifest.value(...)
        H5Ldelete(id, "manifest", H5P_DEFAULT);
        archive::write_string(id, "manifest", "[]");
      }
    }
    try {
      archive::ArchiveReader r(damaged);
      r.manifest();
      for (int i = 0; i < r.motion_count(); ++i) r.decode_motion(i);
      ADD_FAILURE() << what << ": accepted";
    } catch (const archive::ArchiveError& e) {
      EXPECT_NE(std::string(e.what()).find(message), std::string::npos) << what << ": " << e.what();
    } catch (const std::exception& e) {
      ADD_FAILURE() << what << ": not an ArchiveError: " << e.what();
    }
  }
  fs::remove(damaged);
}
