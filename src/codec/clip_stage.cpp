// Stage 1 of the encoder (docs/METHOD.md §4.1–4.3): per motion its constant channels, anchors
// and clip vectors (markers by FK, a Bezier fit per marker trajectory), then every motion's
// block laid into its topology's clip matrix.
#include "codec/encoder.hpp"

#include <tbb/parallel_for.h>

#ifdef __GLIBC__
#include <malloc.h>
#endif

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <string>

#include "codec/clips.hpp"
#include "encode_steps.hpp"
#include "mocap/error.hpp"
#include "mocap/fk.hpp"
#include "bezier.hpp"

namespace mocapz::codec {
namespace {

// The joint whose position and heading anchor the clips: the root, or when the root never
// moves (a dummy root at the origin, as many BVH exporters write) the first joint whose
// position channels change — where the body's motion is. Any choice decodes the same (the
// decoder sees only anchors); this one makes clips of such files look like everyone else's.
int body_root(const Skeleton& s, const ConstantChannels& constants) {
  const std::vector<int> offsets = s.channel_offsets();
  for (std::size_t k = 0; k < s.bones.size(); ++k)
    for (std::size_t i = 0; i < s.bones[k].dofs.size(); ++i)
      if (is_translation(s.bones[k].dofs[i]) && !constants.is_fixed(offsets[k] + static_cast<int>(i)))
        return static_cast<int>(k);
  return 0;
}

// Stage 1: constant channels, anchors (quantised) and clip vectors of one motion, written
// into `rows`.
void build_clips(const Motion& motion, const Codebook& codebook, const CodecSettings& settings,
                 EncodedMotion& encoded, float* rows) {
  const int L = codebook.clip_frames;
  encoded.constants = find_constant_channels(motion);
  const MarkerLayout layout(motion.skeleton, codebook.marker_offset_cm, &encoded.constants);
  const int markers = layout.marker_count();
  const std::vector<char> unread = layout.unread_markers();
  const int clips = clip_count(motion.frame_count, L);
  const BezierFit bezier(L);
  const ForwardKinematics fk(*motion.skeleton);
  // Each clip's frames' poses and markers in turn (clips share their end frames: asked for
  // in order), so a motion's markers are never held whole.
  FramePoses poses(fk, motion.values.data(), motion.frame_count, motion.channel_count(), false);
  std::vector<Eigen::Vector3d> world(std::size_t(L) * markers);
  const int anchor_bone = body_root(*motion.skeleton, encoded.constants);
  encoded.anchor_q.assign(3 * std::size_t(clips), 0);
  double previous_yaw = 0;
  for (int c = 0; c < clips; ++c) {
    const int first = clip_first_frame(c, L), frames = std::min(L, motion.frame_count - first);
    const Pose& start = poses.at(first).pose;  // (valid until the next frame is asked for)
    ClipAnchor a = anchor_of(start.position[anchor_bone], start.rotation[anchor_bone]);
    for (int i = 0; i < frames; ++i) layout.markers_from_pose(poses.at(first + i).pose, world.data() + std::size_t(i) * markers);
    // Unwrap the heading so consecutive anchors differ by small steps (cheap to code).
    a.yaw_deg += 360.0 * std::round((previous_yaw - a.yaw_deg) / 360.0);
    previous_yaw = a.yaw_deg;
    std::int32_t* q = encoded.anchor_q.data() + 3 * c;
    // The first anchor is coded from 0: it must stay within what the stream's integers take.
    constexpr double kFarthest = 1 << 22;  // anchor steps (419 m at the default 0.01 cm)
    if (!(std::fabs(a.x_cm) < kFarthest * settings.anchor_step_cm && std::fabs(a.z_cm) < kFarthest * settings.anchor_step_cm))
      throw FormatLimitError("its body is " + std::to_string(std::lround(std::hypot(a.x_cm, a.z_cm) / 100)) +
                             " m from the origin at frame " + std::to_string(clip_first_frame(c, L)) + ", more than the " +
                             std::to_string(std::lround(kFarthest * settings.anchor_step_cm / 100)) +
                             " m an archive codes at anchor_step_cm=" + std::to_string(settings.anchor_step_cm) +
                             " (a unit mistaken? see bvh_cm_per_unit)");
    q[0] = quantize(a.x_cm, settings.anchor_step_cm);
    q[1] = quantize(a.z_cm, settings.anchor_step_cm);
    q[2] = quantize(a.yaw_deg, settings.anchor_yaw_step_deg);
    // Closed loop: the clip is expressed against the anchor the decoder will see.
    const ClipAnchor decoded{q[0] * settings.anchor_step_cm, q[1] * settings.anchor_step_cm,
                             q[2] * settings.anchor_yaw_step_deg};
    Eigen::MatrixXd samples = clip_samples(world.data(), markers, frames, L, decoded);
    // A dummy root's markers (unread: its channels never change) sit where the body is.
    for (int k = motion.skeleton->bones[anchor_bone].parent; k >= 0; k = motion.skeleton->bones[k].parent) {
      if (unread[k]) samples.middleCols(3 * k, 3) = samples.middleCols(3 * anchor_bone, 3);
      const int x = layout.axis_marker(k), ax = layout.axis_marker(anchor_bone);
      if (x >= 0 && ax >= 0 && unread[x] && unread[x + 1]) samples.middleCols(3 * x, 6) = samples.middleCols(3 * ax, 6);
    }
    // Points relative to their clip's anchor within the same range (a joint 10^300 cm up, say,
    // would reach K-means as infinities): refused here, naming the motion, not mid-fit.
    if (!(samples.allFinite() && samples.cwiseAbs().maxCoeff() < kFarthest * settings.anchor_step_cm))
      throw FormatLimitError("a joint is more than " + std::to_string(std::lround(kFarthest * settings.anchor_step_cm / 100)) +
                             " m from its body (or not a finite number) in frames " +
                             std::to_string(clip_first_frame(c, L)) + ".." +
                             std::to_string(std::min(motion.frame_count, clip_first_frame(c, L) + L) - 1) +
                             ", more than an archive codes at anchor_step_cm=" + std::to_string(settings.anchor_step_cm));
    const Eigen::MatrixXd control = codebook.bezier ? bezier.fit(samples) : samples;
    float* row = rows + std::size_t(c) * codebook.rows_per_clip() * 3 * markers;  // one dimension() is a layout
    for (int j = 0; j < codebook.rows_per_clip(); ++j)
      for (int i = 0; i < 3 * markers; ++i) row[j * 3 * markers + i] = static_cast<float>(control(j, i));
  }
}

// Per component, the low bits of its basis entries that may be dropped. Rounding component j
// to steps h_j adds about σ_j·h_j/√12 to each coordinate of a clip vector (σ_j² its variance);
// with h_j = H/σ_j every component adds the same, p of them H·√(p/12), which
// basis_rms_fraction × tolerance bounds. h_j is 2^(shift−basis_bits+1), rounded down.
}  // namespace

std::string clip_settings_key(const CodecSettings& s) {
  std::string key;
  for (const SettingSpec& spec : setting_specs())
    if (spec.shapes_clips) key += std::string(spec.name) + '=' + setting_text(s, spec) + ' ';
  return key;
}

namespace {
// A topology's codebook before fitting: what stage 1 needs (layout, clip length, Bezier).
Codebook codebook_shell(const std::shared_ptr<const Skeleton>& skeleton, const CodecSettings& settings) {
  Codebook cb;
  cb.reference = skeleton;
  cb.topology = topology_key(*skeleton);
  cb.clip_frames = settings.clip_frames;
  cb.bezier = settings.bezier != 0;
  cb.marker_offset_cm = settings.marker_offset_cm;
  return cb;
}
}  // namespace

ClipBlock build_clip_block(const Motion& motion, const CodecSettings& settings) {
  const Codebook shell = codebook_shell(motion.skeleton, settings);
  EncodedMotion encoded;
  ClipBlock block;
  block.rows.resize(std::size_t(clip_count(motion.frame_count, settings.clip_frames)) * shell.dimension());
  build_clips(motion, shell, settings, encoded, block.rows.data());
  block.constants = std::move(encoded.constants);
  block.anchor_q = std::move(encoded.anchor_q);
  return block;
}

void release_free_memory() {
#ifdef __GLIBC__
  malloc_trim(0);
#endif
}

void ClipBlock::store(ScratchFile& scratch) {
  stored_at = scratch.append(rows.data(), rows.size() * sizeof(float));
  stored_floats = rows.size();
  std::vector<float>().swap(rows);
}

PreparedClips assemble_clips(const std::vector<NamedMotion>& motions, std::vector<ClipBlock>&& blocks,
                             const CodecSettings& settings, std::shared_ptr<ScratchFile> scratch) {
  MOCAPZ_EXPECTS(blocks.size() == motions.size(), "one block per motion");
  MOCAPZ_EXPECTS(std::all_of(blocks.begin(), blocks.end(),
                             [&](const ClipBlock& b) { return (b.stored_at != ClipBlock::kNotStored) == (scratch != nullptr); }),
                 "every block stored in the scratch file given, or none and none given");
  const auto start = std::chrono::steady_clock::now();
  PreparedClips prepared;
  EncodedDatabase& db = prepared.database;
  db.settings = settings;
  // One codebook per topology, in order of first appearance; the first motion of a topology
  // lends its skeleton.
  std::map<std::string, int> codebook_of;
  std::vector<ClipMatrix>& matrices = prepared.matrices;
  std::vector<std::size_t> rows_of;  // per codebook: rows so far
  db.motions.resize(motions.size());
  prepared.first_row.resize(motions.size());
  for (std::size_t i = 0; i < motions.size(); ++i) {
    const Motion& m = motions[i].motion;
    auto [it, fresh] = codebook_of.emplace(topology_key(*m.skeleton), static_cast<int>(db.codebooks.size()));
    if (fresh) {
      db.codebooks.push_back(codebook_shell(m.skeleton, settings));
      matrices.push_back({db.codebooks.back().dimension(), {}, {}, {}});
      rows_of.push_back(0);
    }
    EncodedMotion& e = db.motions[i];
    e.name = motions[i].name;
    e.skeleton = m.skeleton;
    e.codebook = it->second;
    e.fps = m.fps;
    e.frame_count = m.frame_count;
    e.header_lines = m.header_lines;
    e.amc_line_order = m.amc_line_order;
    e.first_frame_number = m.first_frame_number;
    e.significant_digits = m.significant_digits;
    e.cluster.assign(clip_count(m.frame_count, settings.clip_frames), 0);
    e.anchor_q = std::move(blocks[i].anchor_q);
    e.constants = std::move(blocks[i].constants);
    ClipMatrix& matrix = matrices[e.codebook];
    if (!scratch && blocks[i].rows.size() != e.cluster.size() * std::size_t(matrix.dimension))
      contract_violated(__func__, "each block made from its motion");
    prepared.first_row[i] = rows_of[e.codebook];
    matrix.first_row.push_back(rows_of[e.codebook]);
    rows_of[e.codebook] += e.cluster.size();
  }
  if (scratch) {  // the rows stay where they are: each topology's, motion after motion
    std::vector<std::vector<std::uint64_t>> offsets(matrices.size());
    for (std::size_t i = 0; i < motions.size(); ++i) offsets[db.motions[i].codebook].push_back(blocks[i].stored_at);
    for (std::size_t t = 0; t < matrices.size(); ++t) {
      std::vector<std::size_t> first = matrices[t].first_row;
      first.push_back(rows_of[t]);
      matrices[t].stored = ClipRows(scratch, std::move(first), std::move(offsets[t]), matrices[t].dimension);
    }
    prepared.scratch = std::move(scratch);
    prepared.seconds = seconds_since(start);
    return prepared;
  }
  // Reserve (touches no memory), then copy each block in and free it.
  for (std::size_t t = 0; t < matrices.size(); ++t) matrices[t].rows.reserve(rows_of[t] * matrices[t].dimension);
  // The blocks came from the heap (glibc raises its mmap threshold as big blocks are freed)
  // and nothing reuses their space: it is handed back every 32 MB copied, or the blocks
  // would stay in the peak beside the matrix.
  std::size_t copied = 0;
  for (std::size_t i = 0; i < motions.size(); ++i) {
    std::vector<float>& rows = matrices[db.motions[i].codebook].rows;
    rows.insert(rows.end(), blocks[i].rows.begin(), blocks[i].rows.end());
    copied += blocks[i].rows.size() * sizeof(float);
    std::vector<float>().swap(blocks[i].rows);
    if (copied >= (32u << 20) || i + 1 == motions.size()) {
      release_free_memory();
      copied = 0;
    }
  }
  prepared.seconds = seconds_since(start);
  return prepared;
}

PreparedClips prepare_clips(const std::vector<NamedMotion>& motions, const CodecSettings& settings) {
  const auto start = std::chrono::steady_clock::now();
  std::vector<ClipBlock> blocks(motions.size());
  std::vector<std::string> too_far(motions.size());  // per motion, so the first in input order is reported
  tbb::parallel_for(std::size_t(0), motions.size(), [&](std::size_t i) {
    try {
      blocks[i] = build_clip_block(motions[i].motion, settings);
    } catch (const FormatLimitError& e) {
      too_far[i] = motions[i].name + ": " + e.what();
    }
  });
  for (const std::string& why : too_far)
    if (!why.empty()) throw FormatLimitError(why);
  PreparedClips prepared = assemble_clips(motions, std::move(blocks), settings);
  prepared.seconds = seconds_since(start);
  return prepared;
}

}  // namespace mocapz::codec
