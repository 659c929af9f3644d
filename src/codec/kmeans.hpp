// Global K-means over clip vectors (docs/METHOD.md §4.4): k-means++ seeding on a deterministic
// sample, mini-batch updates (Sculley 2010, "Web-scale k-means clustering": per-centre
// learning rate 1/count), then full assignment passes over every row, each followed by
// recomputing every centroid exactly as the mean of its members.
//
// Data: N vectors of dimension D as a row-major float matrix (row i at data + i·D).
// Sums are accumulated in double.
//
// Determinism: the result depends only on the data, the settings and the seed — never on
// the thread count. Random numbers come from std::mt19937_64 (whose output sequence the
// standard fixes) turned into uniforms by our own arithmetic, never by
// std::uniform_*_distribution (implementation-defined). Parallel work is split into
// fixed-size row blocks whose boundaries never depend on the thread count; every
// reduction and every centre update is done serially in a fixed order.
//
// Threads: parallel over row blocks with oneTBB (limit it with tbb::global_control or a
// task_arena). Distances go through OpenBLAS's sgemm, kept to one thread
// (codec/openblas.hpp) so it never competes with TBB.
#pragma once
#include <cstddef>
#include <cstdint>
#include <vector>

#include "codec/clip_rows.hpp"
#include "codec/work_share.hpp"

namespace mocapz::codec {

struct KMeansSettings {
  // Number of clusters. Defaults to 1. Must be >= 1; k > N is reduced to k = N.
  int k = 1;
  // Rows drawn (uniformly, with replacement) per mini-batch step. Defaults to 2048.
  // When N <= batch_size every step uses all rows in row order instead.
  int batch_size = 2048;
  // Maximum number of mini-batch steps. Defaults to 200. 0 skips the mini-batch phase
  // (the full passes then refine the seeds: plain Lloyd).
  int max_iterations = 200;
  // Stop the mini-batch phase when a step moves the centres by less than this, relative:
  // sqrt(mean over centres of |Δc|²) / sqrt(mean over the sample of |x − sample mean|²)
  // (a dimensionless ratio: centre movement in units of the data's RMS spread).
  // Defaults to 1e-4. 0 never stops early.
  double tolerance = 1e-4;
  // k-means++ seeding runs on a deterministic random sample (distinct rows, drawn with the
  // seed) of max(seeding_sample, k) rows — all rows when N is smaller. Defaults to 20000.
  // Must be >= 1.
  int seeding_sample = 20000;
  // Candidates tried per new seed ("greedy k-means++", as in Arthur & Vassilvitskii 2007
  // and scikit-learn): the one that lowers the sample's potential most is kept.
  // 0 means automatic: 2 + floor(ln k). Defaults to 0.
  int seeding_trials = 0;
  // Full assignment passes at the end (each: assign every row to its nearest centre,
  // re-seed empty clusters, recompute centroids as exact means). Defaults to 1 (the single
  // "final full assignment pass"); more passes are Lloyd iterations. Must be >= 1.
  int full_passes = 1;
  // Seed of the random generator (sampling, seeding, mini-batches). Defaults to 1.
  std::uint64_t seed = 1;

  bool is_valid() const;
};

struct KMeansResult {
  // k × D row-major: centroid c at centroids[c·D .. c·D + D). Each is the exact mean
  // (accumulated in double, rounded to float) of its members in `assignment`.
  std::vector<float> centroids;
  // Per row (N): its cluster, in [0, k). The nearest centre (lowest index on ties) at the
  // last full pass, before that pass recomputed the means (i.e. a Lloyd step).
  std::vector<int> assignment;
  // Per cluster (k): number of rows assigned. Every cluster has >= 1 row (see below).
  std::vector<int> cluster_size;
  // Sum over rows of |x − centroid[assignment]|² against the final centroids, in the
  // data's squared units, computed exactly in double.
  double inertia = 0.0;
  // Mini-batch steps actually done (<= max_iterations).
  int iterations = 0;
  // The k actually used: min(settings.k, N).
  int k = 0;
};

// Clusters the N×D row-major float matrix `data`.
//
// Empty clusters are re-seeded, never dropped: after each full assignment, every empty
// cluster (in index order) takes the row farthest from its own centre (lowest row index on
// ties) among rows whose cluster has more than one member. So with k <= N every cluster
// ends with at least one member (possibly duplicating another centroid when the data has
// fewer than k distinct rows).
//
// N == 0 gives an empty result (k = 0). ContractViolation when d < 1,
// settings are invalid (!settings.is_valid()), data is null with N > 0, or a value is
// not finite.
KMeansResult kmeans(const float* data, std::size_t n, int d, const KMeansSettings& settings);
// The same over rows wherever they are (codec/clip_rows.hpp): the same result for the same rows.
// With a `share` (collective: every process has every row), each process computes the
// nearest centres of its run of row blocks and moves its run of centres, and copies them to
// the others (work_share.hpp): the same result at any process count.
KMeansResult kmeans(const ClipRows& rows, const KMeansSettings& settings, const WorkShare* share = nullptr);

// Nearest centroid (lowest index on ties) of every row: the same block-wise, deterministic
// GEMM assignment the final pass uses. `centroids` is k×D row-major. Fills assignment (N)
// and, when not null, distance (N, squared, clamped >= 0, float precision).
void assign_nearest(const float* data, std::size_t n, int d, const float* centroids, int k,
                    int* assignment, float* distance);

}  // namespace mocapz::codec
