// The database job across processes with MPI. See mpi_job.hpp.
#include "pipeline/mpi_job.hpp"

#include <mpi.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <limits>

#include "mocap/error.hpp"

namespace mocapz::pipeline {
namespace {

void check(int status, const char* call) {
  if (status != MPI_SUCCESS) contract_violated(call, "an MPI call that succeeds");
}

int world_rank() {
  int rank = 0;
  check(MPI_Comm_rank(MPI_COMM_WORLD, &rank), "MPI_Comm_rank");
  return rank;
}
int world_size() {
  int size = 1;
  check(MPI_Comm_size(MPI_COMM_WORLD, &size), "MPI_Comm_size");
  return size;
}

// Messages in pieces of at most 1 GiB (MPI counts are ints).
constexpr std::size_t kPiece = std::size_t(1) << 30;

class MpiShare final : public codec::EncodeShare {
 public:
  MpiShare() : EncodeShare(world_rank(), world_size()) {}

  void sum(std::vector<std::uint64_t>& values) override { reduce(values, MPI_SUM); }
  void max(std::vector<std::uint64_t>& values) override { reduce(values, MPI_MAX); }

  std::vector<std::vector<std::uint8_t>> gather_to_writer(std::vector<std::uint8_t>&& mine) override {
    const auto n = static_cast<std::uint64_t>(mine.size());
    std::vector<std::uint64_t> sizes(writes() ? processes() : 0);
    check(MPI_Gather(&n, 1, MPI_UINT64_T, sizes.data(), 1, MPI_UINT64_T, 0, MPI_COMM_WORLD), "MPI_Gather");
    std::vector<std::vector<std::uint8_t>> all;
    if (!writes()) {
      for (std::size_t at = 0; at < mine.size(); at += kPiece)
        check(MPI_Send(mine.data() + at, static_cast<int>(std::min(kPiece, mine.size() - at)), MPI_BYTE, 0, 0,
                       MPI_COMM_WORLD),
              "MPI_Send");
      return all;
    }
    all.resize(processes());
    all[0] = std::move(mine);
    for (int p = 1; p < processes(); ++p) {
      all[p].resize(sizes[p]);
      for (std::size_t at = 0; at < all[p].size(); at += kPiece)
        check(MPI_Recv(all[p].data() + at, static_cast<int>(std::min(kPiece, all[p].size() - at)), MPI_BYTE, p, 0,
                       MPI_COMM_WORLD, MPI_STATUS_IGNORE),
              "MPI_Recv");
    }
    return all;
  }

  void broadcast(std::vector<std::uint8_t>& bytes, int from) override {
    auto n = static_cast<std::uint64_t>(bytes.size());
    check(MPI_Bcast(&n, 1, MPI_UINT64_T, from, MPI_COMM_WORLD), "MPI_Bcast");
    bytes.resize(n);
    for (std::size_t at = 0; at < bytes.size(); at += kPiece)  // in pieces: MPI counts are ints
      check(MPI_Bcast(bytes.data() + at, static_cast<int>(std::min(kPiece, bytes.size() - at)), MPI_BYTE, from,
                      MPI_COMM_WORLD),
            "MPI_Bcast");
  }

 private:
  static void reduce(std::vector<std::uint64_t>& values, MPI_Op op) {
    for (std::size_t at = 0; at < values.size(); at += kPiece / 8) {
      const int n = static_cast<int>(std::min(kPiece / 8, values.size() - at));
      check(MPI_Allreduce(MPI_IN_PLACE, values.data() + at, n, MPI_UINT64_T, op, MPI_COMM_WORLD), "MPI_Allreduce");
    }
  }
};

}  // namespace

bool launched_by_mpi() {
  // Open MPI's mpirun, then PMIx (Open MPI 5, srun --mpi=pmix), PMI (MPICH, srun --mpi=pmi2).
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_RANK", "PMI_SIZE"})
    if (std::getenv(name)) return true;
  return false;
}

std::string mpi_library_version() {
  char text[MPI_MAX_LIBRARY_VERSION_STRING] = "";
  int length = 0;
  MPI_Get_library_version(text, &length);
  std::string version(text, static_cast<std::size_t>(std::max(0, length)));
  version = version.substr(0, version.find_first_of("\n,"));
  return version;
}

MpiJob::MpiJob() {
  // The collective steps are made by the thread that runs the job (oneTBB's workers never call MPI).
  int provided = 0;
  check(MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided), "MPI_Init_thread");
  share_ = std::make_unique<MpiShare>();
}

MpiJob::~MpiJob() { MPI_Finalize(); }

std::string MpiJob::name() const {
  char host[256] = "?";
  gethostname(host, sizeof host - 1);
  return "process " + std::to_string(rank()) + " of " + std::to_string(size()) + " on " + host;
}

int MpiJob::worst(int code) {
  int worst = 0;
  check(MPI_Allreduce(&code, &worst, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD), "MPI_Allreduce");
  return worst;
}

int MpiJob::writers(int code) {
  check(MPI_Bcast(&code, 1, MPI_INT, 0, MPI_COMM_WORLD), "MPI_Bcast");
  return code;
}

void MpiJob::abort(int code) {
  MPI_Abort(MPI_COMM_WORLD, code);
  std::_Exit(code);  // MPI_Abort does not return; if it did, this process still ends
}

}  // namespace mocapz::pipeline
