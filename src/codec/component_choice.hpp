// Stage 3b (docs/CODEC.md "Components chosen by bytes"): per topology, for each candidate K
// (setting clusters_by_bytes), the fitted model (each cluster's components from
// pca_rms_fraction) against none at all — the cluster means, with the fix-ups carrying the
// motion — by the bytes each gives: the basis and means it stores plus the streams of a
// sample of the topology's motions, encoded for real (projection, fix-ups, range coder),
// scaled to all its frames. Private to src/codec/.
#pragma once
#include <vector>

#include "codec/encoder.hpp"

namespace mocapz::codec {

// A motion the choice encoded already, with the codebook it kept (coefficients and fix-ups
// final; the stream's predictions are chosen later, over the whole database).
struct Encoded {
  bool ready = false;
  EncodedMotion motion;
  EncodeReport report;
};

// Per topology, the models fitted for each candidate K (clusters, then 2, 4, … × clusters:
// encoder.cpp), the first being K = clusters.
struct ModelCandidates {
  std::vector<int> clusters;
  std::vector<Codebook> codebooks;
  std::vector<std::vector<int>> assignments;  // per candidate: each clip row's cluster
};

// Keeps, for topology t (its motions `members`, in input order), the candidate K and its fitted components or none whose estimate
// is smallest (ties: the earlier, i.e. fewer clusters, fitted before none) as db.codebooks[t]
// and `assignment` (each of its clip rows' cluster).
// Rows laid out as `matrix`, `first_row` per motion; `done` (one per motion) receives the
// topology's sample motions encoded with the kept codebook. Deterministic: the sample, the
// encodes and the sums do not depend on the thread count. Topologies are independent: calls
// for different t may run at once (each reads and writes only topology t's codebook and
// motions).
// With a `share` (share.hpp), each process encodes the sample motions it owns and the byte
// counts are summed over the processes (collective: topologies one after the other); `done`
// receives only this process's.
// "none" is not tried with fixed_components, fixups = 0 or components_by_bytes = 0; with
// fixups = 0 nothing is tried (the first candidate, fitted, is kept).
ComponentChoice choose_model_by_bytes(std::size_t t, const std::vector<std::size_t>& members, EncodedDatabase& db,
                                      ModelCandidates& candidates, std::vector<int>& assignment, const ClipMatrix& matrix,
                                      const std::vector<std::size_t>& first_row, const std::vector<NamedMotion>& motions,
                                      const CodecSettings& settings, const MotionReloader& reload,
                                      std::vector<Encoded>& done, EncodeShare* share = nullptr);

}  // namespace mocapz::codec
