// OpenBLAS (its BLAS and LAPACK) for the encoder's K-means and PCA, loaded from its shared
// library the first time the codec calls it: a command that only decodes (extract, info,
// verify, convert, view) never maps it. Linked into the program, its 25 MB of per-CPU
// kernels, its 11,000 relocated kernel-table pointers and its load-time constructor cost
// every start ≈ 0.75 ms (docs/PIPELINE.md "OpenBLAS loaded at first use").
//
// The library is the one CMake found at build time (the pthread build: its calls are safe
// from several threads at once), opened by its absolute path, never searched for. OpenBLAS
// is kept to one thread of its own (docs/METHOD.md §7): OPENBLAS_NUM_THREADS=1 is set before
// it is opened (its constructor reads it and starts no thread server) and
// openblas_set_num_threads(1) is called after.
//
// The LAPACK calls are column-major, their workspaces queried and allocated as LAPACKE's do
// (the same calls, so the same results as the LAPACKE functions they replace); each returns
// LAPACK's `info`.
#pragma once

namespace mocapz::codec::openblas {

// Loads the library now (once per process; later calls return at once). Throws
// std::runtime_error naming the library and the loader's message if it cannot. The jobs that
// encode call it before reading any input, so a machine without it fails at once.
void load();
// OpenBLAS's own description of its build (loads it).
const char* config();
// The library's path (the one the build found).
const char* path();

// CBLAS's enumerations (cblas.h), as their values.
enum Order { kRowMajor = 101, kColMajor = 102 };
enum Transpose { kNoTrans = 111, kTrans = 112 };
enum Triangle { kUpper = 121, kLower = 122 };

void sgemm(Order order, Transpose transa, Transpose transb, int m, int n, int k, float alpha, const float* a, int lda,
           const float* b, int ldb, float beta, float* c, int ldc);
void dsyrk(Order order, Triangle uplo, Transpose trans, int n, int k, double alpha, const double* a, int lda,
           double beta, double* c, int ldc);
void dgemv(Order order, Transpose trans, int m, int n, double alpha, const double* a, int lda, const double* x,
           int incx, double beta, double* y, int incy);

int dsyevr(char jobz, char range, char uplo, int n, double* a, int lda, double vl, double vu, int il, int iu,
           double abstol, int* m, double* w, double* z, int ldz, int* isuppz);
int dgesdd(char jobz, int m, int n, double* a, int lda, double* s, double* u, int ldu, double* vt, int ldvt);
int dsytrd(char uplo, int n, double* a, int lda, double* d, double* e, double* tau);
int dsterf(int n, double* d, double* e);
int dstemr(char jobz, char range, int n, double* d, double* e, double vl, double vu, int il, int iu, int* m, double* w,
           double* z, int ldz, int nzc, int* isuppz, int* tryrac);
int dormtr(char side, char uplo, char trans, int m, int n, const double* a, int lda, const double* tau, double* c,
           int ldc);
double dlamch(char cmach);

}  // namespace mocapz::codec::openblas
