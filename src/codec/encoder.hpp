// Encoding a whole database (DESIGN.md §2): motions → markers on each subject's skeleton,
// one codebook per topology → clips + Bezier control points → global K-means per topology → PCA per
// cluster with the component count from the tolerance → quantised coefficients → decode
// (the decoder's own code) → fix-ups until every joint of every frame is within the
// tolerance. The stages are the functions below; encode_database only calls them in order.
#pragma once
#include <string>
#include <vector>

#include "codec/model.hpp"
#include "codec/settings.hpp"

namespace mocapz::codec {

struct NamedMotion {
  std::string name;
  Motion motion;
};

// Clip vectors of one topology: rows × dimension floats, row-major.
struct ClipMatrix {
  int dimension = 0;
  std::vector<float> rows;
  std::vector<std::size_t> first_row;  // per motion of this topology
  std::size_t row_count() const { return dimension ? rows.size() / dimension : 0; }
};

struct EncodeReport {
  int motions_over_tolerance = 0;  // frames that even full fix-ups could not bring in (expected 0)
  long long frames_over_tolerance = 0;
  long long fixup_count = 0;
  std::vector<int> components;  // per cluster of every codebook, in order
  double seconds_prepare = 0, seconds_kmeans = 0, seconds_pca = 0, seconds_encode = 0;
};

// Stage 1: anchors (quantised) and clip vectors of one motion, written into `rows`.
void build_clips(const Motion& motion, const Codebook& codebook, const CodecSettings& settings,
                 EncodedMotion& encoded, float* rows);

// Stage 2–3: clusters of one topology (K-means, then PCA per cluster, quantised).
std::vector<int> fit_codebook(const ClipMatrix& clips, const CodecSettings& settings, Codebook& codebook,
                              EncodeReport& report);

// Stage 4: coefficients of one motion's clips against its clusters, then fix-ups.
void encode_motion(const Motion& motion, const Codebook& codebook, const CodecSettings& settings,
                   const float* rows, const int* assignment, EncodedMotion& encoded, EncodeReport& report);

// All stages over all motions (parallel with oneTBB; identical output at any thread count).
EncodedDatabase encode_database(const std::vector<NamedMotion>& motions, const CodecSettings& settings,
                                EncodeReport* report = nullptr);

}  // namespace mocapz::codec
