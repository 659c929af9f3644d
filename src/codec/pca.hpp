// PCA of one cluster's clip vectors (docs/METHOD.md §4.5): mean m and an orthonormal basis P of
// principal components; a clip is stored as x̃ = Pᵀ(x − m) keeping p components and
// rebuilt as x ≈ P x̃ + m.
//
// Data: the rows of an N×D row-major float matrix (row i at data + i·D) listed in `rows`.
// Everything is computed in double through LAPACK(E):
//  - the mean m summed exactly (fixed point: pca_moments below);
//  - n >= D: covariance C = (X − m)ᵀ(X − m)/n, each unit of 1,024 rows by dsyrk, the units
//    added exactly (pca_moments), then dsyevr for the top eigenpairs only;
//  - n <  D: dgesdd (divide-and-conquer SVD) of the centred n×D data, whose right
//    singular vectors are the components and σ²/n their variances.
// The work is serial inside one call (but pca_moments with a share), with no global state
// besides switching OpenBLAS to one thread (once, process-wide), so fit_pca may run
// concurrently from many TBB tasks (one cluster each) and gives the same bytes whatever the
// thread or process count.
#pragma once
#include <cstddef>
#include <cstdint>
#include <functional>
#include <vector>

#include "codec/clip_rows.hpp"
#include "codec/work_share.hpp"

namespace mocapz::codec {

enum class PcaMethod {
  automatic,   // covariance when n >= D, SVD otherwise (the cheaper of the two)
  covariance,  // force dsyrk + dsyevr
  svd,         // force dgesdd on the centred data
};

struct PcaModel {
  // D: the mean of the fitted rows.
  std::vector<double> mean;
  // D × rank, component after component (column-major): entry i of component j is
  // basis[j·D + i]. Components by decreasing variance, unit norm, mutually orthogonal;
  // sign fixed so each component's largest-|value| entry (lowest index on ties) is
  // positive. The first p components are a prefix: basis[0 .. p·D).
  std::vector<double> basis;
  // rank: eigenvalues of the covariance (population: divided by n), decreasing, >= 0, in
  // the data's squared units. variance[j] is the mean squared coefficient of component j.
  std::vector<double> variance;
  // Trace of the covariance: the mean of |x − m|² over the fitted rows (>= Σ variance;
  // equal when rank is the full min(n, D)).
  double total_variance = 0.0;
  int dimension = 0;  // D
  int rank = 0;       // components kept: min(n, D, max_components)
  std::size_t count = 0;  // n: rows fitted
};

// Fits rows `rows` (indices into the N×D matrix; duplicates allowed, order irrelevant to the
// result up to rounding) of `data`. max_components < 0 keeps all min(n, D) components.
// ContractViolation when d < 1, rows is empty, data is null, max_components == 0, or a
// value of a listed row is not finite; std::runtime_error if LAPACK reports a failure.
PcaModel fit_pca(const float* data, int d, const std::vector<std::size_t>& rows,
                 int max_components = -1, PcaMethod method = PcaMethod::automatic);
// The same over rows wherever they are (codec/clip_rows.hpp); `rows` index them.
PcaModel fit_pca(const ClipRows& data, const std::vector<std::size_t>& rows, int max_components = -1,
                 PcaMethod method = PcaMethod::automatic);

// As fit_pca, but how many components to keep is chosen from the whole spectrum first:
// `choose(variances)` receives every eigenvalue (decreasing, min(n, D) of them) and returns
// p in [0, min(n, D)]; only those p eigenvectors are computed. With n >= D that is LAPACK's
// dsytrd + dsterf + dstemr + dormtr on the covariance (the back-transformation of p vectors
// instead of all D, the costly part of dsyevr for all); otherwise fit_pca's SVD, cut to p.
// The model's rank is p; total_variance is the whole trace.
PcaModel fit_pca_choosing(const float* data, int d, const std::vector<std::size_t>& rows,
                          const std::function<int(const std::vector<double>&)>& choose);
PcaModel fit_pca_choosing(const ClipRows& data, const std::vector<std::size_t>& rows,
                          const std::function<int(const std::vector<double>&)>& choose);

// Sums that are exact, so that the rows can be split between threads and processes in any
// way and the result is the same bits (docs/PIPELINE.md "Across machines"): integers of
// fixed-point values, scaled so that no sum can overflow.
using ExactSum = std::int64_t;

// A fit whose rows are split between processes (work_share.hpp): each accumulates over its
// run of fixed units of the listed rows and the collective sums combine them; every process
// then holds the same moments, bit for bit, whatever the part count.
using PcaShare = WorkShare;

// The listed rows' mean and covariance C = Σ (x − m)(x − m)ᵀ / n (upper triangle, column-major
// D × D), accumulated exactly: the mean from the values in fixed point, C from double blocks of
// 1,024 rows (dsyrk) each rounded to fixed point, every sum in ExactSum; with a share, the
// units in parallel (oneTBB). fit_pca and
// fit_pca_choosing compute theirs this way (so their results do not depend on a share).
struct PcaMoments {
  std::vector<double> mean;
  std::vector<double> covariance;
  std::size_t count = 0;
  int dimension = 0;
};
PcaMoments pca_moments(const ClipRows& data, const std::vector<std::size_t>& rows, const PcaShare* share = nullptr);
// fit_pca_choosing from moments of n >= D rows (the covariance is consumed).
PcaModel fit_pca_choosing(PcaMoments&& moments, const std::function<int(const std::vector<double>&)>& choose);

// coeffs[j] = component_j · (x − mean) for j < p. x has D values. ContractViolation
// unless 0 <= p <= model.rank.
void project(const PcaModel& model, const float* x, int p, double* coeffs);

// x = mean + Σ_{j<p} coeffs[j] · component_j (D values). ContractViolation unless
// 0 <= p <= model.rank.
void reconstruct(const PcaModel& model, const double* coeffs, int p, double* x);

// rank + 1 values: entry p is the total squared reconstruction error over the fitted rows
// when keeping p components, n · (total_variance − Σ_{j<p} variance[j]) — equal to
// n · Σ_{j>=p} variance[j] when the full spectrum was kept. Entry 0 is the energy about the
// mean; entries never increase; each is clamped >= 0.
std::vector<double> residual_energy(const PcaModel& model);
// The same from a whole spectrum (every eigenvalue, decreasing) of n rows: tail sums.
std::vector<double> residual_energy(const std::vector<double>& full_spectrum, std::size_t n);

}  // namespace mocapz::codec
