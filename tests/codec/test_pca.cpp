// PCA: exact low-rank recovery, full-rank round trips, agreement of the two LAPACK paths,
// orthonormality and sign convention, residual energies, real CMU clip vectors, and
// byte-identical fits inside concurrent TBB tasks.
#include <gtest/gtest.h>
#include <tbb/parallel_for.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <numeric>
#include <stdexcept>

#include "codec/pca.hpp"
#include "mocap/error.hpp"
#include "codec_test_data.hpp"

namespace mocapz::codec {
namespace {

using test::Gaussian;

std::vector<std::size_t> all_rows(std::size_t n) {
  std::vector<std::size_t> rows(n);
  std::iota(rows.begin(), rows.end(), std::size_t{0});
  return rows;
}

// n rows of dimension d: mean + Σ_j a_ij · scale_j · v_j (v_j random, not orthogonal) for
// j < components, plus isotropic noise `noise`.
std::vector<float> low_rank(std::size_t n, int d, const std::vector<double>& scale, double noise,
                            std::uint64_t seed) {
  Gaussian g(seed);
  const int r = static_cast<int>(scale.size());
  std::vector<double> mean(d), v(static_cast<std::size_t>(r) * d);
  for (double& x : mean) x = 20.0 * g();
  for (double& x : v) x = g();
  std::vector<float> data(n * d);
  for (std::size_t i = 0; i < n; ++i) {
    std::vector<double> x(mean);
    for (int j = 0; j < r; ++j) {
      const double a = scale[j] * g();
      for (int t = 0; t < d; ++t) x[t] += a * v[j * d + t];
    }
    for (int t = 0; t < d; ++t) data[i * d + t] = static_cast<float>(x[t] + noise * g());
  }
  return data;
}

// Largest |x − x̂| over the rows when keeping p components, and the total squared error.
struct RoundTrip {
  double max_abs = 0.0;
  double squared = 0.0;
};
RoundTrip round_trip(const PcaModel& m, const float* data, const std::vector<std::size_t>& rows, int p) {
  RoundTrip out;
  const int d = m.dimension;
  std::vector<double> coeffs(std::max(p, 1)), x(d);
  for (const std::size_t r : rows) {
    const float* src = data + r * d;
    project(m, src, p, coeffs.data());
    reconstruct(m, coeffs.data(), p, x.data());
    for (int t = 0; t < d; ++t) {
      const double e = x[t] - src[t];
      out.max_abs = std::max(out.max_abs, std::fabs(e));
      out.squared += e * e;
    }
  }
  return out;
}

double max_abs_value(const std::vector<float>& data) {
  double m = 0.0;
  for (const float v : data) m = std::max(m, static_cast<double>(std::fabs(v)));
  return m;
}

void expect_orthonormal(const PcaModel& m, double tol) {
  const int d = m.dimension;
  for (int a = 0; a < m.rank; ++a)
    for (int b = 0; b <= a; ++b) {
      double dot = 0.0;
      for (int t = 0; t < d; ++t) dot += m.basis[a * d + t] * m.basis[b * d + t];
      EXPECT_NEAR(dot, a == b ? 1.0 : 0.0, tol) << "components " << a << ", " << b;
    }
}

void expect_well_formed(const PcaModel& m, int d) {
  EXPECT_EQ(m.dimension, d);
  ASSERT_EQ(m.mean.size(), static_cast<std::size_t>(d));
  ASSERT_EQ(m.basis.size(), static_cast<std::size_t>(d) * m.rank);
  ASSERT_EQ(m.variance.size(), static_cast<std::size_t>(m.rank));
  for (int j = 0; j < m.rank; ++j) {
    EXPECT_GE(m.variance[j], 0.0);
    if (j > 0) {
      EXPECT_LE(m.variance[j], m.variance[j - 1]);
    }
    // Sign convention: the largest-|value| entry is positive.
    const double* v = m.basis.data() + static_cast<std::size_t>(j) * d;
    int top = 0;
    for (int t = 1; t < d; ++t)
      if (std::fabs(v[t]) > std::fabs(v[top])) top = t;
    EXPECT_GT(v[top], 0.0) << "component " << j;
  }
}

// Σ over the first p components of each basis of |P1ᵀ P2|²: p when the subspaces agree.
double subspace_overlap(const PcaModel& a, const PcaModel& b, int p) {
  const int d = a.dimension;
  double s = 0.0;
  for (int i = 0; i < p; ++i)
    for (int j = 0; j < p; ++j) {
      double dot = 0.0;
      for (int t = 0; t < d; ++t) dot += a.basis[i * d + t] * b.basis[j * d + t];
      s += dot * dot;
    }
  return s;
}

TEST(Pca, RejectsBadArguments) {
  std::vector<float> data(12, 1.0f);
  EXPECT_THROW(fit_pca(data.data(), 3, {}), mocapz::ContractViolation);
  EXPECT_THROW(fit_pca(data.data(), 0, {0}), mocapz::ContractViolation);
  EXPECT_THROW(fit_pca(nullptr, 3, {0}), mocapz::ContractViolation);
  EXPECT_THROW(fit_pca(data.data(), 3, {0, 1}, 0), mocapz::ContractViolation);
  std::vector<float> bad(data);
  bad[4] = std::numeric_limits<float>::infinity();
  EXPECT_THROW(fit_pca(bad.data(), 3, {0, 1, 2}), mocapz::ContractViolation);
  EXPECT_NO_THROW(fit_pca(bad.data(), 3, {0, 2, 3}));  // row 1 is not fitted
  const PcaModel m = fit_pca(data.data(), 3, {0, 1, 2, 3});
  std::vector<double> c(4), x(3);
  EXPECT_THROW(project(m, data.data(), m.rank + 1, c.data()), mocapz::ContractViolation);
  EXPECT_THROW(reconstruct(m, c.data(), -1, x.data()), mocapz::ContractViolation);
}

TEST(Pca, KnownRankIsReproducedWithThatManyComponents) {
  const int d = 40, r = 5;
  const std::size_t n = 600;
  const auto data = low_rank(n, d, {9, 7, 5, 3, 1}, 0.0, 1);
  const auto rows = all_rows(n);
  const double scale = max_abs_value(data);
  for (const PcaMethod method : {PcaMethod::covariance, PcaMethod::svd}) {
    const PcaModel full = fit_pca(data.data(), d, rows, -1, method);
    expect_well_formed(full, d);
    EXPECT_EQ(full.rank, d);
    // Beyond r the spectrum is float rounding noise only.
    EXPECT_LT(full.variance[r], 1e-10 * full.variance[0]);
    EXPECT_GT(full.variance[r - 1], 1e-3 * full.variance[0]);

    const PcaModel m = fit_pca(data.data(), d, rows, r, method);
    expect_well_formed(m, d);
    ASSERT_EQ(m.rank, r);
    expect_orthonormal(m, 1e-12);
    EXPECT_LE(round_trip(m, data.data(), rows, r).max_abs, 1e-5 * scale);
    for (int j = 0; j < r; ++j) EXPECT_NEAR(m.variance[j], full.variance[j], 1e-10 * full.variance[0]);
  }
}

TEST(Pca, FullRankReproducesEveryRowToFloatPrecision) {
  const int d = 30;
  for (const std::size_t n : {std::size_t{200}, std::size_t{12}}) {  // covariance, SVD path
    const auto data = low_rank(n, d, std::vector<double>(d, 4.0), 0.5, 2);
    const auto rows = all_rows(n);
    const PcaModel m = fit_pca(data.data(), d, rows);
    expect_well_formed(m, d);
    EXPECT_EQ(m.rank, static_cast<int>(std::min<std::size_t>(n, d)));
    expect_orthonormal(m, 1e-12);
    EXPECT_LE(round_trip(m, data.data(), rows, m.rank).max_abs, 1e-6 * max_abs_value(data));
  }
}

TEST(Pca, BothLapackPathsAgree) {
  const int d = 25;
  std::vector<double> scale(d);
  for (int j = 0; j < d; ++j) scale[j] = 10.0 * std::pow(0.8, j);  // distinct variances
  for (const std::size_t n : {std::size_t{400}, std::size_t{18}}) {  // n >= d and n < d
    const auto data = low_rank(n, d, scale, 0.01, 3);
    const auto rows = all_rows(n);
    const PcaModel cov = fit_pca(data.data(), d, rows, -1, PcaMethod::covariance);
    const PcaModel svd = fit_pca(data.data(), d, rows, -1, PcaMethod::svd);
    const PcaModel aut = fit_pca(data.data(), d, rows);
    const int rank = static_cast<int>(std::min<std::size_t>(n, d));
    ASSERT_EQ(cov.rank, rank);
    ASSERT_EQ(svd.rank, rank);
    EXPECT_NEAR(cov.total_variance, svd.total_variance, 1e-12 * cov.total_variance);
    // With n < d the centred data has rank n − 1: the last component is arbitrary.
    const int meaningful = n < static_cast<std::size_t>(d) ? rank - 1 : rank;
    for (int j = 0; j < rank; ++j)
      EXPECT_NEAR(cov.variance[j], svd.variance[j], 1e-10 * cov.variance[0]) << "component " << j;
    for (int j = 0; j < meaningful; ++j)
      for (int t = 0; t < d; ++t)
        EXPECT_NEAR(cov.basis[j * d + t], svd.basis[j * d + t], 1e-6) << "component " << j;
    EXPECT_NEAR(subspace_overlap(cov, svd, meaningful), meaningful, 1e-9);
    // The automatic choice is one of the two, bit for bit.
    const PcaModel& expected = n >= static_cast<std::size_t>(d) ? cov : svd;
    EXPECT_EQ(aut.basis, expected.basis);
    EXPECT_EQ(aut.variance, expected.variance);
  }
}

TEST(Pca, CoefficientsHaveTheComponentVariances) {
  const int d = 10;
  const std::size_t n = 2000;
  const auto data = low_rank(n, d, {5, 4, 3, 2, 1}, 0.1, 4);
  const auto rows = all_rows(n);
  const PcaModel m = fit_pca(data.data(), d, rows);
  std::vector<double> sum2(m.rank, 0.0), sum(m.rank, 0.0), c(m.rank);
  for (const std::size_t r : rows) {
    project(m, data.data() + r * d, m.rank, c.data());
    for (int j = 0; j < m.rank; ++j) {
      sum[j] += c[j];
      sum2[j] += c[j] * c[j];
    }
  }
  for (int j = 0; j < m.rank; ++j) {
    EXPECT_NEAR(sum[j] / n, 0.0, 1e-9 * std::sqrt(m.variance[0]));
    EXPECT_NEAR(sum2[j] / n, m.variance[j], 1e-9 * m.variance[0]);
  }
}

TEST(Pca, ResidualEnergyOfTruncatedFitUsesTheTotal) {
  const int d = 12;
  const std::size_t n = 300;
  const auto data = low_rank(n, d, {6, 5, 4, 3, 2, 1}, 0.2, 5);
  const auto rows = all_rows(n);
  const PcaModel full = fit_pca(data.data(), d, rows);
  const PcaModel top = fit_pca(data.data(), d, rows, 4);
  const auto e_full = residual_energy(full);
  const auto e_top = residual_energy(top);
  ASSERT_EQ(e_full.size(), static_cast<std::size_t>(d + 1));
  ASSERT_EQ(e_top.size(), 5u);
  EXPECT_EQ(e_full[d], 0.0);
  for (int p = 0; p <= 4; ++p) {
    EXPECT_NEAR(e_top[p], e_full[p], 1e-9 * e_full[0]);
    EXPECT_NEAR(e_top[p], round_trip(top, data.data(), rows, p).squared, 1e-9 * e_full[0]);
  }
}

TEST(Pca, SubsetOfRowsIsFitted) {
  // Only the listed rows count: rows 0..99 from one distribution, 100..199 wildly different.
  const int d = 6;
  auto data = low_rank(100, d, {3, 2, 1}, 0.1, 6);
  const auto other = low_rank(100, d, {300, 200, 100}, 10.0, 7);
  data.insert(data.end(), other.begin(), other.end());
  std::vector<std::size_t> first = all_rows(100), shuffled = first;
  std::reverse(shuffled.begin(), shuffled.end());
  const PcaModel a = fit_pca(data.data(), d, first);
  const PcaModel direct = fit_pca(data.data(), d, all_rows(100));
  EXPECT_EQ(a.basis, direct.basis);
  EXPECT_EQ(a.count, 100u);
  const PcaModel b = fit_pca(data.data(), d, shuffled);  // order changes rounding only
  for (int j = 0; j < d; ++j) EXPECT_NEAR(a.variance[j], b.variance[j], 1e-10 * a.variance[0]);
}

TEST(Pca, ConcurrentFitsGiveTheSameBytesAsSerial) {
  // Four clusters of one matrix, of different sizes, one with fewer rows than dimensions.
  const int d = 48;
  const std::size_t n = 2600;
  std::vector<double> scale(d);
  for (int j = 0; j < d; ++j) scale[j] = 1.0 + j % 7;
  const auto data = low_rank(n, d, scale, 0.3, 8);
  std::vector<std::vector<std::size_t>> clusters(4);
  for (std::size_t i = 0; i < n; ++i) {
    const int c = i % 13 == 0 ? 3 : static_cast<int>(i % 3);
    if (c != 3 || clusters[3].size() < 30) clusters[c].push_back(i);
  }
  std::vector<PcaModel> serial(4), parallel(4);
  for (int c = 0; c < 4; ++c) serial[c] = fit_pca(data.data(), d, clusters[c]);
  for (int round = 0; round < 3; ++round) {
    tbb::parallel_for(0, 4, [&](int c) { parallel[c] = fit_pca(data.data(), d, clusters[c]); });
    for (int c = 0; c < 4; ++c) {
      ASSERT_EQ(serial[c].rank, parallel[c].rank);
      EXPECT_EQ(0, std::memcmp(serial[c].mean.data(), parallel[c].mean.data(), d * sizeof(double)));
      EXPECT_EQ(0, std::memcmp(serial[c].basis.data(), parallel[c].basis.data(),
                               serial[c].basis.size() * sizeof(double)));
      EXPECT_EQ(0, std::memcmp(serial[c].variance.data(), parallel[c].variance.data(),
                               serial[c].variance.size() * sizeof(double)));
    }
  }
  EXPECT_LT(clusters[3].size(), static_cast<std::size_t>(d));  // the SVD path ran too
}

// --- Real data: clip vectors of 8 consecutive AMC frames from a few of subject 07's walks.

class PcaCmu : public ::testing::Test {
 protected:
  void SetUp() override {
    auto files = test::amc_files("07", "07_0");
    if (files.empty())
      GTEST_SKIP() << "shared CMU data not found under " << test::shared_cmu()
                   << " (set MOCAPZ_SHARED_DATA); real-data PCA test skipped";
    files.resize(std::min<std::size_t>(files.size(), 4));
    set_ = test::clip_vectors(files, 8, 1);
    ASSERT_GT(set_.rows, static_cast<std::size_t>(set_.dim));  // the covariance path
  }
  test::VectorSet set_;
};

TEST_F(PcaCmu, ReconstructionErrorFallsWithComponentsAndMatchesResidualEnergy) {
  const auto rows = all_rows(set_.rows);
  const PcaModel m = fit_pca(set_.data.data(), set_.dim, rows);
  expect_well_formed(m, set_.dim);
  ASSERT_EQ(m.rank, set_.dim);
  const auto energy = residual_energy(m);
  const double scale = max_abs_value(set_.data);
  double previous = std::numeric_limits<double>::infinity();
  for (int p = 0; p <= m.rank; p += (p < 32 ? 1 : 37)) {
    const RoundTrip e = round_trip(m, set_.data.data(), rows, p);
    EXPECT_LE(e.squared, previous * (1 + 1e-12)) << "p = " << p;
    EXPECT_NEAR(e.squared, energy[p], 1e-9 * energy[0]) << "p = " << p;
    previous = e.squared;
  }
  const RoundTrip full = round_trip(m, set_.data.data(), rows, m.rank);
  EXPECT_LE(full.max_abs, 1e-6 * scale) << "full-rank reconstruction";
  // Real motion is highly redundant: a handful of components hold almost all the energy.
  EXPECT_LT(energy[16], 0.05 * energy[0]);
}

TEST_F(PcaCmu, SvdPathOnASmallClusterReproducesItsRows) {
  std::vector<std::size_t> rows;
  for (std::size_t i = 0; i < set_.rows && rows.size() < 150; i += 7) rows.push_back(i);
  ASSERT_LT(rows.size(), static_cast<std::size_t>(set_.dim));
  const PcaModel m = fit_pca(set_.data.data(), set_.dim, rows);
  expect_well_formed(m, set_.dim);
  EXPECT_EQ(m.rank, static_cast<int>(rows.size()));
  expect_orthonormal(m, 1e-10);
  EXPECT_LE(round_trip(m, set_.data.data(), rows, m.rank).max_abs, 1e-6 * max_abs_value(set_.data));
  const PcaModel cov = fit_pca(set_.data.data(), set_.dim, rows, 40, PcaMethod::covariance);
  for (int j = 0; j < 40; ++j) EXPECT_NEAR(cov.variance[j], m.variance[j], 1e-9 * m.variance[0]);
  EXPECT_NEAR(subspace_overlap(cov, m, 20), 20.0, 1e-6);
}

TEST(Pca, ChoosingFromTheSpectrumMatchesTheFullFit) {
  const int d = 40;
  for (const std::size_t n : {std::size_t{600}, std::size_t{25}}) {  // covariance path, SVD path
    const auto data = low_rank(n, d, {9, 7, 5, 3, 1, 0.5, 0.25}, 0.05, 3);
    const auto rows = all_rows(n);
    const PcaModel full = fit_pca(data.data(), d, rows);
    std::vector<double> seen;
    const PcaModel chosen = fit_pca_choosing(data.data(), d, rows, [&](const std::vector<double>& spectrum) {
      seen = spectrum;
      return 4;
    });
    ASSERT_EQ(seen.size(), std::min<std::size_t>(n, d));
    for (std::size_t j = 0; j < seen.size(); ++j) EXPECT_NEAR(seen[j], full.variance[j], 1e-10 * full.variance[0]) << j;
    ASSERT_EQ(chosen.rank, 4);
    EXPECT_NEAR(chosen.total_variance, full.total_variance, 1e-12 * full.total_variance);
    expect_orthonormal(chosen, 1e-12);
    EXPECT_NEAR(subspace_overlap(chosen, full, 4), 4.0, 1e-9);
    for (int j = 0; j < 4; ++j)  // same sign convention, so the same vectors
      for (int i = 0; i < d; ++i) EXPECT_NEAR(chosen.basis[j * d + i], full.basis[j * d + i], 1e-8) << j << "," << i;
  }
  std::vector<float> data(12, 1.0f);
  EXPECT_THROW(fit_pca_choosing(data.data(), 3, {0, 1, 2, 3}, [](const std::vector<double>&) { return 4; }),
               mocapz::ContractViolation);
}

}  // namespace
}  // namespace mocapz::codec
