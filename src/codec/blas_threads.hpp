// OpenBLAS must not start threads of its own inside oneTBB tasks (docs/METHOD.md §7): every BLAS
// and LAPACK caller of the codec calls use_single_threaded_blas() first.
#pragma once

namespace mocapz::codec {

// Switches OpenBLAS to one thread, once per process; a no-op with another BLAS.
void use_single_threaded_blas();

}  // namespace mocapz::codec
