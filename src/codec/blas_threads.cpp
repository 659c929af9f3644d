#include "codec/blas_threads.hpp"

#include <mutex>

// Declared by OpenBLAS's cblas.h, but weak so the library still links against another BLAS
// (then the call is skipped).
extern "C" void openblas_set_num_threads(int num_threads);
#pragma weak openblas_set_num_threads

namespace mocapz::codec {

void use_single_threaded_blas() {
  static std::once_flag once;
  std::call_once(once, [] {
    if (openblas_set_num_threads != nullptr) openblas_set_num_threads(1);
  });
}

}  // namespace mocapz::codec
