// Stages 2–3: K-means and PCA per cluster, for each candidate K. See model_fit.hpp.
#include "model_fit.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cmath>

#include "codec/share.hpp"
#include "mocap/bytes.hpp"
#include "encode_steps.hpp"
#include "kmeans.hpp"
#include "pca.hpp"

namespace mocapz::codec {
namespace {

// Per component, the low bits its basis entries need not keep (docs/CODEC.md: a component of
// small variance tolerates a coarser basis).
std::vector<std::uint8_t> basis_shifts(const std::vector<double>& variance, int p, const CodecSettings& settings) {
  std::vector<std::uint8_t> shifts(p, 0);
  if (settings.basis_rms_fraction <= 0 || p == 0) return shifts;
  const double H = settings.basis_rms_fraction * settings.tolerance_cm * std::sqrt(12.0 / p);
  for (int j = 0; j < p; ++j) {
    const double sigma = std::sqrt(std::max(variance[j], 0.0));
    if (!(sigma > 0)) {
      shifts[j] = static_cast<std::uint8_t>(settings.basis_bits - 2);
      continue;
    }
    const double units = H / sigma * std::ldexp(1.0, settings.basis_bits - 1);  // h_j in basis units
    int exponent = 0;
    std::frexp(units, &exponent);  // units = m·2^exponent, m in [0.5, 1): floor(log2) exactly
    const int shift = units >= 1 ? exponent - 1 : 0;
    shifts[j] = static_cast<std::uint8_t>(std::clamp(shift, 0, settings.basis_bits - 2));
  }
  return shifts;
}

// The cluster counts a topology of `rows` clip rows of `dimension` tries: `clusters`, then
// (clusters_by_bytes = R > 0) 2, 4, 8 and 16 times that while rows ≥ R × K × dimension.
std::vector<int> cluster_candidates(const CodecSettings& settings, std::size_t rows, int dimension) {
  std::vector<int> k{settings.clusters};
  if (settings.clusters_by_bytes > 0)
    for (long long next = 2LL * settings.clusters; next <= 16LL * settings.clusters; next *= 2) {
      if (static_cast<double>(rows) < settings.clusters_by_bytes * static_cast<double>(next) * dimension) break;
      k.push_back(static_cast<int>(next));
    }
  return k;
}

// The fewest components whose RMS reconstruction error per coordinate meets the target (or
// the fixed count), from a cluster's whole spectrum (n rows of D values).
int components_for(const std::vector<double>& spectrum, std::size_t n, int D, const CodecSettings& settings) {
  const int rank = static_cast<int>(spectrum.size());
  if (settings.fixed_components > 0) return std::min(settings.fixed_components, rank);
  const double target_rms = settings.pca_rms_fraction * settings.tolerance_cm;
  const std::vector<double> residual = residual_energy(spectrum, n);
  const double rows_times_dims = static_cast<double>(n) * D;
  int p = 0;
  while (p < rank && std::sqrt(residual[p] / rows_times_dims) > target_rms) ++p;
  return p;
}

// A cluster's model from its PCA: the mean in mean steps, the basis entries rounded to
// multiples of 2^shift (whole units when the shift is 0), then the encoder's floats.
ClusterModel quantised_model(const PcaModel& pca, int D, const CodecSettings& settings) {
  const int p = pca.rank;
  const double basis_scale = std::ldexp(1.0, settings.basis_bits - 1);
  const std::int32_t basis_limit = static_cast<std::int32_t>(basis_scale) - 1;
  ClusterModel model;
  model.components = p;
  model.mean_q.resize(D);
  for (int i = 0; i < D; ++i) model.mean_q[i] = quantize(pca.mean[i], settings.mean_step_cm);
  model.basis_shift = basis_shifts(pca.variance, p, settings);
  model.basis_q.resize(std::size_t(p) * D);
  for (int j = 0; j < p; ++j) {
    const double unit = std::ldexp(1.0, model.basis_shift[j]);
    const std::int32_t limit = basis_limit >> model.basis_shift[j];
    for (std::size_t i = std::size_t(j) * D; i < std::size_t(j + 1) * D; ++i)
      model.basis_q[i] = std::clamp(static_cast<std::int32_t>(std::lround(pca.basis[i] * basis_scale / unit)), -limit,
                                    limit) << model.basis_shift[j];
  }
  model.dequantize(settings.mean_step_cm, settings.basis_bits);
  return model;
}

// One cluster's model from its rows (fit_pca_choosing: moments, then the eigenvectors kept).
ClusterModel fit_cluster(const ClipRows& rows, const std::vector<std::size_t>& members, const CodecSettings& settings) {
  const int D = rows.dimension();
  const auto choose = [&](const std::vector<double>& spectrum) {
    return components_for(spectrum, members.size(), D, settings);
  };
  return quantised_model(fit_pca_choosing(rows, members, choose), D, settings);
}

// Stage 2 for one candidate K: the clusters and their members (row indices, increasing).
KMeansResult cluster_rows(const ClipRows& rows, int k, const CodecSettings& settings,
                          std::vector<std::vector<std::size_t>>& members, const WorkShare* share = nullptr) {
  KMeansSettings km;
  km.k = k;
  km.seed = settings.seed;
  KMeansResult clustering = kmeans(rows, km, share);
  members.assign(clustering.k, {});
  for (std::size_t i = 0; i < clustering.assignment.size(); ++i) members[clustering.assignment[i]].push_back(i);
  return clustering;
}

void start_codebook(Codebook& codebook, int clusters, const CodecSettings& settings) {
  codebook.clusters.assign(clusters, {});
  codebook.coefficient_step_cm = settings.coefficient_step_fraction * settings.tolerance_cm;
}

// Stages 2–3 for one candidate K in one process: its clusters' fits in parallel, or one after
// the other when `one_at_a_time` (each holds a D × D covariance).
std::vector<int> fit_codebook(const ClipMatrix& clips, const CodecSettings& settings, Codebook& codebook,
                              StageSeconds& seconds, bool one_at_a_time) {
  auto start = std::chrono::steady_clock::now();
  const ClipRows rows = clips.view();
  std::vector<std::vector<std::size_t>> members;
  const KMeansResult clustering = cluster_rows(rows, settings.clusters, settings, members);
  seconds.kmeans += seconds_since(start);
  start = std::chrono::steady_clock::now();
  start_codebook(codebook, clustering.k, settings);
  const auto fit = [&](int c) { codebook.clusters[c] = fit_cluster(rows, members[c], settings); };
  if (one_at_a_time) {
    for (int c = 0; c < clustering.k; ++c) fit(c);
  } else {
    tbb::parallel_for(0, clustering.k, fit);
  }
  seconds.pca += seconds_since(start);
  return clustering.assignment;
}

// A fitted model as bytes for the other processes (what quantised_model made before the floats).
void pack_model(std::uint64_t candidate, std::uint64_t cluster, const ClusterModel& m, std::vector<std::uint8_t>& out) {
  bytes::put_value(out, candidate);
  bytes::put_value(out, cluster);
  bytes::put_value(out, m.components);
  bytes::put_sized(out, m.mean_q);
  bytes::put_sized(out, m.basis_q);
  bytes::put_sized(out, m.basis_shift);
}

// Every process's packed models into their candidates' codebooks (a process's own among them).
void receive_models(const std::vector<std::vector<std::uint8_t>>& all, const CodecSettings& settings,
                    ModelCandidates& candidates) {
  for (const std::vector<std::uint8_t>& from : all) {
    const std::uint8_t* in = from.data();
    const std::uint8_t* end = in + from.size();
    while (in < end) {
      const auto j = static_cast<std::size_t>(bytes::take_value<std::uint64_t>(in, end));
      const auto c = static_cast<std::size_t>(bytes::take_value<std::uint64_t>(in, end));
      MOCAPZ_EXPECTS(j < candidates.codebooks.size() && c < candidates.codebooks[j].clusters.size(), "a cluster fitted");
      ClusterModel& model = candidates.codebooks[j].clusters[c];
      model.components = bytes::take_value<int>(in, end);
      bytes::take_sized(in, end, model.mean_q);
      bytes::take_sized(in, end, model.basis_q);
      bytes::take_sized(in, end, model.basis_shift);
      model.dequantize(settings.mean_step_cm, settings.basis_bits);
    }
  }
}

// The shared fit (model_fit.hpp): the processes cluster the rows of every candidate together
// (kmeans.hpp: each the nearest centres of its run of row blocks); each cluster of n >= D rows has its
// moments summed over the processes (pca.hpp PcaShare: exact, so the same bits at any process
// count); cluster number i (over every candidate, in order) is fitted by process i mod N, which
// sends its models to every other.
ModelCandidates fit_shared(const ClipMatrix& matrix, ModelCandidates candidates, const CodecSettings& settings,
                           bool one_at_a_time, EncodeShare& share, StageSeconds& seconds) {
  const ClipRows rows = matrix.view();
  const int D = matrix.dimension;
  const WorkShare work = share.work();
  struct Mine {
    std::size_t candidate;
    int cluster;
    PcaMoments moments;  // empty: fitted from its rows (n < D)
  };
  std::vector<Mine> mine;
  std::vector<std::vector<std::vector<std::size_t>>> members(candidates.clusters.size());
  // A cluster's model from its moments, or from its rows when it has fewer than D.
  const auto fit = [&](Mine& m) {
    const std::vector<std::size_t>& rows_of = members[m.candidate][m.cluster];
    const auto choose = [&](const std::vector<double>& s) { return components_for(s, rows_of.size(), D, settings); };
    candidates.codebooks[m.candidate].clusters[m.cluster] =
        m.moments.count ? quantised_model(fit_pca_choosing(std::move(m.moments), choose), D, settings)
                        : fit_cluster(rows, rows_of, settings);
    m.moments = {};
  };
  int next = 0;
  for (std::size_t j = 0; j < candidates.clusters.size(); ++j) {
    auto start = std::chrono::steady_clock::now();
    CodecSettings with_k = settings;
    with_k.clusters = candidates.clusters[j];
    candidates.assignments[j] = cluster_rows(rows, with_k.clusters, with_k, members[j], &work).assignment;
    start_codebook(candidates.codebooks[j], static_cast<int>(members[j].size()), with_k);
    seconds.kmeans += seconds_since(start);
    start = std::chrono::steady_clock::now();
    for (int c = 0; c < static_cast<int>(members[j].size()); ++c) {
      const bool owned = next++ % share.processes() == share.process();
      PcaMoments moments;
      if (members[j][c].size() >= static_cast<std::size_t>(D)) moments = pca_moments(rows, members[j][c], &work);
      if (!owned) continue;
      mine.push_back({j, c, std::move(moments)});
      if (one_at_a_time) fit(mine.back());  // a memory bound: one covariance at a time
    }
    seconds.pca += seconds_since(start);
  }
  const auto start = std::chrono::steady_clock::now();
  if (!one_at_a_time) tbb::parallel_for(std::size_t(0), mine.size(), [&](std::size_t i) { fit(mine[i]); });
  std::vector<std::uint8_t> out;
  for (const Mine& m : mine)
    pack_model(m.candidate, static_cast<std::uint64_t>(m.cluster), candidates.codebooks[m.candidate].clusters[m.cluster], out);
  mine.clear();
  receive_models(share.gather_to_all(std::move(out)), settings, candidates);
  seconds.pca += seconds_since(start);
  return candidates;
}

}  // namespace

ModelCandidates fit_candidates(std::size_t t, const PreparedClips& prepared, const CodecSettings& settings,
                               const EncodedDatabase& db, bool one_at_a_time, EncodeShare* share,
                               StageSeconds& seconds) {
  const ClipMatrix& matrix = prepared.matrices[t];
  ModelCandidates candidates;
  candidates.clusters = cluster_candidates(settings, matrix.row_count(), matrix.dimension);
  candidates.codebooks.assign(candidates.clusters.size(), db.codebooks[t]);
  candidates.assignments.resize(candidates.clusters.size());
  if (share) return fit_shared(matrix, std::move(candidates), settings, one_at_a_time, *share, seconds);
  std::vector<StageSeconds> fitted(candidates.clusters.size());
  const auto start = std::chrono::steady_clock::now();
  const auto fit = [&](std::size_t j) {
    CodecSettings with_k = settings;
    with_k.clusters = candidates.clusters[j];
    candidates.assignments[j] = fit_codebook(matrix, with_k, candidates.codebooks[j], fitted[j], one_at_a_time);
  };
  if (one_at_a_time) {
    for (std::size_t j = 0; j < candidates.clusters.size(); ++j) fit(j);
  } else {
    tbb::parallel_for(std::size_t(0), candidates.clusters.size(), fit);
  }
  // Wall time: the fits overlap; K-means the longest one's, PCA the rest.
  for (const StageSeconds& f : fitted) seconds.kmeans = std::max(seconds.kmeans, f.kmeans);
  seconds.pca = std::max(0.0, seconds_since(start) - seconds.kmeans);
  return candidates;
}

}  // namespace mocapz::codec
