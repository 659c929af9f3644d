// Fuzz target for the archive reader and what `mocapz info`, `verify` and `extract` do with
// an archive (see docs/RELIABILITY.md, "Fuzzing"), on archive contents held in memory: at
// start the seed archive (tests/fuzz/seed_archive.mcz.h5: one AMC and one BVH motion) is
// read into a MemorySource (every group, dataset and attribute, typed as in the file); each
// input is then a list of *structured mutations* of a copy of it, and ArchiveReader reads
// the result through the ArchiveSource interface — no HDF5 per input, so thousands of
// inputs a second. fuzz_archive_hdf5 applies the same inputs to real HDF5 files.
//
// Each operation is one byte of opcode, one byte choosing the object, then its parameters
// (missing bytes read as 0):
//   overwrite  bytes of a dataset (motion stream, index arrays, codebook arrays, skeleton
//              texts, manifest, fixed-length strings) with bytes from the input
//   element    one element of a dataset set to an edge value (0, -1, 2^31, NaN, inf, n, ...)
//   resize     a dataset with another length: n±1, 0, 1, 2n, or huge (2^31, 2^40 elements)
//              with at most kMaxWritten elements stored (the rest absent)
//   delete     a dataset or group (with what is in it)
//   retype     a dataset with another element type or shape (the same bytes)
//   splice     bytes removed from / inserted into a dataset, or into one string element
//   attribute  an attribute (format, format_version, settings, codebook attributes, ...)
//              set to an edge integer, double or string, spliced, retyped or deleted
//   setting    one `key=value` line of the settings attribute rewritten
//   swap       two datasets or two groups exchanged (e.g. codebooks 0 and 1)
// The source behaves as the HDF5 one does: integers read as another integer type are
// clamped, a read of another type class, of a rank other than 1, of a variable-length
// string or of a dataset with absent elements is an ArchiveError.
//
// Then everything the CLI does with an archive (archive_fuzz.hpp): ArchiveReader
// construction, part_sizes(), manifest() and the fields `info` reads from it, every motion's
// index row, find(), stored_error() and skeleton_text(); check_all_datasets(); read_motion
// and decode_motion of every motion; every decoded motion written as AMC + ASF, BVH and CSV
// (converted where extract converts) into memory.
//
// Properties, for any input:
//  1. no crash, hang, UB, leak, or allocation above libFuzzer's limit (lengths read from the
//     archive must be checked before they size an allocation);
//  2. every failure is an archive::ArchiveError (what the CLI reports as a corrupt archive,
//     exit 6); any other exception escapes and is a crash;
//  3. a decoded motion has the frame count, fps and first frame number of its index row,
//     values = frames x channels of its skeleton, all finite, and the writers accept it;
//  4. find(name) of every motion gives a motion of that name;
//  5. no input makes extract write outside its folder: every name the reader accepts obeys
//     the stored-name rule, and writing it (name + .amc/.asf/.bvh) through cli::OutputFolder
//     into a scratch folder that holds a planted symbolic link leaves nothing outside that
//     folder (check_output_paths, archive_fuzz.hpp; the scratch folder is under
//     MOCAPZ_FUZZ_SCRATCH, default /dev/shm).
// A motion whose index claims more than kDecodeFrames frames is only read (its stream
// decoded), not decoded to channels and written.
#include <hdf5.h>

#include <tbb/global_control.h>

#include <cstdio>
#include <cstdlib>
#include <map>

#include "archive/source.hpp"
#include "archive_fuzz.hpp"
#include "memory_source.hpp"

#ifndef MOCAPZ_FUZZ_SEED_ARCHIVE
#define MOCAPZ_FUZZ_SEED_ARCHIVE "tests/fuzz/seed_archive.mcz.h5"
#endif

using namespace mocapz_fuzz;

namespace {

const MemoryArchive& seed() {
  static const MemoryArchive s = [] {
    const char* env = std::getenv("MOCAPZ_FUZZ_ARCHIVE_SEED");
    return load_memory_archive(env && *env ? env : MOCAPZ_FUZZ_SEED_ARCHIVE);
  }();
  return s;
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  // One thread: a fuzzing process is one core's work (see fuzz_stream.cpp).
  static tbb::global_control one_thread(tbb::global_control::max_allowed_parallelism, 1);
  seed();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  auto contents = std::make_shared<MemoryArchive>(seed());
  Input in(data, size);
  for (int i = 0; i < kMaxOperations && !in.empty(); ++i) mutate_once(*contents, seed(), in);
  use_archive([&] {
    return std::make_unique<archive::ArchiveReader>(std::make_unique<MemorySource>(contents), "fuzz.mcz.h5");
  });
  return 0;
}
