// What the two archive fuzz targets share (fuzz_archive: the reader over archive contents
// in memory; fuzz_archive_hdf5: the same through real HDF5 files): the input grammar's
// reader and edge values, and everything the CLI does with an opened archive, with the
// properties it must keep (see fuzz_archive.cpp).
#pragma once
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <functional>
#include <limits>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

#include <filesystem>

#include "archive/archive.hpp"
#include "archive/stored_name.hpp"
#include "cli/output_folder.hpp"
#include "fuzz_support.hpp"
#include "mocap/amc.hpp"
#include "mocap/asf.hpp"
#include "mocap/bvh.hpp"
#include "mocap/convert.hpp"

namespace mocapz_fuzz {

namespace archive = mocapz::archive;

// Operations an input applies at most; motions longer than this are only read, not decoded
// (a constant pose codes in a fraction of a bit per frame: decoding a long claimed motion
// costs time in proportion, not a bug).
constexpr int kMaxOperations = 8;
constexpr int kDecodeFrames = 2000;
// Elements a mutation writes at most (a resize past it leaves the rest unstored).
constexpr std::uint64_t kMaxWritten = 4096;

// ---- reading the input ----------------------------------------------------------------

class Input {
 public:
  Input(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {}
  bool empty() const { return pos_ >= size_; }
  std::uint8_t u8() { return pos_ < size_ ? data_[pos_++] : 0; }
  std::uint16_t u16() { return static_cast<std::uint16_t>(u8() | (u8() << 8)); }
  std::uint32_t u32() { return u16() | (static_cast<std::uint32_t>(u16()) << 16); }
  std::uint64_t u64() { return u32() | (static_cast<std::uint64_t>(u32()) << 32); }
  std::string bytes(std::size_t n) {
    std::string out;
    while (n-- > 0 && pos_ < size_) out += static_cast<char>(data_[pos_++]);
    return out;
  }

 private:
  const std::uint8_t* data_;
  std::size_t size_, pos_ = 0;
};


inline const std::int64_t kIntegers[] = {0,
                                  1,
                                  -1,
                                  2,
                                  3,
                                  4,
                                  11,
                                  12,
                                  13,
                                  16,
                                  17,
                                  63,
                                  64,
                                  65,
                                  127,
                                  255,
                                  256,
                                  32767,
                                  -32768,
                                  65535,
                                  65536,
                                  1000000,
                                  2147483647,
                                  -2147483647 - 1,
                                  2147483648LL,
                                  4294967295LL,
                                  4294967296LL,
                                  std::int64_t(1) << 40,
                                  std::int64_t(1) << 53,
                                  std::numeric_limits<std::int64_t>::max(),
                                  std::numeric_limits<std::int64_t>::min()};
inline const double kDoubles[] = {0.0,
                           -0.0,
                           1.0,
                           -1.0,
                           0.5,
                           2.0,
                           120.0,
                           1e-300,
                           5e-324,
                           1e300,
                           std::numeric_limits<double>::max(),
                           std::numeric_limits<double>::infinity(),
                           -std::numeric_limits<double>::infinity(),
                           std::numeric_limits<double>::quiet_NaN(),
                           1e6,
                           100.0,
                           101.0,
                           0.001};
inline const char* const kStrings[] = {"",
                                "0",
                                "1",
                                "-1",
                                "mocapz",
                                "01_01",
                                "02_01",
                                "cmu/01_01",
                                "a/b",
                                "{}",
                                "[]",
                                "null",
                                "{\"header\":[],\"line_order\":[]}",
                                "{\"header\":[\"x\"],\"line_order\":[0,99]}",
                                "{\"header\":1}",
                                "clip_frames=12",
                                "nan",
                                "inf",
                                "1e309",
                                "\xff\xfe",
                                "MOTION\n",
                                ":hierarchy\n"};
inline const char* const kSettingKeys[] = {"clip_frames",      "marker_offset_cm",  "tolerance_cm",   "clusters",
                                    "pca_rms_fraction", "coefficient_step_fraction", "basis_bits", "mean_step_cm",
                                    "anchor_step_cm",   "anchor_yaw_step_deg", "fixup_trigger_fraction", "seed",
                                    "bezier",           "fixed_components",  "fixups",         "bogus"};
inline const char* const kSettingValues[] = {"0",   "1",    "-1",     "2",    "4",      "64",    "65",  "0.01", "100",
                                      "1e-300", "1e300", "inf", "nan", "0.99", "6", "16",    "17",  "",
                                      "x",   "1.5",  "18446744073709551615", "65535", "0.5", "10", "1e-5"};

template <typename T, std::size_t N>
inline const T& pick(const T (&table)[N], std::uint8_t k) {
  return table[k % N];
}

inline std::int64_t integer_value(Input& in, std::int64_t current, std::uint64_t n) {
  const std::uint8_t sel = in.u8();
  const std::uint64_t raw = in.u64();
  // Steps from the current value wrap (in uint64): it may be INT64_MAX already.
  const auto step = [current](std::int64_t d) {
    return static_cast<std::int64_t>(static_cast<std::uint64_t>(current) + static_cast<std::uint64_t>(d));
  };
  switch (sel % 8) {
    case 0: return step(1);
    case 1: return step(-1);
    case 2: return static_cast<std::int64_t>(n);
    case 3: return static_cast<std::int64_t>(raw);
    case 4: return step(static_cast<std::int8_t>(raw & 0xff));
    default: return pick(kIntegers, static_cast<std::uint8_t>(raw));
  }
}

// The settings attribute's text with one `key=value` line rewritten, duplicated, added or
// emptied (the `setting` operation of both archive targets).
inline std::string edit_settings(Input& in, std::string settings) {
  const std::string key = pick(kSettingKeys, in.u8());
  const std::uint8_t mode = in.u8();
  const std::string value = mode % 4 == 3 ? in.bytes(in.u8() % 24) : std::string(pick(kSettingValues, in.u8()));
  const std::size_t at = settings.find(key + "=");
  const bool whole = at != std::string::npos && (at == 0 || settings[at - 1] == '\n');
  if (mode % 4 == 2 || !whole) {
    settings += key + "=" + value + "\n";  // a duplicate or new line
  } else {
    const std::size_t end = settings.find('\n', at);
    settings.replace(at, (end == std::string::npos ? settings.size() : end) - at,
                     mode % 4 == 1 ? std::string() : key + "=" + value);  // mode 1: an empty line instead
  }
  return settings;
}

inline double double_value(Input& in, double current) {
  const std::uint8_t sel = in.u8();
  const std::uint64_t raw = in.u64();
  switch (sel % 6) {
    case 0: return current * 2;
    case 1: return -current;
    case 2: {
      double d;
      std::memcpy(&d, &raw, sizeof d);
      return d;
    }
    case 3: return current + static_cast<double>(static_cast<std::int8_t>(raw & 0xff));
    default: return pick(kDoubles, static_cast<std::uint8_t>(raw));
  }
}

inline std::string string_value(Input& in) {
  const std::uint8_t sel = in.u8();
  if (sel % 4 == 0) return in.bytes(in.u8() % 64);
  return pick(kStrings, in.u8());
}

// Splices `s`: removes `del` bytes at `at` and inserts `ins` there.
inline void splice(std::string& s, std::size_t at, std::size_t del, const std::string& ins) {
  at = s.empty() ? 0 : at % (s.size() + 1);
  del = std::min(del, s.size() - at);
  s.replace(at, del, ins);
}

// ---- what the CLI does with the archive ------------------------------------------------

inline bool finite(const std::vector<double>& v) {
  return std::all_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); });
}

inline void check_motion(archive::ArchiveReader& reader, int i, const mocapz::Motion& m) {
  const std::string at = "motion " + std::to_string(i) + " (" + reader.names()[i] + "): ";
  FUZZ_CHECK(m.skeleton != nullptr, at + "decoded without a skeleton");
  FUZZ_CHECK(m.frame_count == reader.frames(i),
             at + "decoded " + std::to_string(m.frame_count) + " frames, the index says " + std::to_string(reader.frames(i)));
  FUZZ_CHECK_SAME(m.fps, reader.fps(i), at + "fps");
  FUZZ_CHECK(m.values.size() == static_cast<std::size_t>(m.frame_count) * static_cast<std::size_t>(m.channel_count()),
             at + "values are not frames x channels");
  FUZZ_CHECK(finite(m.values), at + "decoded a non-finite channel value");

  // What extract writes: the motion in its own format, and converted to the other one.
  std::ostringstream csv;
  try {
    if (m.skeleton->format == mocapz::SkeletonFormat::Asf) {
      const std::string amc = mocapz::write_amc(m);
      const std::string asf = reader.skeleton_text(i);
      const std::string bvh = mocapz::write_bvh(mocapz::amc_to_bvh(m).motion);
      FUZZ_CHECK(!amc.empty() && !asf.empty() && !bvh.empty(), at + "empty output");
    } else {
      const std::string bvh = mocapz::write_bvh(m);
      const mocapz::Motion amc = mocapz::bvh_to_amc(m).motion;
      const std::string text = mocapz::write_amc(amc) + mocapz::write_asf(*amc.skeleton);
      FUZZ_CHECK(!bvh.empty() && !text.empty(), at + "empty output");
    }
    mocapz::write_positions_csv(m, csv);
  } catch (const std::exception& e) {  // FormatLimitError or ContractViolation: both a failure here
    fail(at + "a writer refuses the decoded motion: " + e.what());
  }
}

// Property 5: no archive makes extract write outside its folder. Every name the reader
// accepts obeys the stored-name rule, and is written as `extract --all` names its files
// (name + .amc/.asf/.bvh, a few bytes each) through cli::OutputFolder into <scratch>/out,
// which holds a planted symbolic link `link` -> ../outside. Afterwards nothing is in
// <scratch>/outside, nothing but `out` and `outside` in <scratch>, and each file that was
// written is at <scratch>/out/<name> (a write the folder refuses, e.g. through `link`, is
// fine: extract exits 5).
inline void check_output_paths(const archive::ArchiveReader& reader) {
  namespace fs = std::filesystem;
  static const fs::path scratch = [] {
    const char* dir = std::getenv("MOCAPZ_FUZZ_SCRATCH");
    return fs::path(dir && *dir ? dir : "/dev/shm") / ("mocapz-fuzz-out-" + std::to_string(::getpid()));
  }();
  fs::remove_all(scratch);
  fs::create_directories(scratch / "out");
  fs::create_directories(scratch / "outside");
  fs::create_directory_symlink("../outside", scratch / "out" / "link");
  std::vector<fs::path> written;
  {
    const mocapz::cli::OutputFolder folder((scratch / "out").string());
    for (const std::string& name : reader.names()) {
      FUZZ_CHECK(archive::stored_name_problem(name).empty(),
                 "the reader accepted the unsafe name '" + archive::printable_name(name) + "'");
      for (const char* ext : {".amc", ".asf", ".bvh"}) {
        try {
          folder.write(name + ext, "x");
          written.push_back(scratch / "out" / (name + ext));
        } catch (const std::ios_base::failure& e) {
          note("output refused", e.what());
        }
      }
    }
  }
  for (const fs::path& p : written)
    FUZZ_CHECK(fs::is_regular_file(fs::symlink_status(p)), "written file missing at " + p.string());
  for (const fs::directory_entry& e : fs::directory_iterator(scratch))
    FUZZ_CHECK(e.path().filename() == "out" || e.path().filename() == "outside",
               "extract wrote outside its folder: " + e.path().string());
  FUZZ_CHECK(fs::is_empty(scratch / "outside"), "extract wrote through the planted link into " + (scratch / "outside").string());
  fs::remove_all(scratch);
}

// `open` makes the reader (its constructor's ArchiveError is a rejected archive).
inline void use_archive(const std::function<std::unique_ptr<archive::ArchiveReader>()>& open) {
  std::unique_ptr<archive::ArchiveReader> reader;
  try {
    reader = open();
  } catch (const archive::ArchiveError& e) {
    note("rejected", e.what());
    return;
  }
  const int n = reader->motion_count();
  FUZZ_CHECK(n >= 0 && static_cast<std::size_t>(n) == reader->names().size(), "motion_count");
  check_output_paths(*reader);
  // info
  try {
    reader->part_sizes();
    const nlohmann::json manifest = reader->manifest();
    // What `info --json` takes from it.
    (void)manifest.value("settings", nlohmann::json::object());
    (void)manifest.value("totals", nlohmann::json::object());
    (void)manifest.value("motions", nlohmann::json::array());
  } catch (const archive::ArchiveError& e) {
    note("info", e.what());
  }
  for (int i = 0; i < n; ++i) {
    (void)reader->frames(i);
    (void)reader->fps(i);
    (void)reader->format(i);
    try {  // read at the first call (info, view, Python)
      (void)reader->source_path(i);
    } catch (const archive::ArchiveError& e) {
      note("source_path", e.what());
    }
    const int found = reader->find(reader->names()[i]);
    FUZZ_CHECK(found >= 0 && found < n && reader->names()[found] == reader->names()[i],
               "find('" + reader->names()[i] + "') gives " + std::to_string(found));
    try {
      (void)reader->stored_error(i);
    } catch (const archive::ArchiveError& e) {
      note("stored_error", e.what());
    }
    try {  // extract's and info's: error_max_cm alone
      (void)reader->stored_max_error(i);
    } catch (const archive::ArchiveError& e) {
      note("stored_max_error", e.what());
    }
    try {
      (void)reader->skeleton_text(i);
    } catch (const archive::ArchiveError& e) {
      note("skeleton_text", e.what());
    }
  }
  // verify
  try {
    reader->check_all_datasets();
  } catch (const archive::ArchiveError& e) {
    note("check_all_datasets", e.what());
  }
  // verify and extract: every motion
  for (int i = 0; i < n; ++i) {
    try {
      if (reader->frames(i) > kDecodeFrames) {
        const mocapz::codec::EncodedMotion m = reader->read_motion(i);
        FUZZ_CHECK(m.frame_count == reader->frames(i), "read_motion frame count");
        note("read only", reader->names()[i].c_str());
        continue;
      }
      const mocapz::Motion m = reader->decode_motion(i);
      check_motion(*reader, i, m);
      note("decoded", reader->names()[i].c_str());
    } catch (const archive::ArchiveError& e) {
      note("motion rejected", e.what());
    }
  }
}

}  // namespace mocapz_fuzz
