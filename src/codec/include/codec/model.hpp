// What the codec produces: per skeleton topology a codebook (reference skeleton, clusters
// with quantised means and bases), per motion its clips (cluster id, quantised anchor and
// coefficients) and its fix-ups. Everything here is integers plus the few settings needed to
// turn them back into numbers, so the archive stores it losslessly.
#pragma once
#include <algorithm>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "codec/basis_product.hpp"
#include "codec/markers.hpp"
#include "codec/settings.hpp"
#include "mocap/rotation.hpp"
#include "mocap/skeleton.hpp"

namespace mocapz::codec {

// Motion stream layouts (streams.hpp), which also fix the decode rules (docs/FORMAT.md):
// 1 = clips, fix-ups; 2 = constant channels first; 3 = run branches after the clips, and
// markers decoded by SolveRules::Portable (every frame on its own, the same bits on every
// machine); 4 = coefficients of a component marked `predicted` coded as the change from the
// previous clip's (same cluster), one context per component; 5 = the same layout, a frame that a
// clip without coefficients covers alone decoded from its cluster's mean clip solved once (decoder.cpp);
// 6 = the same decode, the fix-ups coded as symbols of adaptive distributions (fixup_coding.hpp).
// Streams are written in the latest.
constexpr int kLatestStreamVersion = 6;

struct ClusterModel {
  int components = 0;                 // p: coefficients per clip of this cluster
  std::vector<std::int32_t> mean_q;   // D, in units of Codebook::mean_step_cm
  std::vector<std::int32_t> basis_q;  // D × p, component after component, in 2^-(basis_bits-1)
  // Format 4, per component: its basis entries are multiples of 2^basis_shift (the low bits a
  // component of small variance does not need: docs/CODEC.md), and whether its coefficient
  // is coded as the change from the previous clip's (streams.cpp). Empty before format 4.
  std::vector<std::uint8_t> basis_shift;
  std::vector<std::uint8_t> predicted;
  // What the decoder multiplies with, derived from the above on load, in the form the
  // decoder of the stream version takes: formats 1–2 the dequantised floats (basis column
  // after column); format 3 mean_q as it is and the int16 basis in panels (basis_product.hpp:
  // an exact integer product, no float copy).
  std::vector<float> mean;
  std::vector<float> basis;  // D × p, column-major (formats 1–2, and the encoder's projection)
  BasisPanels panels;        // format 3
  bool loaded() const { return !mean.empty() || panels.dimension() > 0; }  // either form
  // The encoder's: the floats (it projects clips on the columns) and the panels (it decodes).
  void dequantize(double mean_step_cm, int basis_bits);
  // From stored values for `stream_version`'s decoder: formats 1–2 the floats, leaving mean_q
  // and basis_q empty (a reader needs only them: half the memory to touch on extract);
  // format 3 mean_q and the panels.
  void load_dequantized(const std::int32_t* mean_q, const std::int16_t* basis_q, int dimension, double mean_step_cm,
                        int basis_bits, int stream_version);
  // Format 3 on, with the panels already made (a format-4 reader decodes the basis into them).
  void load_panels(const std::int32_t* mean_q, int dimension, BasisPanels&& basis_panels);
};

struct Codebook {
  // The first skeleton of this topology: fixes the marker count (every skeleton of the
  // topology has the same). Markers themselves sit on each subject's own skeleton.
  std::shared_ptr<const Skeleton> reference;
  std::string topology;  // topology_key(*reference)
  // What decoding needs of the settings it was built with (the archive stores these per
  // codebook); the encoder and the archive reader always set them.
  int clip_frames = 0;
  bool bezier = true;  // clip vectors are 4 Bezier control points (else clip_frames raw frames)
  double marker_offset_cm = 0;
  double mean_step_cm = 0;
  int basis_bits = 0;
  double coefficient_step_cm = 0;  // coefficient_step_fraction × tolerance_cm
  std::vector<ClusterModel> clusters;
  // Stream 5: where every fix-up segment's adaptive probabilities start, learnt over the
  // topology's motions (streams.hpp fixup_priors_from; their meaning is the stream version's:
  // 5 P(0) per binary decision, 6 per distribution its cumulative shares in 255ths); empty:
  // even odds.
  std::vector<std::uint16_t> fixup_priors;

  int marker_count() const;
  int rows_per_clip() const { return bezier ? 4 : clip_frames; }  // control points or frames
  int dimension() const { return rows_per_clip() * 3 * marker_count(); }  // not free: builds a layout
};

// One bone's fix-up values, one per dof, held inline: a database without components has a
// fix-up for nearly every bone of every frame (millions), and a heap block each doubled the
// peak memory of compress. A bone has at most 7 dofs (ASF: rx ry rz tx ty tz l, each once;
// BVH: at most 6 channels, both parsers refuse more).
class FixUpDelta {
 public:
  static constexpr std::size_t kCapacity = 7;
  FixUpDelta() = default;
  explicit FixUpDelta(std::size_t n) { resize(n); }
  FixUpDelta(const std::vector<std::int32_t>& v);  // throws ContractViolation past kCapacity
  // New values 0; the same check. The values past size() are kept 0 (a shrink clears them),
  // so growing writes nothing: the decoder makes a record per fixed bone and frame.
  void resize(std::size_t n) {
    if (n > kCapacity) too_many_dofs();
    for (std::size_t i = n; i < size_; ++i) value_[i] = 0;
    size_ = static_cast<std::uint8_t>(n);
  }
  std::size_t size() const { return size_; }
  std::int32_t operator[](std::size_t i) const { return value_[i]; }
  std::int32_t& operator[](std::size_t i) { return value_[i]; }
  const std::int32_t* begin() const { return value_; }
  const std::int32_t* end() const { return value_ + size_; }
  bool operator==(const FixUpDelta& o) const { return std::equal(begin(), end(), o.begin(), o.end()); }

 private:
  [[noreturn]] static void too_many_dofs();
  std::int32_t value_[kCapacity] = {};
  std::uint8_t size_ = 0;
};

// An exact correction of one bone's channels in one frame, in fix-up steps (see fixups.hpp).
struct FixUp {
  int frame = 0;
  int bone = 0;
  FixUpDelta delta;  // one per dof of the bone
};

struct SpilledArrays;  // where a motion's arrays went under a memory bound (codec/spill.hpp)

struct EncodedMotion {
  std::string name;
  std::shared_ptr<const Skeleton> skeleton;  // the subject's own skeleton
  int codebook = 0;
  double fps = 120;
  int frame_count = 0;
  std::vector<std::int32_t> cluster;       // per clip
  std::vector<std::int32_t> anchor_q;      // per clip: x, z (anchor steps), yaw (yaw steps, unwrapped)
  std::vector<std::int32_t> coefficients;  // per clip, its cluster's p values, in coefficient steps
  std::vector<FixUp> fixups;               // by frame, then bone
  // The encoder keeps each finished motion's fix-ups packed (streams.hpp pack_fixups: range
  // coded, a few % of their memory) until they are written; `fixups` is then empty.
  std::vector<std::uint8_t> packed_fixups;  // empty: not packed (a pack is never empty)
  std::size_t packed_fixup_count = 0;
  // Stream 6 as the archive reader leaves a motion it decodes (streams.hpp FixupReading):
  // the fix-up segments still coded, segment s at coded_fixups[coded_fixup_offset[s],
  // coded_fixup_offset[s + 1]); decode_motion adds each to the channels as it reads it, so the
  // records of a whole motion never exist (docs/PIPELINE.md).
  std::vector<std::uint8_t> coded_fixups;
  std::vector<std::size_t> coded_fixup_offset;  // empty: the fix-ups are in `fixups` (or packed)
  ConstantChannels constants;              // channels stored once (markers.hpp)
  int fixup_refinement = 0;                // fix-up steps halved this many times (fixups.hpp)
  int stream_version = kLatestStreamVersion;  // its layout and decode rules (above)
  // Stream 3: per decode run (decoder.hpp) × bone, the branch and whole turns that make the
  // run, decoded on its own, continue the run before (the first run: start nearest to the
  // original): runs decode independently, and the angles are continuous across them.
  std::vector<EulerContinuation> run_branches;
  // What an AMC rewrite needs besides the values (lines before frame 1, bone line order).
  std::vector<std::string> header_lines;
  std::vector<int> amc_line_order;
  int first_frame_number = 1;
  int significant_digits = 0;  // of its source file's numbers (skeleton.hpp Motion); 0 unknown
  // Set when cluster, anchor_q, coefficients, run_branches and packed_fixups were moved to a
  // scratch file (a job with a memory bound, once the motion is encoded): arrays_of (spill.hpp)
  // brings them back; clip_count() still counts the clips.
  std::shared_ptr<const SpilledArrays> spilled;
  int clip_count() const;
  bool fixups_packed() const;
  std::size_t fixup_count() const { return fixups_packed() ? packed_fixup_count : fixups.size(); }
};

struct EncodedDatabase {
  CodecSettings settings;
  std::vector<Codebook> codebooks;
  std::vector<EncodedMotion> motions;
};

}  // namespace mocapz::codec
