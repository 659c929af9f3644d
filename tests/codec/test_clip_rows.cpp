// The clip row store (codec/clip_rows.hpp): rows in a scratch file read back as written, in
// any order and across the motions' segments, and K-means and PCA over them giving the same
// bits as over the same rows in memory.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <memory>
#include <numeric>
#include <random>
#include <stdexcept>

#include "codec/clip_rows.hpp"
#include "codec/kmeans.hpp"
#include "codec/pca.hpp"
#include "codec_test_data.hpp"
#include "mocap/error.hpp"

namespace mocapz::codec {
namespace {

// `rows` (n × d) written to a scratch file as segments of the given sizes, in a shuffled
// order (the job writes motions as their parses finish), viewed in row order.
ClipRows stored_rows(const std::vector<float>& rows, int d, const std::vector<std::size_t>& sizes, std::uint64_t seed) {
  auto file = std::make_shared<ScratchFile>(std::filesystem::temp_directory_path().string());
  std::vector<std::size_t> first{0};
  for (const std::size_t s : sizes) first.push_back(first.back() + s);
  std::vector<std::size_t> order(sizes.size());
  std::iota(order.begin(), order.end(), 0);
  std::shuffle(order.begin(), order.end(), std::mt19937_64(seed));
  std::vector<std::uint64_t> offset(sizes.size());
  for (const std::size_t s : order)
    offset[s] = file->append(rows.data() + first[s] * d, sizes[s] * d * sizeof(float));
  return ClipRows(file, first, offset, d);
}

std::vector<std::size_t> segment_sizes(std::size_t n, std::uint64_t seed) {
  std::mt19937_64 random(seed);
  std::vector<std::size_t> sizes;
  for (std::size_t left = n; left > 0;) {
    const std::size_t s = std::min<std::size_t>(left, 1 + random() % 700);
    sizes.push_back(s);
    left -= s;
  }
  sizes.insert(sizes.begin() + sizes.size() / 2, 0);  // a motion with no rows
  return sizes;
}

TEST(ClipRows, ReadsBackWhatWasWrittenInAnyOrder) {
  const int d = 37;
  const std::size_t n = 5000;
  std::vector<float> rows(n * d);
  std::mt19937_64 random(3);
  for (float& v : rows) v = static_cast<float>(random() % 100000) * 0.01f;
  const ClipRows memory(rows.data(), n, d);
  const ClipRows file = stored_rows(rows, d, segment_sizes(n, 5), 7);
  ASSERT_EQ(file.size(), n);
  ASSERT_FALSE(file.in_memory());
  // In order (read a block ahead), backwards, at random, and spans across segments.
  for (std::size_t i = 0; i < n; ++i) ASSERT_EQ(0, std::memcmp(file.row(i), memory.row(i), d * sizeof(float))) << i;
  for (std::size_t i = n; i-- > 0;) ASSERT_EQ(0, std::memcmp(file.row(i), memory.row(i), d * sizeof(float))) << i;
  std::vector<float> scratch;
  for (int k = 0; k < 2000; ++k) {
    const std::size_t first = random() % n, count = std::min<std::size_t>(n - first, random() % 1500);
    const float* got = file.rows(first, count, scratch);
    ASSERT_EQ(0, std::memcmp(got, memory.row(first), count * d * sizeof(float))) << first << " " << count;
    const std::size_t i = random() % n;
    ASSERT_EQ(0, std::memcmp(file.row(i), memory.row(i), d * sizeof(float))) << i;
  }
  // Copies share the file; a row outside is a programmer's error.
  const ClipRows copy = file;
  EXPECT_EQ(0, std::memcmp(copy.row(n - 1), memory.row(n - 1), d * sizeof(float)));
  EXPECT_THROW(file.row(n), ContractViolation);
}

TEST(ClipRows, ScratchFolderThatCannotHoldAFileIsNamed) {
  try {
    ScratchFile f("/nonexistent-mocapz-folder/x");
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent-mocapz-folder/x"), std::string::npos) << e.what();
  }
}

TEST(ClipRows, KMeansAndPcaGiveTheSameBitsFromAScratchFile) {
  const int blob_count = 12, d = 30, per_blob = 407;
  std::vector<double> centres(static_cast<std::size_t>(blob_count) * d);
  test::Gaussian g(11);
  for (double& v : centres) v = 4.0 * g();
  const std::vector<float> data = test::blobs(centres, blob_count, d, per_blob, 1.0, 13, nullptr);
  const std::size_t n = static_cast<std::size_t>(blob_count) * per_blob;
  const ClipRows file = stored_rows(data, d, segment_sizes(n, 17), 19);
  KMeansSettings s;
  s.k = 8;
  s.batch_size = 700;
  s.max_iterations = 40;
  s.seeding_sample = 2000;
  s.full_passes = 2;
  for (const int threads : {1, 2}) {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
    const KMeansResult a = kmeans(data.data(), n, d, s), b = kmeans(file, s);
    ASSERT_EQ(a.assignment, b.assignment);
    ASSERT_EQ(a.centroids.size(), b.centroids.size());
    EXPECT_EQ(0, std::memcmp(a.centroids.data(), b.centroids.data(), a.centroids.size() * sizeof(float)));
    EXPECT_EQ(a.inertia, b.inertia);
    EXPECT_EQ(a.iterations, b.iterations);
    // PCA of one cluster both ways (n ≥ D: the covariance path), and of a few rows (n < D: SVD).
    std::vector<std::size_t> members;
    for (std::size_t i = 0; i < n; ++i)
      if (a.assignment[i] == 0) members.push_back(i);
    for (const std::vector<std::size_t>& rows : {members, std::vector<std::size_t>(members.begin(), members.begin() + 9)}) {
      const PcaModel p = fit_pca(data.data(), d, rows), q = fit_pca(file, rows);
      EXPECT_EQ(p.mean, q.mean);
      EXPECT_EQ(p.basis, q.basis);
      EXPECT_EQ(p.variance, q.variance);
      const auto choose = [](const std::vector<double>& spectrum) { return static_cast<int>(spectrum.size() / 2); };
      const PcaModel u = fit_pca_choosing(data.data(), d, rows, choose), v = fit_pca_choosing(file, rows, choose);
      EXPECT_EQ(u.basis, v.basis);
      EXPECT_EQ(u.variance, v.variance);
    }
  }
}

}  // namespace
}  // namespace mocapz::codec
