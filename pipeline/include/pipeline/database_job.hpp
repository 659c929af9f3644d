// The database job (docs/METHOD.md §1, §7): every motion under the inputs → one archive. A oneTBB
// flow graph wires the per-motion input stage (read + checksum + parse, in parallel; a serial
// node counts them in, input order kept by index); the database-wide stages (clips, K-means,
// PCA, encoding, fix-ups, error measurement) run as the codec's stage functions with
// parallel loops inside; the caller's one serial writer makes the HDF5 file. Output depends
// only on the inputs and settings, never on the thread count.
#pragma once
#include <functional>
#include <string>
#include <vector>

#include "archive/archive.hpp"
#include "archive/fingerprint.hpp"
#include "codec/encoder.hpp"
#include "codec/settings.hpp"
#include "mocap/motion_io.hpp"

namespace mocapz::pipeline {

// Where a job is: its stage ("parse", "model" (K-means and PCA, reported once as begun), "encode" (fix-ups and
// errors)), motions done of the stage's total, and their frames (0 when a stage has no count).
struct JobProgress {
  std::string stage;
  std::size_t done = 0, total = 0;
  long long frames_done = 0, frames_total = 0;
};

struct JobOptions {
  std::vector<std::string> inputs;  // files and folders
  std::string asf_override;         // skeleton for every AMC (else found beside it)
  LoadSettings load;
  codec::CodecSettings codec;
  // Called as every stage advances, one call at a time (not always from the caller's thread).
  std::function<void(const JobProgress&)> progress;
  // Memory bound of the job in MB (0: none). With a bound the clip vectors and each encoded
  // motion's arrays live in a scratch file in `scratch_folder` (default: $TMPDIR, else /tmp)
  // and the models are fitted one at a time; the archive is the same bytes (docs/PIPELINE.md
  // "A memory bound").
  std::size_t memory_mb = 0;
  std::string scratch_folder;
  // Set in each process of an MPI job (pipeline/mpi_job.hpp): each process parses its share of
  // the inputs and sends the results to the others, the stages are shared (codec/share.hpp),
  // and only the writer's result has the archive's contents (`JobResult::writes`).
  codec::EncodeShare* share = nullptr;
};

struct InputFailure {
  std::string path;
  std::string message;  // path:line:column: expected …, found …
};

struct StageTimes {
  double discover = 0, parse = 0, clips = 0, kmeans = 0, pca = 0, component_choice = 0, encode = 0;
};

struct JobResult {
  archive::ArchiveContents contents;
  std::vector<InputFailure> failures;  // every input that could not be used, with its reason
  std::vector<std::string> notes;      // per file, what was guessed (BVH units)
  std::uint64_t input_bytes = 0;       // of the motions that were compressed
  long long frames = 0;
  double seconds_of_motion = 0;
  codec::ErrorStats error;             // over every joint of every frame of every motion
  // Motions (names) with a joint over the tolerance after every fix-up: expected none (a
  // guarantee checked, not assumed); compress names them and exits non-zero.
  std::vector<std::string> over_tolerance;
  StageTimes times;
  // False in an MPI job's processes other than the writer: their motions went to it, and
  // `contents`, `error` and `over_tolerance` are empty (the rest is every process's).
  bool writes = true;
};

// Stage 1: discover, read, checksum and parse every input (in parallel).
struct ParsedInputs {
  std::vector<codec::NamedMotion> motions;       // the good ones, in name order
  std::vector<archive::SkeletonRecord> skeletons;  // each distinct skeleton text once
  std::vector<archive::MotionRecord> records;    // parallel to motions
  std::vector<MotionSource> sources;             // parallel to motions: where to read each again
  std::vector<std::string> sha256;               // parallel to motions: of the text parsed
  std::vector<archive::Fingerprint> fingerprints;  // parallel to motions: the same text's, fast
  // With read_inputs(options, true): parallel to motions, each motion's clip block, built as
  // soon as it was parsed; its values are then dropped (reload_motion reads them again).
  std::vector<codec::ClipBlock> clip_blocks;
  std::shared_ptr<codec::ScratchFile> scratch;   // where the blocks' rows are, with options.memory_mb
  nlohmann::json inputs;                         // the manifest's account of every input
  std::vector<InputFailure> failures;
  std::vector<std::string> notes;                // per file, what was guessed (BVH units)
  std::uint64_t input_bytes = 0;
  long long frames = 0;
  double seconds_of_motion = 0;
  StageTimes times;                              // discover and parse
};
ParsedInputs read_inputs(const JobOptions& options, bool build_clips_and_drop_values = false);

// Stage 2: the database-wide codec stages and the manifest (options.codec; inputs reusable,
// e.g. by a sweep over settings).
// `prepared` (optional): clip vectors made by codec::prepare_clips for these inputs with the
// same clip settings, reused instead of built again.
JobResult encode_inputs(const ParsedInputs& inputs, const JobOptions& options,
                        const codec::PreparedClips* prepared = nullptr);

// Motion i of `inputs` read and parsed again (its values, on its skeleton); InputError if
// the file is no longer the one first read (its fingerprint differs).
Motion reload_motion(const ParsedInputs& inputs, std::size_t i, const LoadSettings& load);

// Both. Each motion's clips are built right after it is parsed and its values dropped, then
// read again (reload_motion) when it is encoded; with options.memory_mb the clips and each
// encoded motion's arrays go to a scratch file (docs/PIPELINE.md "A memory bound").
// Throws only for programmer errors and for a file changed under the job; bad inputs
// become failures.
JobResult run_database_job(const JobOptions& options);

}  // namespace mocapz::pipeline
