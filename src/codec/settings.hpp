// Every setting of the codec in one typed struct: defaults, units and valid ranges here,
// checked by validate(), and a stable hash stored in archives to record what built them.
#pragma once
#include <cstdint>
#include <string>

namespace mocapz::codec {

struct CodecSettings {
  // Frames per clip, counting the boundary frame shared with the next clip. Defaults to 12
  // (at 120 fps, 11 new frames = 92 ms per clip; measured on ../shared/data/cmu with fix-ups
  // and position-fitting decode: 12 beat 6, 8 and 10, and tied 16). Range [4, 64].
  int clip_frames = 12;
  // Distance of each bone's two axis markers from its pivot, cm. Defaults to 12 (measured:
  // 12 beat 5 and 8: longer arms pin each bone's twist better, so fewer fix-ups; 15 costs
  // more components than it saves). Range (0, 100].
  double marker_offset_cm = 12.0;
  // Maximum joint-position error guaranteed for every joint of every frame, cm (measured
  // as docs/METHOD.md §6.1: decode to angles, FK on the subject's own skeleton). Defaults to 1.
  // Range [0.01, 100].
  double tolerance_cm = 1.0;
  // Clusters of the global K-means (per skeleton topology). Defaults to 1: on small sets one
  // PCA beats many clusters once codebook bytes are counted. Range [1, 65535].
  int clusters = 1;
  // Per cluster, keep the fewest principal components whose reconstruction RMS over the
  // cluster's clip vectors is at most this fraction of the tolerance. Defaults to 0.3
  // (measured: 0.15 spends more on components than fix-ups save; 0.5 the reverse).
  // Range (0, 10].
  double pca_rms_fraction = 0.3;
  // Quantisation step of PCA coefficients as a fraction of the tolerance, cm. Defaults
  // to 0.7 (measured best of 0.25, 0.5, 0.7). Range (0, 10].
  double coefficient_step_fraction = 0.7;
  // Bits per basis entry (entries are in [−1, 1]). Defaults to 12 (measured: 10 doubles
  // the fix-ups, 14 costs more codebook than it saves). Range [6, 16].
  int basis_bits = 12;
  // Quantisation of the cluster means, cm. Defaults to 0.01. Range (0, 1].
  double mean_step_cm = 0.01;
  // Clip anchors: ground position step (cm) and heading step (degrees). Defaults to
  // 0.01 cm and 0.001° (their error is then far below any tolerance). Range (0, 1].
  double anchor_step_cm = 0.01;
  double anchor_yaw_step_deg = 0.001;
  // A joint off by more than this fraction of the tolerance gets a fix-up. Defaults to
  // 0.85 (measured: fewer fix-ups than 0.75; the rest of the slack absorbs their
  // quantisation). Range (0, 1).
  double fixup_trigger_fraction = 0.85;
  // Seed of every random choice (K-means sampling and seeding). Defaults to 1.
  std::uint64_t seed = 1;
  // The reference paper's plain method, for comparison (bench/run_baselines.sh):
  // bezier = 0 clusters raw clip frames instead of Bezier control points; fixed_components
  // > 0 keeps that many components in every cluster instead of choosing from the tolerance;
  // fixups = 0 stores no corrections (the error is then whatever PCA leaves, unbounded).
  // Defaults 1, 0, 1 (mocapz's method).
  int bezier = 1;
  int fixed_components = 0;
  int fixups = 1;

  // Empty when valid, else a message naming the first bad key, its value and the range.
  std::string validate() const;
  // FNV-1a 64 over the canonical text of every field: equal settings, equal hash.
  std::uint64_t hash() const;
  // The canonical text: `key=value` lines in declaration order.
  std::string canonical_text() const;
  // Sets one field from text (`--set key=value`); returns an error naming the key when the
  // key is unknown or the value is not a number of the right kind.
  std::string set(const std::string& key, const std::string& value);
};

}  // namespace mocapz::codec
