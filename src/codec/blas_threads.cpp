#include "blas_threads.hpp"

#include <cstdlib>
#include <mutex>

// Declared by OpenBLAS's cblas.h, but weak so the library still links against another BLAS
// (then the call is skipped).
extern "C" void openblas_set_num_threads(int num_threads);
#pragma weak openblas_set_num_threads

namespace mocapz::codec {
namespace {

// OpenBLAS reads its thread count once, in its own load-time constructor, and with more than
// one it starts a server thread that spins on sched_yield for its first ~0.1 s: a core taken
// from every short command (40 % of the CPU samples of a one-motion `extract`), though the
// codec never runs BLAS on more than one thread. This constructor has a higher priority, so
// it runs first.
__attribute__((constructor(101))) void one_blas_thread_from_load() { setenv("OPENBLAS_NUM_THREADS", "1", 1); }

}  // namespace

void use_single_threaded_blas() {
  static std::once_flag once;
  std::call_once(once, [] {
    if (openblas_set_num_threads != nullptr) openblas_set_num_threads(1);
  });
}

}  // namespace mocapz::codec
