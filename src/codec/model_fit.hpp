// Stages 2–3 (docs/METHOD.md §4.4–4.5): per topology, each candidate K's clusters by global
// K-means, then each cluster's PCA with the component count from the tolerance, quantised.
// Private to src/codec/.
#pragma once
#include <cstddef>

#include "codec/encoder.hpp"
#include "component_choice.hpp"

namespace mocapz::codec {

// How long one topology's stages took (they overlap other topologies').
struct StageSeconds {
  double kmeans = 0, pca = 0, choice = 0, encode = 0;
};

// Topology t's candidate K fitted (K = clusters, then clusters_by_bytes' larger ones): in
// parallel, or one after the other, and their clusters too, when `one_at_a_time` (each fit
// holds K-means' state and a PCA covariance). With a `share` (share.hpp: collective, one
// topology at a time) every process clusters the rows, the clusters' moments are summed over
// the processes, and each process fits the clusters it owns, then sends them to the others.
// The same models, bit for bit, in every case.
ModelCandidates fit_candidates(std::size_t t, const PreparedClips& prepared, const CodecSettings& settings,
                               const EncodedDatabase& db, bool one_at_a_time, EncodeShare* share,
                               StageSeconds& seconds);

}  // namespace mocapz::codec
