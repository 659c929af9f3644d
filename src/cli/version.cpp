// `mocapz --version`: the program and the libraries it runs with, as linked. HDF5 and
// OpenBLAS are linked statically by default (MOCAPZ_STATIC_LIBS): a security fix in the
// system's HDF5 reaches mocapz only when it is rebuilt, so the version it carries is shown
// (docs/SECURITY.md).
#include <tbb/version.h>

#include <string>

#include "archive/archive.hpp"
#include "archive/version.hpp"
#include "commands.hpp"
#ifdef MOCAPZ_MPI
#include "pipeline/mpi_job.hpp"
#endif

// OpenBLAS's own report of itself (cblas.h). Linked statically it is OpenBLAS (and a weak
// reference would not pull the function out of libopenblas.a); linked shared, the BLAS
// found may be another one, so the reference is weak (as in codec/blas_threads.cpp).
extern "C" char* openblas_get_config(void);
#if !MOCAPZ_STATIC_LIBS
#pragma weak openblas_get_config
#endif

namespace mocapz::cli {

std::string version_text() {
  const char* linkage = MOCAPZ_STATIC_LIBS ? "static" : "shared";
#if MOCAPZ_STATIC_LIBS
  std::string blas = openblas_get_config();
#else
  std::string blas = openblas_get_config != nullptr ? openblas_get_config() : "not OpenBLAS";
#endif
  while (!blas.empty() && blas.front() == ' ') blas.erase(0, 1);
  while (!blas.empty() && blas.back() == ' ') blas.pop_back();
  return std::string("mocapz ") + kVersion + "\nHDF5 " + archive::hdf5_library_version() + " (" + linkage + ")\n" + "oneTBB " + TBB_runtime_version() + " (shared; built with " +
         TBB_VERSION_STRING + ")\n" + "BLAS: " + blas + " (" + linkage + ")"
#ifdef MOCAPZ_MPI
         + "\nMPI: " + pipeline::mpi_library_version() + " (shared; compress under mpirun shares the job)"
#endif
      ;
}

}  // namespace mocapz::cli
