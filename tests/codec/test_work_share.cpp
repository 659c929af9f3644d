// K-means and PCA split between parts (codec/work_share.hpp), threads standing in for an MPI
// job's processes: the same bits as one part, at 2 and 3 parts.
#include <gtest/gtest.h>

#include <barrier>
#include <thread>

#include "codec/kmeans.hpp"
#include "codec/pca.hpp"
#include "codec_test_data.hpp"

namespace mocapz::codec {
namespace {

// The collective calls over `parts` threads.
struct Parts {
  explicit Parts(int n) : barrier(n), maxima(n), sums(n), bytes(n) {}
  std::barrier<> barrier;
  std::vector<std::vector<std::uint64_t>> maxima;
  std::vector<std::vector<std::int64_t>> sums;
  std::vector<std::vector<std::uint8_t>> bytes;

  WorkShare share(int part) {
    WorkShare w;
    w.part = part;
    w.parts = static_cast<int>(bytes.size());
    w.max = [this, part](std::vector<std::uint64_t>& v) {
      maxima[part] = v;
      barrier.arrive_and_wait();
      for (const auto& other : maxima)
        for (std::size_t i = 0; i < v.size(); ++i) v[i] = std::max(v[i], other.at(i));
      barrier.arrive_and_wait();
    };
    w.sum = [this, part](std::vector<std::int64_t>& v) {
      sums[part] = v;
      barrier.arrive_and_wait();
      for (std::size_t i = 0; i < v.size(); ++i) {
        v[i] = 0;
        for (const auto& other : sums) v[i] += other.at(i);
      }
      barrier.arrive_and_wait();
    };
    w.gather_to_all = [this, part](std::vector<std::uint8_t>&& mine) {
      bytes[part] = std::move(mine);
      barrier.arrive_and_wait();
      std::vector<std::vector<std::uint8_t>> all = bytes;
      barrier.arrive_and_wait();
      return all;
    };
    return w;
  }
};

template <class Run>
auto run_in_parts(int n, const Run& run) {
  Parts parts(n);
  std::vector<decltype(run(nullptr))> results(n);
  std::vector<std::thread> threads;
  for (int p = 0; p < n; ++p)
    threads.emplace_back([&, p] {
      const WorkShare share = parts.share(p);
      results[p] = run(&share);
    });
  for (std::thread& t : threads) t.join();
  return results;
}

TEST(WorkShare, KMeansIsTheSameBitsInParts) {
  // Overlapping blobs, N not a multiple of the 256-row block, larger than the batch.
  const int blob_count = 30, d = 20, per_blob = 211;
  std::vector<float> data;
  std::mt19937_64 random(7);
  std::normal_distribution<float> noise(0.0f, 1.0f);
  for (int b = 0; b < blob_count; ++b) {
    std::vector<float> centre(d);
    for (float& v : centre) v = 3.0f * noise(random);
    for (int r = 0; r < per_blob; ++r)
      for (int j = 0; j < d; ++j) data.push_back(centre[j] + noise(random));
  }
  const std::size_t n = data.size() / d;
  KMeansSettings s;
  s.k = 9;
  s.batch_size = 1000;
  s.max_iterations = 40;
  s.seeding_sample = 3000;
  s.full_passes = 2;
  const ClipRows rows(data.data(), n, d);
  const KMeansResult one = kmeans(rows, s);
  for (int parts : {2, 3}) {
    const auto results = run_in_parts(parts, [&](const WorkShare* share) { return kmeans(rows, s, share); });
    for (const KMeansResult& r : results) {
      EXPECT_EQ(r.assignment, one.assignment) << parts << " parts";
      EXPECT_EQ(r.centroids, one.centroids) << parts << " parts";
      EXPECT_EQ(r.iterations, one.iterations);
      EXPECT_EQ(r.inertia, one.inertia);
    }
  }
}

TEST(WorkShare, PcaMomentsAreTheSameBitsInParts) {
  // Real, correlated clip vectors of mixed scales (CMU AMC frames), more rows than units.
  const auto files = test::amc_files("07", "07_0");
  if (files.empty()) GTEST_SKIP() << "SKIPPED: shared data missing";
  std::vector<float> data;
  int d = 0;
  for (const auto& file : files)
    for (const auto& frame : test::read_amc_frames(file)) {
      d = static_cast<int>(frame.size());
      data.insert(data.end(), frame.begin(), frame.end());
    }
  const std::size_t n = data.size() / d;
  ASSERT_GT(n, 3000u);
  std::vector<std::size_t> listed;
  for (std::size_t i = 0; i < n; i += 1 + i % 3) listed.push_back(i);  // not every row, in order
  const ClipRows rows(data.data(), n, d);
  const PcaMoments one = pca_moments(rows, listed);
  for (int parts : {2, 3}) {
    const auto results = run_in_parts(parts, [&](const WorkShare* share) { return pca_moments(rows, listed, share); });
    for (const PcaMoments& m : results) {
      EXPECT_EQ(m.mean, one.mean) << parts << " parts";
      EXPECT_EQ(m.covariance, one.covariance) << parts << " parts";
    }
  }
  // And the moments are the covariance (to rounding): against a plain double sum.
  std::vector<double> mean(d, 0.0);
  for (const std::size_t r : listed)
    for (int j = 0; j < d; ++j) mean[j] += data[r * d + j];
  for (double& v : mean) v /= static_cast<double>(listed.size());
  for (int j = 0; j < d; ++j) EXPECT_NEAR(one.mean[j], mean[j], 1e-9 * (1 + std::abs(mean[j])));
  for (int a = 0; a < d; a += 7) {
    double c = 0.0;
    for (const std::size_t r : listed) c += (data[r * d + a] - mean[a]) * (data[r * d + a] - mean[a]);
    c /= static_cast<double>(listed.size());
    EXPECT_NEAR(one.covariance[std::size_t(a) * d + a], c, 1e-9 * (1 + c));
  }
}

}  // namespace
}  // namespace mocapz::codec
