// Encoding a whole database (docs/METHOD.md §4): motions → markers on each subject's skeleton,
// one codebook per topology → clips + Bezier control points → global K-means per topology → PCA per
// cluster with the component count from the tolerance → quantised coefficients → decode
// (the decoder's own code) → fix-ups until every joint of every frame is within the
// tolerance. Each stage is a function of encoder.cpp; encode_database only calls them in order.
#pragma once
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "codec/clip_rows.hpp"
#include "codec/error_metric.hpp"
#include "codec/model.hpp"
#include "codec/settings.hpp"

namespace mocapz::codec {

class EncodeShare;  // an encode shared by several processes (share.hpp)

struct NamedMotion {
  std::string name;
  Motion motion;
};

// Clip vectors of one topology: rows × dimension floats, row-major, in memory (`rows`) or in
// a scratch file (`stored`, when the job bounds its memory: docs/PIPELINE.md "A memory bound").
struct ClipMatrix {
  int dimension = 0;
  std::vector<float> rows;
  std::vector<std::size_t> first_row;  // per motion of this topology
  ClipRows stored;                     // the rows when they are in a scratch file (rows empty)
  bool in_scratch() const { return !stored.in_memory(); }
  std::size_t row_count() const { return in_scratch() ? stored.size() : dimension ? rows.size() / dimension : 0; }
  // The rows wherever they are; valid while the matrix lives and is not changed.
  ClipRows view() const { return in_scratch() ? stored : ClipRows(rows.data(), row_count(), dimension); }
};

// One model a topology's choice tried (component_choice.hpp): K clusters, with their fitted
// components or none, and its estimated bytes.
struct ModelEstimate {
  int clusters = 1;
  bool none = false;
  long long bytes = 0;
};

// Per topology, what the choice of components by bytes (docs/CODEC.md) saw: the estimated
// archive bytes of its fitted model and of none (basis + streams, from a sample of its
// motions), and which it kept.
struct ComponentChoice {
  bool tried = false;      // false: the fitted model kept untried (see component_choice.hpp)
  bool none = false;       // kept: no components
  int clusters = 1;        // kept: K
  long long fitted_bytes = 0, none_bytes = 0;  // the estimates at the kept K (none: 0 if not tried)
  std::vector<ModelEstimate> models;           // every model tried, in the order tried
  int sample_motions = 0;
  long long sample_frames = 0, frames = 0;
};

struct EncodeReport {
  int motions_over_tolerance = 0;  // motions with frames even full fix-ups could not bring in
  long long frames_over_tolerance = 0;  // expected 0: a guarantee checked, not assumed
  // Per motion (input order): the error of the decoded motion, measured as docs/METHOD.md §6.1 on
  // the fix-up stage's final values (exactly what decode_motion returns).
  std::vector<ErrorStats> motion_error;
  ErrorAccumulator total_error;  // over every joint of every frame of every motion
  long long fixup_count = 0;
  std::vector<int> components;  // per cluster of every codebook, in order
  std::vector<ComponentChoice> component_choice;  // per codebook
  double seconds_prepare = 0, seconds_kmeans = 0, seconds_pca = 0, seconds_component_choice = 0, seconds_encode = 0;
};

// Stage 1 over a whole database: one codebook shell per topology, every motion's anchors and
// clip vectors. Depends only on the settings clip_settings_key names, so a sweep over K,
// the tolerance or the quantisation reuses it.
struct PreparedClips {
  EncodedDatabase database;        // motions with anchors; codebooks without clusters yet
  std::vector<ClipMatrix> matrices;  // per codebook
  std::vector<std::size_t> first_row;  // per motion: its first row in its topology's matrix
  double seconds = 0;
  // The clip vectors are in this scratch file (a job with a memory bound): the stages then
  // also fit one model at a time and move each encoded motion's arrays there (spill.hpp).
  std::shared_ptr<ScratchFile> scratch;
  bool in_scratch() const { return scratch != nullptr; }
};
// Throws FormatLimitError (naming the first such motion) when a motion is beyond the
// archive's reach (build_clip_block).
PreparedClips prepare_clips(const std::vector<NamedMotion>& motions, const CodecSettings& settings);

// Stage 1 in two steps, so a job can build each motion's clips as soon as it is parsed and
// drop its values (memory then grows with the clip vectors only): one motion's anchors and
// clip vectors on their own, then every block laid into the per-topology matrices (each
// block freed once copied). prepare_clips is exactly these two.
struct ClipBlock {
  ConstantChannels constants;
  std::vector<std::int32_t> anchor_q;  // 3 per clip
  std::vector<float> rows;             // clips × D; or empty once stored in a scratch file:
  std::uint64_t stored_at = kNotStored;  // their offset there
  std::size_t stored_floats = 0;         // and how many
  static constexpr std::uint64_t kNotStored = ~std::uint64_t(0);
  // Moves the rows into `scratch` (stored_at their offset; rows freed).
  void store(ScratchFile& scratch);
};
ClipBlock build_clip_block(const Motion& motion, const CodecSettings& settings);
// Blocks stored in `scratch` (all or none of them) make file-backed matrices.
PreparedClips assemble_clips(const std::vector<NamedMotion>& motions, std::vector<ClipBlock>&& blocks,
                             const CodecSettings& settings, std::shared_ptr<ScratchFile> scratch = nullptr);
// The settings stage 1 depends on, as text: equal keys ⇒ the same PreparedClips.
std::string clip_settings_key(const CodecSettings& settings);

// Stages 2–4 on prepared clips (made with the same clip_settings_key). A motion whose
// values were dropped after stage 1 (to bound memory) is brought back by `reload(i)`, one
// at a time per running task.
using MotionReloader = std::function<Motion(std::size_t motion)>;
// Called as motions finish their last stage (fix-ups and errors, the long one): how many, and
// their frames; first with (0, 0) when it starts. From worker threads, one call at a time.
using EncodeProgress = std::function<void(std::size_t motions_done, long long frames_done)>;
// With a `share`, this process encodes only its share of the motions (share.hpp); the writer
// returns the whole database, the others a database to be dropped (and no report).
EncodedDatabase encode_prepared(const std::vector<NamedMotion>& motions, const PreparedClips& prepared,
                                const CodecSettings& settings, EncodeReport* report = nullptr,
                                const MotionReloader& reload = {}, const EncodeProgress& progress = {},
                                EncodeShare* share = nullptr);
// The same, consuming the clips: their vectors are freed once every coefficient exists.
EncodedDatabase encode_prepared(const std::vector<NamedMotion>& motions, PreparedClips&& prepared,
                                const CodecSettings& settings, EncodeReport* report = nullptr,
                                const MotionReloader& reload = {}, const EncodeProgress& progress = {},
                                EncodeShare* share = nullptr);

// All stages over all motions (parallel with oneTBB; identical output at any thread count).
EncodedDatabase encode_database(const std::vector<NamedMotion>& motions, const CodecSettings& settings,
                                EncodeReport* report = nullptr);

}  // namespace mocapz::codec
