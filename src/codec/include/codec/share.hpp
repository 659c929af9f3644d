// An encode shared by several processes (an MPI job: docs/PIPELINE.md "Across machines").
//
// Each process parses its share of the inputs and sends the results to the others, so every
// process holds every clip vector. The database-wide stages are shared: K-means' nearest
// centres by row blocks and its centre updates by cluster (work_share.hpp); each cluster's PCA
// moments summed over the processes exactly (integers of fixed-point values: pca.hpp) and its
// eigenvectors computed by one process, which sends the model to the others; the choice of
// components projects and encodes on each process the sample motions it owns and sums the
// counts. The coefficients and the fix-up stage (decode, fix-ups, errors: most of a large
// job's time) run in each process only on the motions it owns — of each topology, contiguous
// runs in input order, about equal in frames. Then the fix-up symbol counts (integers) are
// summed, and the writer (process 0) receives every motion the others encoded, which it
// merges in input order. No number depends on which process computed it, so the archive is
// the same bytes at any process count.
//
// The codec knows nothing of MPI: a job gives the encode an EncodeShare whose four collective
// primitives are MPI's (pipeline/mpi_job.hpp).
#pragma once
#include <cstddef>
#include <cstdint>
#include <vector>

#include "codec/encoder.hpp"
#include "codec/streams.hpp"
#include "codec/work_share.hpp"

namespace mocapz::codec {

class EncodeShare {
 public:
  EncodeShare(int process, int processes);
  virtual ~EncodeShare() = default;
  int process() const { return process_; }
  int processes() const { return processes_; }
  bool writes() const { return process_ == 0; }  // the one process that gets every motion
  // Which process encodes each motion: each topology's motions (`topology` per motion) split
  // by split_by_weight on their frames, since the topologies' stages run one after the other.
  // The encode calls it first.
  void split(const std::vector<int>& frame_counts, const std::vector<int>& topology);
  bool owns(std::size_t motion) const { return owner_.at(motion) == process_; }

  // The collective steps: every process makes the same calls in the same order, from the
  // thread that runs the encode (never from inside a parallel loop).
  // Element-wise sums (or maxima) over the processes, in place; every process passes as many
  // values. Integers: the same result in any order.
  virtual void sum(std::vector<std::uint64_t>& values) = 0;
  virtual void max(std::vector<std::uint64_t>& values) = 0;
  // Each process's bytes to the writer, which gets them by process (its own first); the
  // others get nothing back.
  virtual std::vector<std::vector<std::uint8_t>> gather_to_writer(std::vector<std::uint8_t>&& mine) = 0;
  // Process `from`'s bytes to every process (the others' `bytes` are replaced).
  virtual void broadcast(std::vector<std::uint8_t>& bytes, int from) = 0;

  // Every process's bytes to every process, by process (its own among them).
  std::vector<std::vector<std::uint8_t>> gather_to_all(std::vector<std::uint8_t>&& mine);

  // The core stages' view of the collective steps (work_share.hpp); valid while this lives.
  WorkShare work();

  // Every process's fix-up symbol counts summed, in place (each distribution's on its own; a
  // process that counted none of a distribution's motions passes it empty).
  void sum_counts(std::vector<FixupSymbolCounts>& counts);

 private:
  int process_, processes_;
  std::vector<int> owner_;
};

// Item i (a motion, of weight its frames or its file's KB) goes to the process floor(N × (weight
// before its middle) / total weight): contiguous runs in order, each about a 1/N share of the
// weight (an item is never split).
std::vector<int> split_by_weight(const std::vector<int>& weights, int processes);

// What the fix-up stage made of one motion (its arrays, packed fix-ups and report), as bytes
// and back onto the writer's copy of the motion (which has everything else already).
void pack_encoded(std::size_t motion, const EncodedMotion& encoded, const EncodeReport& report,
                  std::vector<std::uint8_t>& out);
// Reads one packed motion from [in, end) into db.motions[i] and reports[i]; returns i.
std::size_t unpack_encoded(const std::uint8_t*& in, const std::uint8_t* end, EncodedDatabase& db,
                           std::vector<EncodeReport>& reports);

// A motion's clip block (constants, anchors, rows — in memory, or read back from `scratch`
// where they were stored) as bytes, and back (the rows in memory).
void pack_clip_block(const ClipBlock& block, const ScratchFile* scratch, std::vector<std::uint8_t>& out);
ClipBlock unpack_clip_block(const std::uint8_t*& in, const std::uint8_t* end);

// The encode's gather step: the motions this process owns to the writer, which unpacks every
// other process's into `db` and `reports` (and, under a memory bound, moves their arrays to
// `scratch` as its own encode did).
void gather_encoded(EncodeShare& share, EncodedDatabase& db, std::vector<EncodeReport>& reports,
                    const std::shared_ptr<ScratchFile>& scratch);

}  // namespace mocapz::codec
