// K-means: recovery of separated blobs, exact means, determinism across thread counts and
// seeds, empty clusters, argument errors, and real CMU clip vectors.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <set>
#include <stdexcept>

#include "codec/kmeans.hpp"
#include "mocap/error.hpp"
#include "codec_test_data.hpp"

namespace mocapz::codec {
namespace {

using test::blobs;
using test::Gaussian;

std::vector<double> random_centres(int count, int dim, double scale, std::uint64_t seed) {
  Gaussian g(seed);
  std::vector<double> c(static_cast<std::size_t>(count) * dim);
  for (double& v : c) v = scale * g();
  return c;
}

KMeansResult run_with_threads(int threads, const std::vector<float>& data, std::size_t n, int d,
                              const KMeansSettings& s) {
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
  return kmeans(data.data(), n, d, s);
}

void expect_identical(const KMeansResult& a, const KMeansResult& b) {
  ASSERT_EQ(a.k, b.k);
  ASSERT_EQ(a.centroids.size(), b.centroids.size());
  ASSERT_EQ(a.assignment.size(), b.assignment.size());
  EXPECT_EQ(0, std::memcmp(a.centroids.data(), b.centroids.data(), a.centroids.size() * sizeof(float)));
  EXPECT_EQ(0, std::memcmp(a.assignment.data(), b.assignment.data(), a.assignment.size() * sizeof(int)));
  EXPECT_EQ(a.cluster_size, b.cluster_size);
  EXPECT_EQ(0, std::memcmp(&a.inertia, &b.inertia, sizeof(double)));
  EXPECT_EQ(a.iterations, b.iterations);
}

// Every centroid is the mean of its members; sizes and inertia agree with the assignment.
void expect_consistent(const KMeansResult& r, const float* data, std::size_t n, int d) {
  ASSERT_EQ(r.centroids.size(), static_cast<std::size_t>(r.k) * d);
  ASSERT_EQ(r.assignment.size(), n);
  std::vector<double> sum(r.centroids.size(), 0.0);
  std::vector<int> size(r.k, 0);
  for (std::size_t i = 0; i < n; ++i) {
    const int c = r.assignment[i];
    ASSERT_GE(c, 0);
    ASSERT_LT(c, r.k);
    ++size[c];
    for (int j = 0; j < d; ++j) sum[c * d + j] += data[i * d + j];
  }
  EXPECT_EQ(size, r.cluster_size);
  double inertia = 0.0;
  for (int c = 0; c < r.k; ++c) {
    ASSERT_GE(size[c], 1) << "cluster " << c << " is empty";
    for (int j = 0; j < d; ++j)
      EXPECT_EQ(static_cast<float>(sum[c * d + j] / size[c]), r.centroids[c * d + j]);
  }
  for (std::size_t i = 0; i < n; ++i)
    for (int j = 0; j < d; ++j) {
      const double v = static_cast<double>(data[i * d + j]) - r.centroids[r.assignment[i] * d + j];
      inertia += v * v;
    }
  EXPECT_NEAR(inertia, r.inertia, 1e-9 * std::max(1.0, inertia));
}

TEST(KMeans, SettingsValidity) {
  KMeansSettings s;
  EXPECT_TRUE(s.is_valid());
  s.k = 0;
  EXPECT_FALSE(s.is_valid());
  s = {};
  s.batch_size = 0;
  EXPECT_FALSE(s.is_valid());
  s = {};
  s.full_passes = 0;
  EXPECT_FALSE(s.is_valid());
  s = {};
  s.tolerance = -1;
  EXPECT_FALSE(s.is_valid());
}

TEST(KMeans, RejectsBadArguments) {
  std::vector<float> data(20, 1.0f);
  KMeansSettings s;
  s.k = 0;
  EXPECT_THROW(kmeans(data.data(), 10, 2, s), mocapz::ContractViolation);
  s.k = 2;
  EXPECT_THROW(kmeans(data.data(), 10, 0, s), mocapz::ContractViolation);
  EXPECT_THROW(kmeans(nullptr, 10, 2, s), mocapz::ContractViolation);
  data[7] = std::numeric_limits<float>::quiet_NaN();
  try {
    kmeans(data.data(), 10, 2, s);
    FAIL() << "NaN accepted";
  } catch (const mocapz::ContractViolation& e) {
    EXPECT_NE(std::string(e.what()).find("row 3"), std::string::npos) << e.what();
  }
}

TEST(KMeans, EmptyInputGivesEmptyResult) {
  KMeansSettings s;
  s.k = 3;
  const KMeansResult r = kmeans(nullptr, 0, 4, s);
  EXPECT_EQ(r.k, 0);
  EXPECT_TRUE(r.centroids.empty());
  EXPECT_TRUE(r.assignment.empty());
  EXPECT_EQ(r.inertia, 0.0);
}

TEST(KMeans, RecoversSeparatedBlobsExactly) {
  const int blob_count = 6, d = 12, per_blob = 300;
  const auto centres = random_centres(blob_count, d, 50.0, 7);
  std::vector<int> label;
  const auto data = blobs(centres, blob_count, d, per_blob, 0.5, 11, &label);
  const std::size_t n = label.size();
  KMeansSettings s;
  s.k = blob_count;
  s.batch_size = 256;  // N > batch: real mini-batches
  const KMeansResult r = kmeans(data.data(), n, d, s);
  ASSERT_EQ(r.k, blob_count);
  expect_consistent(r, data.data(), n, d);
  // A bijection blob ↔ cluster: every blob's points share one cluster, no two blobs share.
  std::map<int, int> cluster_of_blob;
  std::set<int> used;
  for (std::size_t i = 0; i < n; ++i) {
    auto [it, fresh] = cluster_of_blob.emplace(label[i], r.assignment[i]);
    if (fresh) used.insert(r.assignment[i]);
    EXPECT_EQ(it->second, r.assignment[i]) << "row " << i;
  }
  EXPECT_EQ(used.size(), static_cast<std::size_t>(blob_count));
  for (int c = 0; c < blob_count; ++c) EXPECT_EQ(r.cluster_size[c], per_blob);
  // Centroids sit on the true centres (noise 0.5 / sqrt(300) per coordinate).
  for (const auto& [b, c] : cluster_of_blob)
    for (int j = 0; j < d; ++j) EXPECT_NEAR(r.centroids[c * d + j], centres[b * d + j], 0.15);
  EXPECT_GE(r.iterations, 1);
}

TEST(KMeans, IdenticalAtOneAndTwoThreads) {
  // Overlapping blobs (a hard problem, many ties in nothing but rounding), N not a multiple
  // of the 256-row block, N larger than the batch.
  const int blob_count = 40, d = 24, per_blob = 251;
  const auto data = blobs(random_centres(blob_count, d, 3.0, 3), blob_count, d, per_blob, 1.0, 5, nullptr);
  const std::size_t n = static_cast<std::size_t>(blob_count) * per_blob;
  KMeansSettings s;
  s.k = 32;
  s.batch_size = 1000;
  s.max_iterations = 60;
  s.tolerance = 0.0;
  s.seeding_sample = 4000;
  s.full_passes = 3;
  const KMeansResult one = run_with_threads(1, data, n, d, s);
  const KMeansResult two = run_with_threads(2, data, n, d, s);
  expect_identical(one, two);
  EXPECT_EQ(one.iterations, 60);
  expect_consistent(one, data.data(), n, d);
}

TEST(KMeans, SameSeedSameResultDifferentSeedMayDiffer) {
  const int blob_count = 20, d = 8, per_blob = 100;
  const auto data = blobs(random_centres(blob_count, d, 2.0, 9), blob_count, d, per_blob, 1.0, 10, nullptr);
  const std::size_t n = static_cast<std::size_t>(blob_count) * per_blob;
  KMeansSettings s;
  s.k = 15;
  s.batch_size = 300;
  const KMeansResult a = kmeans(data.data(), n, d, s);
  const KMeansResult b = kmeans(data.data(), n, d, s);
  expect_identical(a, b);
  s.seed = 12345;
  const KMeansResult c = kmeans(data.data(), n, d, s);
  expect_consistent(c, data.data(), n, d);
  // Not a requirement, but with this much overlap another seed finds another local optimum.
  EXPECT_NE(0, std::memcmp(a.centroids.data(), c.centroids.data(), a.centroids.size() * sizeof(float)));
}

TEST(KMeans, MoreClustersThanDistinctRowsReseedsEmptyClusters) {
  // Three distinct points, ten copies each; k = 5 forces empty clusters to be re-seeded.
  const int d = 3;
  const float points[3][3] = {{0, 0, 0}, {10, 0, 0}, {0, 10, 5}};
  std::vector<float> data;
  for (int copy = 0; copy < 10; ++copy)
    for (const auto& p : points) data.insert(data.end(), p, p + d);
  const std::size_t n = 30;
  for (const int passes : {1, 2}) {
    KMeansSettings s;
    s.k = 5;
    s.full_passes = passes;
    const KMeansResult r = kmeans(data.data(), n, d, s);
    ASSERT_EQ(r.k, 5);
    expect_consistent(r, data.data(), n, d);  // includes: no cluster is empty
    EXPECT_EQ(r.inertia, 0.0);
    std::set<int> seen;
    for (int c = 0; c < r.k; ++c) {
      int which = -1;
      for (int p = 0; p < 3; ++p)
        if (std::equal(points[p], points[p] + d, r.centroids.begin() + c * d)) which = p;
      EXPECT_GE(which, 0) << "centroid " << c << " is not one of the points";
      seen.insert(which);
    }
    EXPECT_EQ(seen.size(), 3u);
  }
}

TEST(KMeans, KLargerThanNIsReducedToN) {
  const int d = 2;
  const std::vector<float> data = {0, 0, 1, 0, 0, 1, 5, 5};
  KMeansSettings s;
  s.k = 10;
  const KMeansResult r = kmeans(data.data(), 4, d, s);
  ASSERT_EQ(r.k, 4);
  expect_consistent(r, data.data(), 4, d);
  for (const int size : r.cluster_size) EXPECT_EQ(size, 1);
  EXPECT_EQ(r.inertia, 0.0);
}

TEST(KMeans, SingleClusterIsTheMean) {
  const int d = 5;
  Gaussian g(4);
  std::vector<float> data(1000 * d);
  for (float& v : data) v = static_cast<float>(100.0 + 3.0 * g());
  KMeansSettings s;
  const KMeansResult r = kmeans(data.data(), 1000, d, s);
  expect_consistent(r, data.data(), 1000, d);
}

TEST(KMeans, AssignNearestMatchesBruteForce) {
  const int d = 16, k = 9;
  Gaussian g(21);
  std::vector<float> data(777 * d), centres(k * d);
  for (float& v : data) v = static_cast<float>(g());
  for (float& v : centres) v = static_cast<float>(2.0 * g());
  std::vector<int> a(777);
  std::vector<float> dist(777);
  assign_nearest(data.data(), 777, d, centres.data(), k, a.data(), dist.data());
  int mismatches = 0;
  for (int i = 0; i < 777; ++i) {
    double best = std::numeric_limits<double>::infinity(), mine = 0.0;
    for (int c = 0; c < k; ++c) {
      double s = 0;
      for (int j = 0; j < d; ++j) {
        const double v = static_cast<double>(data[i * d + j]) - centres[c * d + j];
        s += v * v;
      }
      best = std::min(best, s);
      if (c == a[i]) mine = s;
    }
    EXPECT_NEAR(mine, best, 1e-4 * best);  // a near-tie may go either way in float
    EXPECT_NEAR(dist[i], mine, 1e-4 * mine + 1e-4);
    mismatches += mine != best;
  }
  EXPECT_LE(mismatches, 2);
}

// --- Real data: clip vectors of 8 consecutive AMC frames from subject 07's walks.

class KMeansCmu : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto files = test::amc_files("07", "07_0");
    if (files.empty())
      GTEST_SKIP() << "shared CMU data not found under " << test::shared_cmu()
                   << " (set MOCAPZ_SHARED_DATA); real-data K-means test skipped";
    set_ = test::clip_vectors(files, 8, 1);
    ASSERT_GT(set_.rows, 1000u);
    ASSERT_GT(set_.dim, 100);
  }
  test::VectorSet set_;
};

TEST_F(KMeansCmu, InertiaDecreasesAsKGrows) {
  double previous = std::numeric_limits<double>::infinity();
  for (const int k : {1, 4, 16}) {
    KMeansSettings s;
    s.k = k;
    s.batch_size = 1024;
    const KMeansResult r = kmeans(set_.data.data(), set_.rows, set_.dim, s);
    expect_consistent(r, set_.data.data(), set_.rows, set_.dim);
    EXPECT_LT(r.inertia, previous) << "k = " << k;
    previous = r.inertia;
  }
}

TEST_F(KMeansCmu, IdenticalAtOneAndTwoThreads) {
  KMeansSettings s;
  s.k = 16;
  s.batch_size = 512;
  s.max_iterations = 50;
  s.seeding_sample = 1500;
  s.full_passes = 2;
  const KMeansResult one = run_with_threads(1, set_.data, set_.rows, set_.dim, s);
  const KMeansResult two = run_with_threads(2, set_.data, set_.rows, set_.dim, s);
  expect_identical(one, two);
}

}  // namespace
}  // namespace mocapz::codec
