// K-means: greedy k-means++ seeding on a sample, Sculley mini-batch steps, full passes.
// See kmeans.hpp for the contract; the comments here explain how determinism is kept.
#include "kmeans.hpp"

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/partitioner.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <mutex>
#include <random>
#include <stdexcept>
#include <string>

#include "mocap/error.hpp"
#include "kmeans_blocks.hpp"

namespace mocapz::codec {
namespace {

using namespace kmeans_blocks;

// Nearest centre (lowest index on ties) of `count` rows, row r = source(r); parallel over
// fixed blocks, each row's answer independent of the others (so with a share each process
// does its run of blocks and the answers are copied to the others: work_share.hpp).
template <class Source>
void assign_rows(const Source& source, std::size_t count, int d, const std::vector<float>& shift,
                 const GemmCentres& centres, int* assignment, float* distance, const WorkShare* share = nullptr) {
  const auto [first_block, last_block] = my_units(share, block_count(count));
  const int k = centres.k;
  // Per-thread scratch, reused across blocks (its contents never carry over).
  tbb::enumerable_thread_specific<std::vector<float>> scratch;
  for_each_block(last_block, [&](std::size_t b) {
    const std::size_t first = b * kBlockRows;
    const std::size_t rows = std::min(kBlockRows, count - first);
    std::vector<float>& buffer = scratch.local();
    buffer.resize(kBlockRows * (d + 1 + static_cast<std::size_t>(k)));
    float* x = buffer.data();
    float* norm2 = x + kBlockRows * d;
    float* dist = norm2 + kBlockRows;
    gather_shifted([&](std::size_t r) { return source(first + r); }, rows, d, shift, x, norm2);
    block_distances(x, norm2, rows, d, centres, dist);
    for (std::size_t r = 0; r < rows; ++r) {
      const float* o = dist + r * k;
      int best = 0;
      for (int c = 1; c < k; ++c)
        if (o[c] < o[best]) best = c;
      assignment[first + r] = best;
      if (distance != nullptr) distance[first + r] = o[best];
    }
  }, first_block);
  if (!share) return;
  share_units(*share, block_count(count), kBlockRows, count, assignment);
  if (distance != nullptr) share_units(*share, block_count(count), kBlockRows, count, distance);
}

void check_finite(const ClipRows& rows) {
  const std::size_t n = rows.size(), d = static_cast<std::size_t>(rows.dimension()), blocks = block_count(n);
  std::vector<std::size_t> first_bad(blocks, std::numeric_limits<std::size_t>::max());
  tbb::enumerable_thread_specific<std::vector<float>> scratch;
  for_each_block(blocks, [&](std::size_t b) {
    const std::size_t count = std::min(n, (b + 1) * kBlockRows) - b * kBlockRows;
    const float* data = rows.rows(b * kBlockRows, count, scratch.local());
    for (std::size_t i = 0; i < count * d; ++i)
      if (!std::isfinite(data[i])) {
        first_bad[b] = b * kBlockRows * d + i;
        return;
      }
  });
  for (const std::size_t i : first_bad)
    if (i != std::numeric_limits<std::size_t>::max())
      contract_violated("kmeans", "finite values (value " + std::to_string(i % d) + " of row " + std::to_string(i / d) +
                                      " is not)");
}

// A deterministic random sample of m distinct row indices out of n, increasing (Floyd).
std::vector<std::size_t> sample_rows(std::size_t n, std::size_t m, Random& random) {
  std::vector<std::size_t> rows;
  rows.reserve(m);
  if (m >= n) {
    for (std::size_t i = 0; i < n; ++i) rows.push_back(i);
    return rows;
  }
  std::vector<char> taken(n, 0);
  for (std::size_t j = n - m; j < n; ++j) {
    const std::size_t t = static_cast<std::size_t>(random.below(j + 1));
    taken[taken[t] ? j : t] = 1;
  }
  for (std::size_t i = 0; i < n; ++i)
    if (taken[i]) rows.push_back(i);
  return rows;
}

// Greedy k-means++ on the shifted sample: m rows of d floats, rows [first, first + count)
// given by sample(first, count, scratch) (held, or gathered again). Returns k sample indices.
template <class Sample>
std::vector<std::size_t> seed_centres(const Sample& sample, const std::vector<float>& norm2, std::size_t m, int d, int k,
                                      int trials, Random& random, const WorkShare* share) {
  std::vector<std::size_t> chosen;
  chosen.reserve(k);
  chosen.push_back(static_cast<std::size_t>(random.below(m)));

  const std::size_t blocks = block_count(m);
  // Squared distances of every sample row to the given sample rows (as centres).
  auto distances_to = [&](const std::vector<std::size_t>& centres, std::vector<float>& out) {
    GemmCentres g;
    g.k = static_cast<int>(centres.size());
    g.shifted.resize(centres.size() * d);
    g.norm2.resize(centres.size());
    std::vector<float> one;
    for (std::size_t c = 0; c < centres.size(); ++c) {
      std::copy_n(sample(centres[c], 1, one), d, g.shifted.data() + c * d);
      g.norm2[c] = norm2[centres[c]];
    }
    out.resize(m * centres.size());
    tbb::enumerable_thread_specific<std::vector<float>> scratch;
    const auto [first_block, last_block] = my_units(share, blocks);
    for_each_block(last_block, [&](std::size_t b) {
      const std::size_t first = b * kBlockRows;
      const std::size_t rows = std::min(kBlockRows, m - first);
      block_distances(sample(first, rows, scratch.local()), norm2.data() + first, rows, d, g,
                      out.data() + first * centres.size());
    }, first_block);
    if (share) share_units(*share, blocks, kBlockRows * centres.size(), out.size(), out.data());
  };

  std::vector<float> closest;  // per sample row: squared distance to the nearest seed
  distances_to(chosen, closest);
  for (std::size_t i = 0; i < m; ++i)
    if (i == chosen[0]) closest[i] = 0.0f;  // exact, whatever the GEMM rounding
  std::vector<double> cumulative(m);
  std::vector<std::size_t> candidates(trials);
  std::vector<float> cand_dist;
  std::vector<double> block_potential(blocks * trials);

  while (static_cast<int>(chosen.size()) < k) {
    double potential = 0.0;
    for (std::size_t i = 0; i < m; ++i) cumulative[i] = potential += closest[i];
    for (int t = 0; t < trials; ++t) {
      if (potential > 0.0) {
        // D² sampling: the first row whose cumulative weight exceeds u·potential.
        const double target = random.uniform() * potential;
        const auto it = std::upper_bound(cumulative.begin(), cumulative.end(), target);
        std::size_t i = it == cumulative.end() ? m - 1 : static_cast<std::size_t>(it - cumulative.begin());
        while (closest[i] == 0.0f && i > 0) --i;  // never land on a zero-weight row
        candidates[t] = i;
      } else {
        candidates[t] = static_cast<std::size_t>(random.below(m));  // every row is a seed already
      }
    }
    distances_to(candidates, cand_dist);
    // Potential after adding each candidate: per-block partial sums, combined in block order.
    for_each_block(blocks, [&](std::size_t b) {
      const std::size_t end = std::min(m, (b + 1) * kBlockRows);
      for (int t = 0; t < trials; ++t) {
        double s = 0.0;
        for (std::size_t i = b * kBlockRows; i < end; ++i)
          s += std::min(closest[i], cand_dist[i * trials + t]);
        block_potential[b * trials + t] = s;
      }
    });
    int best = 0;
    double best_potential = std::numeric_limits<double>::infinity();
    for (int t = 0; t < trials; ++t) {
      double s = 0.0;
      for (std::size_t b = 0; b < blocks; ++b) s += block_potential[b * trials + t];
      if (s < best_potential) {
        best_potential = s;
        best = t;
      }
    }
    const std::size_t pick = candidates[best];
    chosen.push_back(pick);
    for (std::size_t i = 0; i < m; ++i)
      closest[i] = i == pick ? 0.0f : std::min(closest[i], cand_dist[i * trials + best]);
  }
  return chosen;
}

// Every empty cluster (in index order) takes the row farthest from its centre (lowest
// index on ties) among rows whose cluster keeps at least one other member.
void reseed_empty(std::vector<int>& assignment, std::vector<float>& distance, std::vector<int>& size) {
  const int k = static_cast<int>(size.size());
  if (std::find(size.begin(), size.end(), 0) == size.end()) return;
  std::vector<std::size_t> order(assignment.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return distance[a] > distance[b]; });
  std::size_t next = 0;
  for (int c = 0; c < k; ++c) {
    if (size[c] != 0) continue;
    while (next < order.size() && size[assignment[order[next]]] <= 1) ++next;
    if (next == order.size()) break;  // cannot happen with k <= n
    const std::size_t row = order[next++];
    --size[assignment[row]];
    assignment[row] = c;
    distance[row] = 0.0f;
    size[c] = 1;
  }
}

// Row i of the data (d floats): valid until this thread's next row of it (ClipRows::row).
struct DataRows {
  const ClipRows& rows;
  std::size_t d;
  const float* operator()(std::size_t i) const { return rows.row(i); }
};

// One cluster: every row, centred on the exact mean (what the full passes would reach,
// summed in the same row order), without sampling, seeding or mini-batches.
void single_cluster(const DataRows& row, std::size_t n, KMeansResult& result) {
  const std::size_t dd = row.d;
  std::vector<double> centre(dd, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    const float* x = row(i);
    for (std::size_t j = 0; j < dd; ++j) centre[j] += x[j];
  }
  for (double& v : centre) v /= static_cast<double>(n);
  result.assignment.assign(n, 0);
  result.cluster_size.assign(1, static_cast<int>(n));
  result.centroids.resize(dd);
  for (std::size_t j = 0; j < dd; ++j) result.centroids[j] = static_cast<float>(centre[j]);
  for (std::size_t i = 0; i < n; ++i) {
    const float* x = row(i);
    for (std::size_t j = 0; j < dd; ++j) {
      const double v = static_cast<double>(x[j]) - result.centroids[j];
      result.inertia += v * v;
    }
  }
}

// The seeding sample, its mean (the GEMM shift) and spread (the tolerance's unit).
struct SeedingSample {
  std::vector<std::size_t> index;  // m increasing row indices
  std::vector<float> shift;        // the sample mean
  std::vector<float> rows;         // m × d, shifted; empty when the data is in a scratch file
  std::vector<float> norm2;        // m: the shifted rows' squared norms
  double spread2 = 0.0;            // mean |x − mean|² over the sample (double)
};

// Rows [first, first + count) of the shifted sample: held, or (data in a scratch file, where
// holding them would take seeding_sample × D floats) gathered again, to the same floats.
struct ShiftedSample {
  const SeedingSample& sample;
  const DataRows& row;
  const float* operator()(std::size_t first, std::size_t count, std::vector<float>& scratch) const {
    const std::size_t dd = row.d;
    if (!sample.rows.empty()) return sample.rows.data() + first * dd;
    scratch.resize(count * (dd + 1));
    gather_shifted([&](std::size_t r) { return row(sample.index[first + r]); }, count, static_cast<int>(dd), sample.shift,
                   scratch.data(), scratch.data() + count * dd);
    return scratch.data();
  }
};

SeedingSample draw_sample(const DataRows& row, std::size_t n, std::size_t m, Random& random) {
  const std::size_t dd = row.d;
  SeedingSample sample;
  sample.index = sample_rows(n, m, random);
  std::vector<double> mean(dd, 0.0);
  for (const std::size_t i : sample.index) {
    const float* x = row(i);
    for (std::size_t j = 0; j < dd; ++j) mean[j] += x[j];
  }
  for (double& v : mean) v /= static_cast<double>(m);
  sample.shift.resize(dd);
  for (std::size_t j = 0; j < dd; ++j) sample.shift[j] = static_cast<float>(mean[j]);
  // The shifted rows held, or (data in a scratch file) only their norms: ShiftedSample.
  const bool hold = row.rows.in_memory();
  sample.rows.resize(hold ? m * dd : 0);
  sample.norm2.resize(m);
  std::vector<float> scratch(hold ? 0 : kBlockRows * dd);
  for (std::size_t first = 0; first < m; first += kBlockRows) {
    const std::size_t count = std::min(kBlockRows, m - first);
    gather_shifted([&](std::size_t r) { return row(sample.index[first + r]); }, count, static_cast<int>(dd), sample.shift,
                   hold ? sample.rows.data() + first * dd : scratch.data(), sample.norm2.data() + first);
  }
  for (const std::size_t i : sample.index) {
    const float* x = row(i);
    for (std::size_t j = 0; j < dd; ++j) {
      const double v = x[j] - mean[j];
      sample.spread2 += v * v;
    }
  }
  sample.spread2 /= static_cast<double>(m);
  return sample;
}

// The k initial centres (k × d): the sample rows greedy k-means++ picks.
std::vector<double> seeded_centres(const DataRows& row, const SeedingSample& sample, int k,
                                   const KMeansSettings& settings, Random& random, const WorkShare* share) {
  const std::size_t dd = row.d;
  const int trials =
      settings.seeding_trials > 0 ? settings.seeding_trials : 2 + static_cast<int>(std::log(k));
  const std::vector<std::size_t> seeds = seed_centres(ShiftedSample{sample, row}, sample.norm2, sample.index.size(),
                                                      static_cast<int>(dd), k, trials, random, share);
  std::vector<double> centres(static_cast<std::size_t>(k) * dd);
  for (int c = 0; c < k; ++c) std::copy_n(row(sample.index[seeds[c]]), dd, centres.begin() + c * dd);
  return centres;
}

// Counting sort by cluster, stable: cluster c's items end up in
// grouped[start[c] .. start[c + 1]) in input order (item r is item(r), its cluster cluster[r];
// start has k + 1 entries, grouped `count`).
template <class Item>
void group_by_cluster(const int* cluster, std::size_t count, const Item& item,
                      std::vector<std::size_t>& start, std::vector<std::size_t>& grouped) {
  const std::size_t k = start.size() - 1;
  std::fill(start.begin(), start.end(), 0);
  for (std::size_t r = 0; r < count; ++r) ++start[cluster[r] + 1];
  for (std::size_t c = 0; c < k; ++c) start[c + 1] += start[c];
  std::vector<std::size_t> fill(start.begin(), start.end() - 1);
  for (std::size_t r = 0; r < count; ++r) grouped[fill[cluster[r]]++] = item(r);
}

// One mini-batch update: each centre moves toward its batch rows (by_centre[start[c] ..
// start[c + 1]), in batch order) at rate 1/count; moved[c] is how far, squared. Centres are
// independent, so updating them in parallel (each one serially) gives exactly the serial
// algorithm's result.
void move_centres(const DataRows& row, const std::vector<std::size_t>& start,
                  const std::vector<std::size_t>& by_centre, std::vector<std::int64_t>& counts,
                  std::vector<double>& centres, std::vector<double>& moved, const WorkShare* share) {
  const std::size_t dd = row.d, k = moved.size();
  const auto [first, last] = my_units(share, k);
  for_each_cluster(static_cast<int>(last), [&](int c) {
    std::vector<double> before(dd);
    double* centre = centres.data() + c * dd;
    std::copy_n(centre, dd, before.data());
    for (std::size_t at = start[c]; at < start[c + 1]; ++at) {
      const double eta = 1.0 / static_cast<double>(++counts[c]);
      const float* x = row(by_centre[at]);
      for (std::size_t j = 0; j < dd; ++j) centre[j] += eta * (x[j] - centre[j]);
    }
    double s = 0.0;
    for (std::size_t j = 0; j < dd; ++j) s += (centre[j] - before[j]) * (centre[j] - before[j]);
    moved[c] = s;
  }, static_cast<int>(first));
  if (!share) return;
  share_units(*share, k, dd, centres.size(), centres.data());
  share_units(*share, k, 1, k, moved.data());
  share_units(*share, k, 1, k, counts.data());
}

// Mini-batch steps (Sculley 2010): assign the batch to the step's centres in parallel, then
// move the centres (move_centres), until they move less than the tolerance (relative to the
// sample's spread). Returns the number of steps done.
int minibatch_steps(const DataRows& row, std::size_t n, int k, const KMeansSettings& settings,
                    const SeedingSample& sample, Random& random, std::vector<double>& centres, const WorkShare* share) {
  const int d = static_cast<int>(row.d);
  const bool whole = n <= static_cast<std::size_t>(settings.batch_size);
  const std::size_t batch = whole ? n : static_cast<std::size_t>(settings.batch_size);
  std::vector<std::size_t> batch_rows(batch), by_centre(batch), start(k + 1);
  std::vector<int> batch_assignment(batch);
  std::vector<std::int64_t> counts(k, 0);
  std::vector<double> moved(k);
  int iterations = 0;
  for (int step = 0; step < settings.max_iterations; ++step) {
    for (std::size_t r = 0; r < batch; ++r)
      batch_rows[r] = whole ? r : static_cast<std::size_t>(random.below(n));
    const GemmCentres g = prepare_centres(centres.data(), k, d, sample.shift);
    assign_rows([&](std::size_t r) { return row(batch_rows[r]); }, batch, d, sample.shift, g,
                batch_assignment.data(), nullptr, share);
    group_by_cluster(batch_assignment.data(), batch, [&](std::size_t r) { return batch_rows[r]; },
                     start, by_centre);
    move_centres(row, start, by_centre, counts, centres, moved, share);
    iterations = step + 1;
    double moved2 = 0.0;
    for (const double v : moved) moved2 += v;
    const double relative = sample.spread2 > 0.0 ? std::sqrt(moved2 / k / sample.spread2) : 0.0;
    if (relative < settings.tolerance) break;
  }
  return iterations;
}

// The rows of each cluster in increasing row order: cluster c's are
// members[start[c] .. start[c + 1]).
struct ClusterMembers {
  std::vector<std::size_t> start;    // k + 1
  std::vector<std::size_t> members;  // n
};

// Each centre the exact mean of its members, summed in row order: deterministic, and
// parallel over clusters.
void centre_on_means(const DataRows& row, const ClusterMembers& clusters, std::vector<double>& centres,
                     const WorkShare* share) {
  const std::size_t dd = row.d;
  const std::vector<std::size_t>& offset = clusters.start;
  const auto [first, last] = my_units(share, offset.size() - 1);
  for_each_cluster(static_cast<int>(last), [&](int c) {
    if (offset[c + 1] == offset[c]) return;  // only if k > n, which cannot happen
    double* centre = centres.data() + c * dd;
    std::fill_n(centre, dd, 0.0);
    for (std::size_t at = offset[c]; at < offset[c + 1]; ++at) {
      const float* x = row(clusters.members[at]);
      for (std::size_t j = 0; j < dd; ++j) centre[j] += x[j];
    }
    const double count = static_cast<double>(offset[c + 1] - offset[c]);
    for (std::size_t j = 0; j < dd; ++j) centre[j] /= count;
  }, static_cast<int>(first));
  if (share) share_units(*share, offset.size() - 1, dd, centres.size(), centres.data());
}

// Full passes: assign every row, re-seed empty clusters, exact means. Sets the result's
// assignment and cluster sizes; returns the last pass's members.
ClusterMembers full_passes(const DataRows& row, std::size_t n, int k, int passes,
                           const std::vector<float>& shift, std::vector<double>& centres,
                           KMeansResult& result, const WorkShare* share) {
  const int d = static_cast<int>(row.d);
  result.assignment.assign(n, 0);
  std::vector<float> distance(n);
  ClusterMembers clusters{std::vector<std::size_t>(k + 1), std::vector<std::size_t>(n)};
  for (int pass = 0; pass < passes; ++pass) {
    const GemmCentres g = prepare_centres(centres.data(), k, d, shift);
    assign_rows(row, n, d, shift, g, result.assignment.data(), distance.data(), share);
    result.cluster_size.assign(k, 0);
    for (const int c : result.assignment) ++result.cluster_size[c];
    reseed_empty(result.assignment, distance, result.cluster_size);
    group_by_cluster(result.assignment.data(), n, [](std::size_t i) { return i; }, clusters.start,
                     clusters.members);
    centre_on_means(row, clusters, centres, share);
  }
  return clusters;
}

// The result's float centroids and the exact inertia against them (per cluster, summed in
// cluster order).
void set_centroids_and_inertia(const DataRows& row, const ClusterMembers& clusters,
                               const std::vector<double>& centres, int k, KMeansResult& result) {
  const std::size_t dd = row.d;
  result.centroids.resize(centres.size());
  for (std::size_t i = 0; i < centres.size(); ++i) result.centroids[i] = static_cast<float>(centres[i]);
  std::vector<double> cluster_inertia(k, 0.0);
  for_each_cluster(k, [&](int c) {
    const float* centre = result.centroids.data() + c * dd;
    double s = 0.0;
    for (std::size_t at = clusters.start[c]; at < clusters.start[c + 1]; ++at) {
      const float* x = row(clusters.members[at]);
      for (std::size_t j = 0; j < dd; ++j) {
        const double v = static_cast<double>(x[j]) - centre[j];
        s += v * v;
      }
    }
    cluster_inertia[c] = s;
  });
  for (const double s : cluster_inertia) result.inertia += s;
}

}  // namespace

bool KMeansSettings::is_valid() const {
  return k >= 1 && batch_size >= 1 && max_iterations >= 0 && tolerance >= 0.0 &&
         std::isfinite(tolerance) && seeding_sample >= 1 && seeding_trials >= 0 && full_passes >= 1;
}

void assign_nearest(const float* data, std::size_t n, int d, const float* centroids, int k,
                    int* assignment, float* distance) {
  MOCAPZ_EXPECTS(d >= 1 && k >= 1, "d >= 1 and k >= 1");
  if (n == 0) return;
  // Shift by the centroids' mean: distances are translation invariant, cancellation is not.
  std::vector<double> centres(static_cast<std::size_t>(k) * d);
  std::vector<double> mean(d, 0.0);
  for (std::size_t i = 0; i < centres.size(); ++i) {
    centres[i] = centroids[i];
    mean[i % d] += centroids[i];
  }
  std::vector<float> shift(d);
  for (int j = 0; j < d; ++j) shift[j] = static_cast<float>(mean[j] / k);
  const GemmCentres g = prepare_centres(centres.data(), k, d, shift);
  assign_rows([&](std::size_t r) { return data + r * d; }, n, d, shift, g, assignment, distance);
}

KMeansResult kmeans(const float* data, std::size_t n, int d, const KMeansSettings& settings) {
  MOCAPZ_EXPECTS(d >= 1, "a dimension >= 1");
  MOCAPZ_EXPECTS(n == 0 || data != nullptr, "data");
  return kmeans(ClipRows(data, n, d), settings);
}

KMeansResult kmeans(const ClipRows& rows, const KMeansSettings& settings, const WorkShare* share) {
  const std::size_t n = rows.size();
  const int d = rows.dimension();
  MOCAPZ_EXPECTS(d >= 1, "a dimension >= 1");
  MOCAPZ_EXPECTS(settings.is_valid(), "valid settings (k >= 1, batch_size >= 1, ...)");
  KMeansResult result;
  if (n == 0) return result;
  check_finite(rows);

  const int k = static_cast<int>(std::min<std::size_t>(n, static_cast<std::size_t>(settings.k)));
  result.k = k;
  Random random(settings.seed);
  const DataRows row{rows, static_cast<std::size_t>(d)};
  if (k == 1) {
    single_cluster(row, n, result);
    return result;
  }

  const std::size_t m = std::min(n, static_cast<std::size_t>(std::max(settings.seeding_sample, k)));
  SeedingSample sample = draw_sample(row, n, m, random);
  std::vector<double> centres = seeded_centres(row, sample, k, settings, random, share);
  std::vector<float>().swap(sample.rows);  // freed (`= {}` keeps the capacity)
  result.iterations = minibatch_steps(row, n, k, settings, sample, random, centres, share);
  const ClusterMembers clusters = full_passes(row, n, k, settings.full_passes, sample.shift, centres, result, share);
  set_centroids_and_inertia(row, clusters, centres, k, result);
  return result;
}

}  // namespace mocapz::codec
