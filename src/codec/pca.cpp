// Per-cluster PCA through LAPACKE (dsyrk + dsyevr, or dgesdd). See pca.hpp.
#include "codec/pca.hpp"

#include <cblas.h>
#include <lapacke.h>

#include <algorithm>
#include <cmath>
#include <mutex>
#include <stdexcept>
#include <string>

#include "codec/blas_threads.hpp"

namespace mocapz::codec {
namespace {

// Rows converted to double and fed to one dsyrk. Fixed, so results never depend on anything
// but the data.
constexpr std::size_t kBlockRows = 256;


void check_p(const PcaModel& model, int p, const char* who) {
  if (p < 0 || p > model.rank)
    throw std::invalid_argument(std::string(who) + ": component count " + std::to_string(p) +
                                " outside [0, " + std::to_string(model.rank) + "]");
}

// Sign convention: each component's largest-|value| entry (lowest index on ties) positive.
void fix_signs(std::vector<double>& basis, int d, int rank) {
  for (int j = 0; j < rank; ++j) {
    double* v = basis.data() + static_cast<std::size_t>(j) * d;
    int top = 0;
    for (int i = 1; i < d; ++i)
      if (std::fabs(v[i]) > std::fabs(v[top])) top = i;
    if (v[top] < 0.0)
      for (int i = 0; i < d; ++i) v[i] = -v[i];
  }
}

}  // namespace

PcaModel fit_pca(const float* data, int d, const std::vector<std::size_t>& rows, int max_components,
                 PcaMethod method) {
  if (d < 1) throw std::invalid_argument("fit_pca: dimension must be >= 1, got " + std::to_string(d));
  if (rows.empty()) throw std::invalid_argument("fit_pca: no rows to fit");
  if (data == nullptr) throw std::invalid_argument("fit_pca: data is null");
  if (max_components == 0) throw std::invalid_argument("fit_pca: max_components must be < 0 (all) or >= 1");
  use_single_threaded_blas();

  const std::size_t n = rows.size();
  const std::size_t dd = static_cast<std::size_t>(d);
  PcaModel model;
  model.dimension = d;
  model.count = n;
  const std::size_t full = std::min(n, dd);
  model.rank = static_cast<int>(max_components < 0 ? full
                                                   : std::min(full, static_cast<std::size_t>(max_components)));
  const int rank = model.rank;

  model.mean.assign(dd, 0.0);
  for (const std::size_t r : rows) {
    const float* x = data + r * dd;
    for (std::size_t j = 0; j < dd; ++j) model.mean[j] += x[j];
  }
  for (double& v : model.mean) v /= static_cast<double>(n);
  // A NaN or infinity anywhere in the rows reaches the mean.
  for (std::size_t j = 0; j < dd; ++j)
    if (!std::isfinite(model.mean[j]))
      throw std::invalid_argument("fit_pca: value " + std::to_string(j) +
                                  " of some row is not finite");

  // Rows [first, first + count) of `rows`, centred, as `count` contiguous doubles rows.
  auto centred_rows = [&](std::size_t first, std::size_t count, double* out) {
    for (std::size_t r = 0; r < count; ++r) {
      const float* x = data + rows[first + r] * dd;
      for (std::size_t j = 0; j < dd; ++j) out[r * dd + j] = x[j] - model.mean[j];
    }
  };

  const bool covariance =
      method == PcaMethod::covariance || (method == PcaMethod::automatic && n >= dd);
  model.basis.resize(dd * rank);
  model.variance.resize(rank);
  if (covariance) {
    // C = Σ (x − m)(x − m)ᵀ over blocks: a block of b centred rows, row-major b×d, is the
    // column-major d×b matrix A, so C += A·Aᵀ (upper triangle, column-major).
    std::vector<double> c(dd * dd, 0.0), block(kBlockRows * dd);
    for (std::size_t first = 0; first < n; first += kBlockRows) {
      const std::size_t count = std::min(kBlockRows, n - first);
      centred_rows(first, count, block.data());
      cblas_dsyrk(CblasColMajor, CblasUpper, CblasNoTrans, d, static_cast<int>(count), 1.0,
                  block.data(), d, 1.0, c.data(), d);
    }
    const double inv_n = 1.0 / static_cast<double>(n);
    for (std::size_t col = 0; col < dd; ++col)
      for (std::size_t i = 0; i <= col; ++i) c[col * dd + i] *= inv_n;
    for (std::size_t j = 0; j < dd; ++j) model.total_variance += c[j * dd + j];

    // The top `rank` eigenpairs only (il..iu are 1-based, eigenvalues ascending).
    std::vector<double> w(dd), z(dd * rank);
    std::vector<lapack_int> support(2 * static_cast<std::size_t>(rank));
    lapack_int found = 0;
    const lapack_int info = LAPACKE_dsyevr(LAPACK_COL_MAJOR, 'V', 'I', 'U', d, c.data(), d, 0.0, 0.0,
                                           d - rank + 1, d, LAPACKE_dlamch('S'), &found, w.data(),
                                           z.data(), d, support.data());
    if (info != 0 || found != rank)
      throw std::runtime_error("fit_pca: LAPACKE_dsyevr failed (info " + std::to_string(info) +
                               ", " + std::to_string(found) + " of " + std::to_string(rank) +
                               " eigenpairs)");
    for (int j = 0; j < rank; ++j) {
      const int from = rank - 1 - j;  // decreasing order
      model.variance[j] = std::max(0.0, w[from]);
      std::copy_n(z.data() + static_cast<std::size_t>(from) * dd, dd, model.basis.data() + j * dd);
    }
  } else {
    // The centred data, row-major n×d, is the column-major d×n matrix Aᵀ = V·S·Uᵀ: its left
    // singular vectors (d × min(n, d)) are the components, S²/n their variances.
    std::vector<double> a(n * dd);
    centred_rows(0, n, a.data());
    for (const double v : a) model.total_variance += v * v;
    model.total_variance /= static_cast<double>(n);
    const std::size_t s = full;
    std::vector<double> sigma(s), u(dd * s), vt(s * n);
    const lapack_int info =
        LAPACKE_dgesdd(LAPACK_COL_MAJOR, 'S', d, static_cast<lapack_int>(n), a.data(), d,
                       sigma.data(), u.data(), d, vt.data(), static_cast<lapack_int>(s));
    if (info != 0)
      throw std::runtime_error("fit_pca: LAPACKE_dgesdd failed (info " + std::to_string(info) + ")");
    for (int j = 0; j < rank; ++j) model.variance[j] = sigma[j] * sigma[j] / static_cast<double>(n);
    std::copy_n(u.data(), dd * rank, model.basis.data());
  }
  fix_signs(model.basis, d, rank);
  return model;
}

void project(const PcaModel& model, const float* x, int p, double* coeffs) {
  check_p(model, p, "project");
  if (p == 0) return;
  use_single_threaded_blas();
  const int d = model.dimension;
  std::vector<double> centred(d);
  for (int i = 0; i < d; ++i) centred[i] = x[i] - model.mean[i];
  cblas_dgemv(CblasColMajor, CblasTrans, d, p, 1.0, model.basis.data(), d, centred.data(), 1, 0.0,
              coeffs, 1);
}

void reconstruct(const PcaModel& model, const double* coeffs, int p, double* x) {
  check_p(model, p, "reconstruct");
  const int d = model.dimension;
  std::copy_n(model.mean.data(), d, x);
  if (p == 0) return;
  use_single_threaded_blas();
  cblas_dgemv(CblasColMajor, CblasNoTrans, d, p, 1.0, model.basis.data(), d, coeffs, 1, 1.0, x, 1);
}

std::vector<double> residual_energy(const PcaModel& model) {
  const int rank = model.rank;
  const double n = static_cast<double>(model.count);
  std::vector<double> energy(rank + 1, 0.0);
  const bool full_spectrum =
      static_cast<std::size_t>(rank) == std::min(model.count, static_cast<std::size_t>(model.dimension));
  if (full_spectrum) {
    // Tail sums: exactly 0 at p = rank, no cancellation against the total.
    double tail = 0.0;
    for (int p = rank - 1; p >= 0; --p) energy[p] = n * (tail += model.variance[p]);
  } else {
    double head = 0.0;
    for (int p = 0; p <= rank; ++p) {
      energy[p] = std::max(0.0, n * (model.total_variance - head));
      if (p < rank) head += model.variance[p];
    }
  }
  return energy;
}

}  // namespace mocapz::codec
