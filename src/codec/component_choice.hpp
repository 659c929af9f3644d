// Stage 3b (docs/CODEC.md "Components chosen by bytes"): per topology, the fitted model (each
// cluster's components from pca_rms_fraction) against none at all — the cluster means, with
// the fix-ups carrying the motion — by the bytes each gives: the basis it stores plus the
// streams of a sample of the topology's motions, encoded for real (projection, fix-ups,
// range coder), scaled to all its frames. Private to src/codec/.
#pragma once
#include <vector>

#include "codec/encoder.hpp"

namespace mocapz::codec {

// Runs for every codebook of `db` (fitted, clusters assigned by `assignment` per topology,
// rows laid out as `matrices`, `first_row` per motion) and strips the components of each
// whose estimate is smaller without them; `done` receives, per motion, the sample motions
// it encoded with the kept codebook. Deterministic: the sample, the encodes and the sums
// do not depend on the thread count. Skipped (kept: fitted) with fixed_components or
// fixups = 0 or components_by_bytes = 0.
// A motion the choice encoded already, with the codebook it kept (coefficients and fix-ups
// final; the stream's predictions are chosen later, over the whole database).
struct Encoded {
  bool ready = false;
  EncodedMotion motion;
  EncodeReport report;
};

std::vector<ComponentChoice> choose_components_by_bytes(EncodedDatabase& db, const std::vector<ClipMatrix>& matrices,
                                                        const std::vector<std::vector<int>>& assignment,
                                                        const std::vector<std::size_t>& first_row,
                                                        const std::vector<NamedMotion>& motions,
                                                        const CodecSettings& settings, const MotionReloader& reload,
                                                        std::vector<Encoded>* done);

}  // namespace mocapz::codec
