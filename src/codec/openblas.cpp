// OpenBLAS opened at first use (codec/openblas.hpp; docs/PIPELINE.md "OpenBLAS loaded at
// first use").
#include "codec/openblas.hpp"

#include <dlfcn.h>

#include <algorithm>
#include <cstddef>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <vector>

#ifndef MOCAPZ_OPENBLAS_LIBRARY
#error "MOCAPZ_OPENBLAS_LIBRARY: the shared OpenBLAS library the build found (src/codec/CMakeLists.txt)"
#endif

namespace mocapz::codec::openblas {
namespace {

using std::size_t;

// The entry points with cblas.h's and lapack.h's signatures (LAPACK is Fortran compiled by
// gfortran: arguments by address, each character argument's length passed last as size_t;
// integers are 32-bit, as in Debian's OpenBLAS).
struct Library {
  void (*set_num_threads)(int);
  char* (*get_config)();
  void (*sgemm)(int, int, int, int, int, int, float, const float*, int, const float*, int, float, float*, int);
  void (*dsyrk)(int, int, int, int, int, double, const double*, int, double, double*, int);
  void (*dgemv)(int, int, int, int, double, const double*, int, const double*, int, double, double*, int);
  void (*dsyevr)(const char*, const char*, const char*, const int*, double*, const int*, const double*, const double*,
                 const int*, const int*, const double*, int*, double*, double*, const int*, int*, double*, const int*,
                 int*, const int*, int*, size_t, size_t, size_t);
  void (*dgesdd)(const char*, const int*, const int*, double*, const int*, double*, double*, const int*, double*,
                 const int*, double*, const int*, int*, int*, size_t);
  void (*dsytrd)(const char*, const int*, double*, const int*, double*, double*, double*, double*, const int*, int*,
                 size_t);
  void (*dsterf)(const int*, double*, double*, int*);
  void (*dstemr)(const char*, const char*, const int*, double*, double*, const double*, const double*, const int*,
                 const int*, int*, double*, double*, const int*, const int*, int*, int*, double*, const int*, int*,
                 const int*, int*, size_t, size_t);
  void (*dormtr)(const char*, const char*, const char*, const int*, const int*, const double*, const int*,
                 const double*, double*, const int*, double*, const int*, int*, size_t, size_t, size_t);
  double (*dlamch)(const char*, size_t);
};

template <class F>
void resolve(void* handle, const char* name, F& function) {
  function = reinterpret_cast<F>(dlsym(handle, name));
  if (function == nullptr)
    throw std::runtime_error(std::string(MOCAPZ_OPENBLAS_LIBRARY) + " has no " + name +
                             ": not an OpenBLAS with its LAPACK (mocapz needs it to compress)");
}

Library open_library() {
  // Read by OpenBLAS's constructor when the library is opened: one thread, no thread server.
  setenv("OPENBLAS_NUM_THREADS", "1", 1);
  // RTLD_LOCAL: its symbols stay its own (nothing else in the process binds to them).
  void* handle = dlopen(MOCAPZ_OPENBLAS_LIBRARY, RTLD_NOW | RTLD_LOCAL);
  if (handle == nullptr)
    throw std::runtime_error(std::string("cannot load OpenBLAS, which compress needs for K-means and PCA: ") +
                             dlerror() + " (Debian: the package libopenblas0-pthread)");
  Library l{};
  resolve(handle, "openblas_set_num_threads", l.set_num_threads);
  resolve(handle, "openblas_get_config", l.get_config);
  resolve(handle, "cblas_sgemm", l.sgemm);
  resolve(handle, "cblas_dsyrk", l.dsyrk);
  resolve(handle, "cblas_dgemv", l.dgemv);
  resolve(handle, "dsyevr_", l.dsyevr);
  resolve(handle, "dgesdd_", l.dgesdd);
  resolve(handle, "dsytrd_", l.dsytrd);
  resolve(handle, "dsterf_", l.dsterf);
  resolve(handle, "dstemr_", l.dstemr);
  resolve(handle, "dormtr_", l.dormtr);
  resolve(handle, "dlamch_", l.dlamch);
  l.set_num_threads(1);
  return l;
}

// Opened once (a static's initialisation is thread-safe; one that throws is tried again at
// the next call). The library is never closed.
const Library& library() {
  static const Library l = open_library();
  return l;
}

// LAPACK's two calls, as LAPACKE makes them: the workspace query (lwork = liwork = -1), then
// the call with workspaces of the sizes it answered. `call(work, lwork, iwork, liwork, info)`.
template <class Call>
int with_workspace(const Call& call) {
  int info = 0, lwork = -1, liwork = -1, iwork_query = 0;
  double work_query = 0;
  call(&work_query, &lwork, &iwork_query, &liwork, &info);
  if (info != 0) return info;
  lwork = static_cast<int>(work_query), liwork = iwork_query;
  std::vector<double> work(std::max(1, lwork));
  std::vector<int> iwork(std::max(1, liwork));
  call(work.data(), &lwork, iwork.data(), &liwork, &info);
  return info;
}

}  // namespace

void load() { library(); }
const char* config() { return library().get_config(); }
const char* path() { return MOCAPZ_OPENBLAS_LIBRARY; }

void sgemm(Order order, Transpose transa, Transpose transb, int m, int n, int k, float alpha, const float* a, int lda,
           const float* b, int ldb, float beta, float* c, int ldc) {
  library().sgemm(order, transa, transb, m, n, k, alpha, a, lda, b, ldb, beta, c, ldc);
}
void dsyrk(Order order, Triangle uplo, Transpose trans, int n, int k, double alpha, const double* a, int lda,
           double beta, double* c, int ldc) {
  library().dsyrk(order, uplo, trans, n, k, alpha, a, lda, beta, c, ldc);
}
void dgemv(Order order, Transpose trans, int m, int n, double alpha, const double* a, int lda, const double* x,
           int incx, double beta, double* y, int incy) {
  library().dgemv(order, trans, m, n, alpha, a, lda, x, incx, beta, y, incy);
}

int dsyevr(char jobz, char range, char uplo, int n, double* a, int lda, double vl, double vu, int il, int iu,
           double abstol, int* m, double* w, double* z, int ldz, int* isuppz) {
  const Library& l = library();
  return with_workspace([&](double* work, const int* lwork, int* iwork, const int* liwork, int* info) {
    l.dsyevr(&jobz, &range, &uplo, &n, a, &lda, &vl, &vu, &il, &iu, &abstol, m, w, z, &ldz, isuppz, work, lwork, iwork,
             liwork, info, 1, 1, 1);
  });
}

int dgesdd(char jobz, int m, int n, double* a, int lda, double* s, double* u, int ldu, double* vt, int ldvt) {
  const Library& l = library();
  std::vector<int> iwork(std::max(1, 8 * std::min(m, n)));  // dgesdd's fixed size (no query)
  return with_workspace([&](double* work, const int* lwork, int*, const int*, int* info) {
    l.dgesdd(&jobz, &m, &n, a, &lda, s, u, &ldu, vt, &ldvt, work, lwork, iwork.data(), info, 1);
  });
}

int dsytrd(char uplo, int n, double* a, int lda, double* d, double* e, double* tau) {
  const Library& l = library();
  return with_workspace([&](double* work, const int* lwork, int*, const int*, int* info) {
    l.dsytrd(&uplo, &n, a, &lda, d, e, tau, work, lwork, info, 1);
  });
}

int dsterf(int n, double* d, double* e) {
  int info = 0;
  library().dsterf(&n, d, e, &info);
  return info;
}

int dstemr(char jobz, char range, int n, double* d, double* e, double vl, double vu, int il, int iu, int* m, double* w,
           double* z, int ldz, int nzc, int* isuppz, int* tryrac) {
  const Library& l = library();
  return with_workspace([&](double* work, const int* lwork, int* iwork, const int* liwork, int* info) {
    l.dstemr(&jobz, &range, &n, d, e, &vl, &vu, &il, &iu, m, w, z, &ldz, &nzc, isuppz, tryrac, work, lwork, iwork,
             liwork, info, 1, 1);
  });
}

int dormtr(char side, char uplo, char trans, int m, int n, const double* a, int lda, const double* tau, double* c,
           int ldc) {
  const Library& l = library();
  return with_workspace([&](double* work, const int* lwork, int*, const int*, int* info) {
    l.dormtr(&side, &uplo, &trans, &m, &n, a, &lda, tau, c, &ldc, work, lwork, info, 1, 1, 1);
  });
}

double dlamch(char cmach) { return library().dlamch(&cmach, 1); }

}  // namespace mocapz::codec::openblas
