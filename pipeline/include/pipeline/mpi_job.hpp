// The database job across processes with MPI (a build with -DMOCAPZ_MPI=ON; docs/PIPELINE.md
// "Across machines"): `mpirun -np N mocapz compress …` runs N processes that each parse about
// 1/N of the inputs' bytes and send the results to the others, share the model stages, encode
// about 1/N of the motions' frames each (codec/share.hpp), and send them to process 0, which
// writes the one archive: the same bytes as one process.
#pragma once
#include <cstdint>
#include <memory>
#include <string>

#include "codec/share.hpp"

namespace mocapz::pipeline {

// Whether an MPI launcher (mpirun, mpiexec, srun) started this process: its environment says so.
bool launched_by_mpi();
// The MPI library's own name and version (its first line), without starting MPI.
std::string mpi_library_version();

// MPI from construction (MPI_Init) to destruction (MPI_Finalize): one per process.
class MpiJob {
 public:
  MpiJob();
  ~MpiJob();
  MpiJob(const MpiJob&) = delete;
  MpiJob& operator=(const MpiJob&) = delete;

  int rank() const { return share_->process(); }
  int size() const { return share_->processes(); }
  bool writes() const { return share_->writes(); }
  std::string name() const;  // "process R of N on HOST", for messages
  codec::EncodeShare& share() { return *share_; }

  // Collective: the largest of every process's `code` (0 when all are 0).
  int worst(int code);
  // Collective: the writer's `code`, in every process.
  int writers(int code);
  // Ends every process of the job at once with `code` (after this one reported why).
  [[noreturn]] void abort(int code);

 private:
  std::unique_ptr<codec::EncodeShare> share_;
};

}  // namespace mocapz::pipeline
