// Per-cluster PCA through LAPACK (dsyrk + dsyevr, or dgesdd; codec/openblas.hpp). See pca.hpp.
#include "pca.hpp"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <mutex>
#include <stdexcept>
#include <string>

#include "codec/openblas.hpp"
#include "mocap/error.hpp"

namespace mocapz::codec {
namespace {

// The exact sums (pca.hpp): the listed rows in units of kUnitRows, each unit's covariance
// accumulated in double by dsyrk over blocks of kBlockRows rows, then rounded to fixed point
// and added exactly. Fixed: the units, and so every bit of the result, never depend on how
// the units are split between threads or processes.
constexpr std::size_t kUnitRows = 1024;
constexpr std::size_t kBlockRows = 256;

void check_p(const PcaModel& model, int p, const char* who) {
  if (p < 0 || p > model.rank)
    contract_violated(who, "a component count in [0, " + std::to_string(model.rank) + "], not " + std::to_string(p));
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

void check_arguments(const ClipRows& data, const std::vector<std::size_t>& rows) {
  MOCAPZ_EXPECTS(data.dimension() >= 1, "a dimension >= 1");
  MOCAPZ_EXPECTS(!rows.empty(), "rows to fit");
  MOCAPZ_EXPECTS(std::all_of(rows.begin(), rows.end(), [&](std::size_t r) { return r < data.size(); }), "rows of the data");
}

// In memory: the rows listed index an N×d matrix, N at least one past the largest.
ClipRows rows_in_memory(const float* data, int d, const std::vector<std::size_t>& rows) {
  MOCAPZ_EXPECTS(d >= 1, "a dimension >= 1");
  MOCAPZ_EXPECTS(!rows.empty(), "rows to fit");
  MOCAPZ_EXPECTS(data != nullptr, "data");
  return ClipRows(data, *std::max_element(rows.begin(), rows.end()) + 1, d);
}

// Rows [first, first + count) of `rows`, centred, as `count` contiguous double rows.
void centred_rows(const ClipRows& data, std::size_t dd, const std::vector<std::size_t>& rows,
                  const std::vector<double>& mean, std::size_t first, std::size_t count, double* out) {
  for (std::size_t r = 0; r < count; ++r) {
    const float* x = data.row(rows[first + r]);
    for (std::size_t j = 0; j < dd; ++j) out[r * dd + j] = x[j] - mean[j];
  }
}

// F such that `count` values of magnitude <= largest, times 2^F, sum below 2^62 in magnitude:
// an int64 sum that cannot overflow, whatever the order. Its resolution, largest · count ·
// 2^-62, is far below what the fit resolves (docs/PIPELINE.md "Across machines").
int fixed_point_exponent(double largest, std::size_t count) {
  const double bound = largest * static_cast<double>(std::max<std::size_t>(count, 1));
  if (!(bound > 0)) return 0;
  return std::clamp(61 - std::ilogb(bound), -1000, 1000);
}

// The largest |value| over every part, from this part's (non-negative doubles order as their
// bits, a NaN above infinity: the maximum of the bits is the maximum, or says there was a NaN).
double largest_over_parts(std::uint64_t bits, const PcaShare* share, const char* what) {
  if (share) {
    std::vector<std::uint64_t> v{bits};
    share->max(v);
    bits = v[0];
  }
  const double largest = std::bit_cast<double>(bits);
  if (!std::isfinite(largest) || !std::isfinite(static_cast<double>(kUnitRows) * largest * largest))
    contract_violated("fit_pca", std::string("finite ") + what + " below 1e150 (some value of a fitted row is not)");
  return largest;
}

std::uint64_t magnitude_bits(double v) { return std::bit_cast<std::uint64_t>(std::fabs(v)); }

// The mean of the listed rows: their values summed exactly in fixed point.
std::vector<double> exact_mean(const ClipRows& data, const std::vector<std::size_t>& rows, const PcaShare* share) {
  const std::size_t dd = static_cast<std::size_t>(data.dimension()), n = rows.size();
  const auto [first, last] = my_units(share, (n + kUnitRows - 1) / kUnitRows);
  const std::size_t begin = first * kUnitRows, end = std::min(n, last * kUnitRows);
  std::uint64_t bits = 0;
  for (std::size_t r = begin; r < end; ++r) {
    const float* x = data.row(rows[r]);
    for (std::size_t j = 0; j < dd; ++j) bits = std::max(bits, magnitude_bits(x[j]));
  }
  const int exponent = fixed_point_exponent(largest_over_parts(bits, share, "values"), n);
  const double scale = std::ldexp(1.0, exponent);
  std::vector<ExactSum> sum(dd, 0);  // (hereafter integers: any order, any split)
  for (std::size_t r = begin; r < end; ++r) {
    const float* x = data.row(rows[r]);
    for (std::size_t j = 0; j < dd; ++j) sum[j] += std::llrint(static_cast<double>(x[j]) * scale);
  }
  if (share) share->sum(sum);
  std::vector<double> mean(dd);
  const double unscale = std::ldexp(1.0, -exponent) / static_cast<double>(n);
  for (std::size_t j = 0; j < dd; ++j) mean[j] = static_cast<double>(sum[j]) * unscale;
  return mean;
}

// One thread's covariance work: a unit's double sums, its exact sums, a block of rows.
struct CovarianceUnit {
  std::vector<double> c, block;
  std::vector<ExactSum> sum;  // the upper triangle, packed column after column
};

// C = Σ (x − m)(x − m)ᵀ / n, upper triangle, column-major. A block of b centred rows,
// row-major b×d, is the column-major d×b matrix A, so a unit's sum is Σ A·Aᵀ over its blocks.
std::vector<double> exact_covariance(const ClipRows& data, const std::vector<std::size_t>& rows,
                                     const std::vector<double>& mean, const PcaShare* share) {
  const int d = data.dimension();
  const std::size_t dd = static_cast<std::size_t>(d), n = rows.size(), packed = dd * (dd + 1) / 2;
  const std::size_t units = (n + kUnitRows - 1) / kUnitRows;
  const auto [first, last] = my_units(share, units);
  std::uint64_t bits = 0;
  for (std::size_t r = first * kUnitRows; r < std::min(n, last * kUnitRows); ++r) {
    const float* x = data.row(rows[r]);
    for (std::size_t j = 0; j < dd; ++j) bits = std::max(bits, magnitude_bits(x[j] - mean[j]));
  }
  const double largest = largest_over_parts(bits, share, "centred values");
  // A unit's entries are at most kUnitRows · largest² in magnitude.
  const int exponent = fixed_point_exponent(static_cast<double>(kUnitRows) * largest * largest, units);
  const double scale = std::ldexp(1.0, exponent);
  // Alone (a share fits clusters one after another) the units run in parallel; otherwise the
  // caller's clusters do, each with one unit at a time (each thread's work holds a D × D).
  tbb::enumerable_thread_specific<CovarianceUnit> work;
  const auto unit = [&](std::size_t u) {
    CovarianceUnit& w = work.local();
    if (w.sum.empty()) {
      w.c.resize(dd * dd);
      w.block.resize(kBlockRows * dd);
      w.sum.assign(packed, 0);
    }
    const std::size_t end = std::min(n, (u + 1) * kUnitRows);
    for (std::size_t at = u * kUnitRows; at < end; at += kBlockRows) {
      const std::size_t count = std::min(kBlockRows, end - at);
      centred_rows(data, dd, rows, mean, at, count, w.block.data());
      openblas::dsyrk(openblas::kColMajor, openblas::kUpper, openblas::kNoTrans, d, static_cast<int>(count), 1.0,
                      w.block.data(), d, at == u * kUnitRows ? 0.0 : 1.0, w.c.data(), d);
    }
    ExactSum* out = w.sum.data();
    for (std::size_t col = 0; col < dd; ++col)
      for (std::size_t i = 0; i <= col; ++i) *out++ += std::llrint(w.c[col * dd + i] * scale);
  };
  if (share) {
    tbb::parallel_for(first, last, unit);
  } else {
    for (std::size_t u = first; u < last; ++u) unit(u);
  }
  std::vector<ExactSum> sum;
  std::vector<double> c;  // a unit's D × D, its pages faulted in already, becomes C
  for (CovarianceUnit& w : work) {
    if (sum.empty()) {
      sum = std::move(w.sum);
      c = std::move(w.c);
    } else {
      for (std::size_t k = 0; k < packed; ++k) sum[k] += w.sum[k];  // integers: any order
    }
  }
  work.clear();  // the other units' D × D freed before C is filled: one at a time
  sum.resize(packed, 0);  // (a part with no units has none)
  if (share) share->sum(sum);
  c.assign(dd * dd, 0.0);
  const double unscale = std::ldexp(1.0, -exponent) / static_cast<double>(n);
  std::size_t k = 0;
  for (std::size_t col = 0; col < dd; ++col)
    for (std::size_t i = 0; i <= col; ++i) c[col * dd + i] = static_cast<double>(sum[k++]) * unscale;
  return c;
}

}  // namespace

PcaModel fit_pca(const float* data, int d, const std::vector<std::size_t>& rows, int max_components,
                 PcaMethod method) {
  return fit_pca(rows_in_memory(data, d, rows), rows, max_components, method);
}

PcaModel fit_pca(const ClipRows& data, const std::vector<std::size_t>& rows, int max_components, PcaMethod method) {
  check_arguments(data, rows);
  const int d = data.dimension();
  MOCAPZ_EXPECTS(max_components != 0, "max_components < 0 (all) or >= 1");

  const std::size_t n = rows.size();
  const std::size_t dd = static_cast<std::size_t>(d);
  PcaModel model;
  model.dimension = d;
  model.count = n;
  const std::size_t full = std::min(n, dd);
  model.rank = static_cast<int>(max_components < 0 ? full
                                                   : std::min(full, static_cast<std::size_t>(max_components)));
  const int rank = model.rank;
  model.mean = exact_mean(data, rows, nullptr);

  const bool covariance =
      method == PcaMethod::covariance || (method == PcaMethod::automatic && n >= dd);
  model.basis.resize(dd * rank);
  model.variance.resize(rank);
  if (covariance) {
    std::vector<double> c = exact_covariance(data, rows, model.mean, nullptr);
    for (std::size_t j = 0; j < dd; ++j) model.total_variance += c[j * dd + j];

    // The top `rank` eigenpairs only (il..iu are 1-based, eigenvalues ascending).
    std::vector<double> w(dd), z(dd * rank);
    std::vector<int> support(2 * static_cast<std::size_t>(rank));
    int found = 0;
    const int info = openblas::dsyevr('V', 'I', 'U', d, c.data(), d, 0.0, 0.0, d - rank + 1, d, openblas::dlamch('S'),
                                      &found, w.data(), z.data(), d, support.data());
    if (info != 0 || found != rank)
      throw std::runtime_error("fit_pca: LAPACK's dsyevr failed (info " + std::to_string(info) + ", " +
                               std::to_string(found) + " of " + std::to_string(rank) + " eigenpairs)");
    for (int j = 0; j < rank; ++j) {
      const int from = rank - 1 - j;  // decreasing order
      model.variance[j] = std::max(0.0, w[from]);
      std::copy_n(z.data() + static_cast<std::size_t>(from) * dd, dd, model.basis.data() + j * dd);
    }
  } else {
    // The centred data, row-major n×d, is the column-major d×n matrix Aᵀ = V·S·Uᵀ: its left
    // singular vectors (d × min(n, d)) are the components, S²/n their variances.
    std::vector<double> a(n * dd);
    centred_rows(data, dd, rows, model.mean, 0, n, a.data());
    for (const double v : a) model.total_variance += v * v;
    model.total_variance /= static_cast<double>(n);
    const std::size_t s = full;
    std::vector<double> sigma(s), u(dd * s), vt(s * n);
    const int info = openblas::dgesdd('S', d, static_cast<int>(n), a.data(), d, sigma.data(), u.data(), d, vt.data(),
                                      static_cast<int>(s));
    if (info != 0) throw std::runtime_error("fit_pca: LAPACK's dgesdd failed (info " + std::to_string(info) + ")");
    for (int j = 0; j < rank; ++j) model.variance[j] = sigma[j] * sigma[j] / static_cast<double>(n);
    std::copy_n(u.data(), dd * rank, model.basis.data());
  }
  fix_signs(model.basis, d, rank);
  return model;
}

PcaModel fit_pca_choosing(const float* data, int d, const std::vector<std::size_t>& rows,
                          const std::function<int(const std::vector<double>&)>& choose) {
  return fit_pca_choosing(rows_in_memory(data, d, rows), rows, choose);
}

PcaModel fit_pca_choosing(const ClipRows& data, const std::vector<std::size_t>& rows,
                          const std::function<int(const std::vector<double>&)>& choose) {
  check_arguments(data, rows);
  const int d = data.dimension();
  if (rows.size() < static_cast<std::size_t>(d)) {
    // Fewer rows than dimensions: the SVD gives the whole spectrum anyway; keep a prefix.
    PcaModel model = fit_pca(data, rows);
    const int p = choose(model.variance);
    check_p(model, p, "fit_pca_choosing");
    model.rank = p;
    model.variance.resize(p);
    model.basis.resize(static_cast<std::size_t>(p) * d);
    return model;
  }
  return fit_pca_choosing(pca_moments(data, rows), choose);
}

PcaMoments pca_moments(const ClipRows& data, const std::vector<std::size_t>& rows, const PcaShare* share) {
  check_arguments(data, rows);
  PcaMoments m;
  m.dimension = data.dimension();
  m.count = rows.size();
  m.mean = exact_mean(data, rows, share);
  m.covariance = exact_covariance(data, rows, m.mean, share);
  return m;
}

PcaModel fit_pca_choosing(PcaMoments&& moments, const std::function<int(const std::vector<double>&)>& choose) {
  const int d = moments.dimension;
  const std::size_t dd = static_cast<std::size_t>(d);
  MOCAPZ_EXPECTS(moments.count >= dd && moments.covariance.size() == dd * dd, "moments of n >= D rows");
  PcaModel model;
  model.dimension = d;
  model.count = moments.count;
  model.mean = std::move(moments.mean);
  std::vector<double> c = std::move(moments.covariance);
  for (std::size_t j = 0; j < dd; ++j) model.total_variance += c[j * dd + j];
  std::vector<double> diag(dd), off(dd), tau(dd);
  int info = openblas::dsytrd('U', d, c.data(), d, diag.data(), off.data(), tau.data());
  if (info != 0) throw std::runtime_error("fit_pca: LAPACK's dsytrd failed (info " + std::to_string(info) + ")");
  // Every eigenvalue (dsterf works in place: on copies).
  std::vector<double> values(diag), scratch(off);
  info = openblas::dsterf(d, values.data(), scratch.data());
  if (info != 0) throw std::runtime_error("fit_pca: LAPACK's dsterf failed (info " + std::to_string(info) + ")");
  std::vector<double> decreasing(values.rbegin(), values.rend());
  for (double& v : decreasing) v = std::max(0.0, v);
  const int p = choose(decreasing);
  model.rank = d;
  check_p(model, p, "fit_pca_choosing");
  model.rank = p;
  model.variance.assign(decreasing.begin(), decreasing.begin() + p);
  model.basis.assign(dd * p, 0.0);
  if (p > 0) {
    // The top p eigenvectors of the tridiagonal matrix, then back to C's basis: Q·Z.
    std::vector<double> w(dd), z(dd * p);
    std::vector<int> support(2 * static_cast<std::size_t>(p));
    int found = 0;
    int tryrac = 1;
    off[dd - 1] = 0.0;  // dstemr reads e with n entries
    info = openblas::dstemr('V', 'I', d, diag.data(), off.data(), 0.0, 0.0, d - p + 1, d, &found, w.data(), z.data(), d,
                            p, support.data(), &tryrac);
    if (info != 0 || found != p)
      throw std::runtime_error("fit_pca: LAPACK's dstemr failed (info " + std::to_string(info) + ", " +
                               std::to_string(found) + " of " + std::to_string(p) + " eigenvectors)");
    info = openblas::dormtr('L', 'U', 'N', d, p, c.data(), d, tau.data(), z.data(), d);
    if (info != 0) throw std::runtime_error("fit_pca: LAPACK's dormtr failed (info " + std::to_string(info) + ")");
    for (int j = 0; j < p; ++j)  // decreasing order
      std::copy_n(z.data() + static_cast<std::size_t>(p - 1 - j) * dd, dd, model.basis.data() + j * dd);
    fix_signs(model.basis, d, p);
  }
  return model;
}

void project(const PcaModel& model, const float* x, int p, double* coeffs) {
  check_p(model, p, "project");
  if (p == 0) return;
  const int d = model.dimension;
  std::vector<double> centred(d);
  for (int i = 0; i < d; ++i) centred[i] = x[i] - model.mean[i];
  openblas::dgemv(openblas::kColMajor, openblas::kTrans, d, p, 1.0, model.basis.data(), d, centred.data(), 1, 0.0,
                  coeffs, 1);
}

void reconstruct(const PcaModel& model, const double* coeffs, int p, double* x) {
  check_p(model, p, "reconstruct");
  const int d = model.dimension;
  std::copy_n(model.mean.data(), d, x);
  if (p == 0) return;
  openblas::dgemv(openblas::kColMajor, openblas::kNoTrans, d, p, 1.0, model.basis.data(), d, coeffs, 1, 1.0, x, 1);
}

std::vector<double> residual_energy(const PcaModel& model) {
  const int rank = model.rank;
  const double n = static_cast<double>(model.count);
  std::vector<double> energy(rank + 1, 0.0);
  const bool full_spectrum =
      static_cast<std::size_t>(rank) == std::min(model.count, static_cast<std::size_t>(model.dimension));
  if (full_spectrum) return residual_energy(model.variance, model.count);
  {
    double head = 0.0;
    for (int p = 0; p <= rank; ++p) {
      energy[p] = std::max(0.0, n * (model.total_variance - head));
      if (p < rank) head += model.variance[p];
    }
  }
  return energy;
}

std::vector<double> residual_energy(const std::vector<double>& full_spectrum, std::size_t n) {
  // Tail sums: exactly 0 at p = rank, no cancellation against the total.
  const int rank = static_cast<int>(full_spectrum.size());
  std::vector<double> energy(rank + 1, 0.0);
  double tail = 0.0;
  for (int p = rank - 1; p >= 0; --p) energy[p] = static_cast<double>(n) * (tail += full_spectrum[p]);
  return energy;
}

}  // namespace mocapz::codec
