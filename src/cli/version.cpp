// `mocapz --version`: the program and the libraries it runs with. HDF5 is linked statically
// by default (MOCAPZ_STATIC_LIBS): a security fix in the system's HDF5 reaches mocapz only
// when it is rebuilt, so the version it carries is shown (docs/SECURITY.md). OpenBLAS is
// opened here to report itself, as compress opens it (codec/openblas.hpp).
#include <tbb/version.h>

#include <string>

#include "archive/archive.hpp"
#include "archive/version.hpp"
#include "codec/openblas.hpp"
#include "commands.hpp"
#ifdef MOCAPZ_MPI
#include "pipeline/mpi_job.hpp"
#endif

namespace mocapz::cli {

namespace {

std::string blas_text() {
  try {
    std::string blas = codec::openblas::config();
    while (!blas.empty() && blas.front() == ' ') blas.erase(0, 1);
    while (!blas.empty() && blas.back() == ' ') blas.pop_back();
    return blas + " (shared, opened by compress: " + codec::openblas::path() + ")";
  } catch (const std::exception& e) {  // --version still answers: compress would fail with this
    return std::string("not loadable: ") + e.what();
  }
}

}  // namespace

std::string version_text() {
  const char* linkage = MOCAPZ_STATIC_LIBS ? "static" : "shared";
  return std::string("mocapz ") + kVersion + "\nHDF5 " + archive::hdf5_library_version() + " (" + linkage + ")\n" +
         "oneTBB " + TBB_runtime_version() + " (shared, opened by the commands that run TBB work: " + MOCAPZ_TBB_LIBRARY +
         "; built with " + TBB_VERSION_STRING + ")\n" +
         "BLAS: " + blas_text()
#ifdef MOCAPZ_MPI
         + "\nMPI: " + pipeline::mpi_library_version() + " (shared; compress under mpirun shares the job)"
#endif
      ;
}

}  // namespace mocapz::cli
