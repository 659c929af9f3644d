// Every setting of the codec in one typed struct. The struct holds each default (with the
// measurement behind it); the table below (setting_specs) holds each name, range, unit and
// what it changes, and drives everything else: validate(), the canonical text and its hash
// stored in archives, `--set`, the JSON of configs and manifests, the clip-settings key and
// configs/default.json (tests/test_settings.cpp checks them all against the table).
#pragma once
#include <cstdint>
#include <span>
#include <string>
#include <variant>

namespace mocapz::codec {

struct CodecSettings {
  // Frames per clip, counting the boundary frame shared with the next clip (at 120 fps, 11
  // new frames = 92 ms per clip; measured on ../shared/data/cmu with fix-ups and
  // position-fitting decode: 12 beat 6, 8 and 10, and tied 16).
  int clip_frames = 12;
  // Distance of each bone's two axis markers from its pivot, cm (measured: 12 beat 5 and 8:
  // longer arms pin each bone's twist better, so fewer fix-ups; 15 costs more components
  // than it saves).
  double marker_offset_cm = 12.0;
  // Maximum joint-position error guaranteed for every joint of every frame, cm (measured as
  // docs/METHOD.md §6.1: decode to angles, FK on the subject's own skeleton).
  double tolerance_cm = 1.0;
  // Clusters of the global K-means (per skeleton topology): on small sets one PCA beats many
  // clusters once codebook bytes are counted.
  int clusters = 1;
  // Per cluster, keep the fewest principal components whose reconstruction RMS over the
  // cluster's clip vectors is at most this fraction of the tolerance. With the next setting
  // chosen together, on format 4 with its fix-up steps (docs/CODEC.md "Format 4"; bytes at
  // 1 cm, ../shared/data/cmu + cmu-bvh): 0.3 & 1.3 → 707 + 1,033 KB; 0.35 & 1.5 → 676 +
  // 1,018; 0.4 & 1.7 → 656 + 1,028; 0.5 & 2.0 → 641 + 1,095 (the two sets' best differ).
  double pca_rms_fraction = 0.4;
  // Quantisation step of PCA coefficients as a fraction of the tolerance (above; 0.4 & 1.7
  // also beat 0.3 & 1.3 at 0.1, 0.5 and 2 cm on cmu).
  double coefficient_step_fraction = 1.7;
  // Bits per basis entry (entries are in [−1, 1]; measured: 10 doubles the fix-ups, 14 costs
  // more codebook than it saves).
  int basis_bits = 12;
  // Format 4: the RMS per clip-vector coordinate that rounding the basis may add, as a
  // fraction of the tolerance; each component keeps only the bits its variance needs for
  // that (docs/CODEC.md "The codebook"). 0 keeps every component at basis_bits.
  double basis_rms_fraction = 0.015;
  // Quantisation of the cluster means, cm.
  double mean_step_cm = 0.01;
  // Clip anchors: ground position step (cm) and heading step (degrees); their error is then
  // far below any tolerance.
  double anchor_step_cm = 0.01;
  double anchor_yaw_step_deg = 0.001;
  // A joint off by more than this fraction of the tolerance gets a fix-up (format 4 with its
  // fix-up steps, cmu at 1 cm: 0.75 → 754 KB, 0.85 → 723, 0.92 → 705, 0.95 → 701, 0.98 → 697;
  // 0.95 leaves the AMC/BVH writer's rounding some room: docs/CODEC.md "Fix-up steps").
  double fixup_trigger_fraction = 0.95;
  // Format 4: a fix-up step moves the bone's farthest direct point by this fraction of the
  // tolerance (a translation step likewise); 0: a quarter of the slack (1 − trigger), the rule
  // of formats 1–3. Coarser steps cost fewer bits per correction; a motion they cannot bring
  // within the tolerance is fixed again at halved steps (cmu at 1 cm, trigger 0.85: formats
  // 1–3's 0.0375 → 832 KB, 0.075 → 788, 0.15 → 748, 0.3 → 723, 0.6 → 721, 1.2 → 732).
  double fixup_step_fraction = 0.4;
  // 1: per topology, the fitted components (above) or none at all — the cluster means, the
  // fix-ups carrying the motion — whichever gives the smaller archive, estimated by encoding
  // a sample of the topology's motions both ways (docs/CODEC.md "Components chosen by
  // bytes"; none wins at tight tolerances and on small sets, where the basis does not pay
  // for itself). 0: always the fitted components.
  int components_by_bytes = 1;
  // R > 0: per topology, besides `clusters`, 2, 4, 8, … times as many clusters are fitted
  // (K-means, PCA) while the topology has at least R × K × dimension clip rows — a cluster's
  // PCA needs rows well past its dimension, and below that K > 1 never paid in the scaling
  // bench (docs/CODEC.md "Scaling with the database, and K": up to 0.43 h, 4 to 8 × D rows) —
  // and the K (with its components or none, above) whose sample estimate is smallest is kept.
  // 0: K = clusters.
  double clusters_by_bytes = 4;
  // Seed of every random choice (K-means sampling and seeding).
  std::uint64_t seed = 1;
  // The reference paper's plain method, for comparison (bench/run_baselines.sh):
  // bezier = 0 clusters raw clip frames instead of Bezier control points; fixed_components
  // > 0 keeps that many components in every cluster instead of choosing from the tolerance;
  // fixups = 0 stores no corrections (the error is then whatever PCA leaves, unbounded).
  int bezier = 1;
  int fixed_components = 0;
  int fixups = 1;

  // Empty when valid, else a message naming the first bad key, its value and the range.
  std::string validate() const;
  // FNV-1a 64 over the canonical text: equal settings, equal hash.
  std::uint64_t hash() const;
  // The canonical text: `key=value` lines in table order (what archives store).
  std::string canonical_text() const;
  // Sets one field from text (`--set key=value`); returns an error naming the key when the
  // key is unknown or the value is not a number of the right kind.
  std::string set(const std::string& key, const std::string& value);
};

// One row of the settings table.
struct SettingSpec {
  const char* name;
  std::variant<int CodecSettings::*, double CodecSettings::*, std::uint64_t CodecSettings::*> member;
  // The valid range [min, max] (`min_open`: min itself excluded); `ranged` false: any value
  // of the type.
  bool ranged;
  double min, max;
  bool min_open;
  // Whether it changes the clip vectors (clip_settings_key; a sweep re-fits clips for it).
  bool shapes_clips;
  const char* doc;  // one line, units included: configs/default.json's "_name" text
};
// Every setting, in canonical order.
std::span<const SettingSpec> setting_specs();
// A setting's value as canonical text ("12", "0.85").
std::string setting_text(const CodecSettings& settings, const SettingSpec& spec);
// Its range as text ("[4, 64]", "(0, 0.99]"), empty when unranged.
std::string setting_range_text(const SettingSpec& spec);

}  // namespace mocapz::codec
