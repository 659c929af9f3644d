// The mocapz archive (docs/FORMAT.md is the contract): one HDF5 file with the settings, each
// distinct skeleton's original text, one codebook per topology, every motion's entropy-coded
// stream and index row, and a JSON manifest. Random access: a motion is one slice of
// /motions/stream plus its codebook and skeleton, read by hyperslab and cached.
#pragma once
#include <exception>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "archive/archive_error.hpp"
#include "codec/error_metric.hpp"
#include "codec/model.hpp"
#include "codec/decoder.hpp"
#include "codec/streams.hpp"  // FixupReading
#include "mocap/motion_io.hpp"

namespace mocapz::archive {

// Never reused: a reader refuses versions it does not know. 2: constant channels stored once
// per motion (the stream's first part), BVH position channels below the root, header lines
// that are not UTF-8 kept as bytes (docs/FORMAT.md); 3: the portable decoder and run branches;
// 4: range-coded bases with per-component shifts, coefficients predicted across clips; 5: frames of
// clips without coefficients decoded from their cluster's mean clip solved once; 6: fix-ups coded
// as symbols of adaptive distributions, their priors cumulative steps; 7: each basis in two
// interleaved streams, none for a cluster without components; 8: the per-motion and
// per-skeleton columns as the members of one table each. A reader reads every version up to it.
constexpr std::int64_t kFormatVersion = 8;
constexpr const char* kFormatName = "mocapz";

struct SkeletonRecord {
  std::string name;
  SkeletonFormat format = SkeletonFormat::Asf;
  double cm_per_unit = 1.0;  // BVH's unit setting (ASF carries its own)
  std::string text;          // the original text: the ASF file, or the BVH hierarchy
};

struct MotionRecord {
  std::string source_path;
  MotionFormat format = MotionFormat::Amc;
  int skeleton = 0;  // index into ArchiveContents::skeletons
  codec::ErrorStats error;
};

struct ArchiveContents {
  codec::EncodedDatabase database;
  std::vector<SkeletonRecord> skeletons;
  std::vector<MotionRecord> motions;  // parallel to database.motions
  nlohmann::json manifest;
};

// Sizes of the parts of an archive, bytes stored (as HDF5 reports them).
struct PartSizes {
  std::uint64_t codebooks = 0, motion_streams = 0, index = 0, skeletons = 0, manifest = 0, file = 0;
};

// The temporary file write_archive uses for `path` (a hidden name in the same folder).
std::string temporary_path_for(const std::string& path);
// Whether `path` is an HDF5 file (what a mocapz archive is; reading it tells the rest).
bool is_archive(const std::string& path);
// The HDF5 library the archive code runs with, "major.minor.release" (for `mocapz --version`).
std::string hdf5_library_version();

// Writes `path` through a temporary file in the same folder, renamed into place only when
// complete: a crash or an error never leaves a half archive under the name.
void write_archive(const std::string& path, const ArchiveContents& contents);

// The text of a BVH file up to its MOTION keyword (what the archive keeps as its skeleton).
std::string bvh_hierarchy_text(const std::string& bvh_text);

class ArchiveSource;  // archive/source.hpp

// What `extract`, `info` and `verify` let one archive make them allocate at once, by
// default (`--max-memory`): any read, decode or parse whose size comes from the file and
// would need more is refused with a message before it allocates (docs/SECURITY.md).
constexpr std::uint64_t kDefaultMemoryLimit = std::uint64_t(4) << 30;

// Safe to use from several threads at once: reads take a process-wide lock (HDF5's), decoding
// runs outside it.
class ArchiveReader {
 public:
  // Opens and checks the format name and version; reads the small index datasets.
  explicit ArchiveReader(const std::string& path, std::uint64_t memory_limit = kDefaultMemoryLimit);
  // The same over any source of archive contents; `name` starts its error messages.
  ArchiveReader(std::unique_ptr<ArchiveSource> source, const std::string& name,
                std::uint64_t memory_limit = kDefaultMemoryLimit);
  ~ArchiveReader();
  ArchiveReader(const ArchiveReader&) = delete;
  ArchiveReader& operator=(const ArchiveReader&) = delete;

  const std::string& path() const { return path_; }
  std::int64_t format_version() const { return format_version_; }
  int motion_count() const { return static_cast<int>(names_.size()); }
  const std::vector<std::string>& names() const { return names_; }
  // Exact name, else the one motion whose name ends with "/" + `name`; -1 if none or several.
  int find(const std::string& name) const;
  const codec::CodecSettings& settings() const { return settings_; }
  int frames(int motion) const { return frames_.at(motion); }
  double fps(int motion) const { return fps_.at(motion); }
  MotionFormat format(int motion) const { return static_cast<MotionFormat>(format_.at(motion)); }
  // Where the motion was read from when compressed (read at the first call).
  const std::string& source_path(int motion);
  codec::ErrorStats stored_error(int motion);  // what the encoder measured (read once)
  double stored_max_error(int motion);         // its max alone (what extract and info need)
  // The original text of the motion's skeleton (the ASF file, or the BVH hierarchy).
  std::string skeleton_text(int motion) const;
  // The motion's skeleton, parsed (once, then shared).
  std::shared_ptr<const Skeleton> skeleton_of(int motion);

  // Only this motion's bytes, its codebook and its skeleton are read (then cached).
  codec::EncodedMotion read_motion(int motion);
  // Format 5: only the fix-ups of the segments that hold `window` (what decode_motion of the
  // window applies); other formats read them all.
  codec::EncodedMotion read_motion(int motion, codec::FrameWindow window);
  Motion decode_motion(int motion);
  // Frames [window.first, window.first + window.count) only (format 3 decodes only the runs
  // that hold them); the same numbers as those frames of the whole decode.
  Motion decode_motion(int motion, codec::FrameWindow window);
  // The codebook `motion` decodes with (read once, then cached); only the clusters of the
  // motions read so far (read_motion) have their mean and basis loaded.
  const codec::Codebook& codebook_of(int motion);

  nlohmann::json manifest();
  PartSizes part_sizes();
  // Reads every dataset in full (Fletcher-32 checks every chunk); throws on the first failure.
  void check_all_datasets();

 private:
  std::unique_ptr<ArchiveSource> source_;
  std::string path_;
  std::uint64_t memory_limit_;
  // Throws unless decoding motion `i` (its stream's records, fix-ups, markers and channels)
  // fits in the memory limit, estimated from its frame count and skeleton.
  void check_decode_memory(int i, const codec::EncodedMotion& m, const codec::Codebook& cb) const;
  // The fix-ups as terms to add (codec::coded_fixup_terms), when read beside a basis: the
  // terms, or why they could not be read (reported as decode_motion reports fix-up errors).
  struct FixupTerms {
    std::vector<double> terms;
    std::exception_ptr failure;
  };
  codec::EncodedMotion read_motion(int motion, codec::FrameWindow window, codec::FixupReading fixups,
                                   FixupTerms* fixup_terms = nullptr);
  void read_layout(int motion, codec::EncodedMotion& m);
  codec::CodecSettings settings_;
  std::int64_t format_version_ = kFormatVersion;
  std::vector<std::string> names_, sources_;
  std::vector<std::int32_t> skeleton_, codebook_, frames_, format_, first_frame_;
  std::vector<double> fps_;
  std::vector<std::uint64_t> stream_offset_;
  std::vector<codec::ErrorStats> errors_;  // read at the first stored_error()
  std::vector<double> max_errors_;         // read at the first stored_max_error()
  std::vector<std::int32_t> layout_rows_;  // format 7: read at the first layout read, checked
  const std::vector<std::int32_t>& layout_rows();
  std::map<int, std::shared_ptr<const Skeleton>> skeletons_;
  std::map<int, std::shared_ptr<codec::Codebook>> codebooks_;
  void read_index();
  // Where a column of /motions or /skeletons is: a dataset of its own (formats 1–7) or a
  // member of the group's table (format 8).
  std::string column(const char* group, const char* name) const {
    return std::string(group) + (format_version_ >= 8 ? "/table." : "/") + name;
  }
  // Its offsets, [0, …, end]: formats 1–7 store them all, format 8 each row's start.
  std::vector<std::uint64_t> offsets(const char* group, const char* name, const std::string& data) const;
  std::shared_ptr<const Skeleton> skeleton(int index);
  std::string skeleton_text_of(int index) const;
  const codec::Codebook& codebook(int index);  // component counts; clusters load on demand
  void load_clusters(int index, const std::vector<std::int32_t>& clusters);
  // Format 4 on: a cluster's basis, decoded from its bytes into the product's panels (pure
  // computing, no HDF5: a side thread may run it), errors named as the archive's.
  codec::BasisPanels decode_basis(int index, int cluster, const std::vector<std::uint8_t>& bytes) const;
  std::vector<std::uint8_t> basis_bytes(int index, int cluster) const;
  std::vector<std::int32_t> cluster_mean(int index, int cluster) const;
  void read_component_flags(const std::string& group, codec::Codebook& cb, std::uint64_t total);
  // Per codebook, per cluster: where its basis starts (formats 1–3 the first value in basis_q,
  // format 4 the first byte in basis_stream), and one past the last cluster's.
  std::map<int, std::vector<std::uint64_t>> basis_offset_;
  std::map<int, int> dimension_;  // per loaded codebook: D, checked against its skeleton once
};

}  // namespace mocapz::archive
