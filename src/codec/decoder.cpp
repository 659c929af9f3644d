// The decoder of format 3 (docs/FORMAT.md): runs of kDecodeRunFrames frames, each decoded on its
// own from the clips that cover it — their vectors, marker samples, every frame's bone solve
// (SolveRules::Portable, kLanes frames at once: MarkerLayout::channels_from_lane_markers) and
// Euler continuity within the run — then turned onto the run's stored
// branch. Nothing here depends on libm, the thread count or how a loop is vectorised, so the
// numbers are the same bits on every machine; a frame window decodes only its runs.
#include "codec/decoder.hpp"

#include <tbb/blocked_range.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <bit>
#include <cmath>

#include "codec/basis_product.hpp"
#include "codec/clips.hpp"
#include "codec/streams.hpp"
#include "mocap/error.hpp"
#include "mocap/side_threads.hpp"
#include "bezier.hpp"
#include "decode_shape.hpp"
#include "fixups.hpp"

namespace mocapz::codec {

ClipAnchor clip_anchor(const CodecSettings& settings, const EncodedMotion& motion, int clip) {
  const std::int32_t* a = motion.anchor_q.data() + 3 * clip;
  return {a[0] * settings.anchor_step_cm, a[1] * settings.anchor_step_cm, a[2] * settings.anchor_yaw_step_deg};
}

DecodeShape decode_shape(const Codebook& codebook, const EncodedMotion& motion, SolveRules rules) {
  if (motion.constants.any() && motion.constants.fixed.size() != std::size_t(motion.skeleton->channel_count()))
    throw CorruptStreamError("decode: constant channels do not match the skeleton");
  DecodeShape s{MarkerLayout(motion.skeleton, codebook.marker_offset_cm, &motion.constants, rules), 0, 0, 0, 0, {}, {}, false, -1};
  s.markers = s.layout.marker_count();
  s.frames = motion.frame_count;
  s.clips = motion.clip_count();
  s.channels = motion.skeleton->channel_count();
  if (s.clips != clip_count(s.frames, codebook.clip_frames) || motion.anchor_q.size() != 3u * s.clips)
    throw CorruptStreamError("decode: clip records do not match the frame count");
  s.first_coefficient.assign(s.clips + 1, 0);
  for (int c = 0; c < s.clips; ++c) {
    const int cluster = motion.cluster[c];
    if (cluster < 0 || cluster >= static_cast<int>(codebook.clusters.size()))
      throw CorruptStreamError("decode: cluster id out of range");
    const ClusterModel& cl = codebook.clusters[cluster];
    s.first_coefficient[c + 1] = s.first_coefficient[c] + cl.components;
    const std::size_t D = std::size_t(codebook.rows_per_clip()) * 3 * s.markers;
    const bool loaded = rules == SolveRules::Portable
                            ? cl.mean_q.size() == D && std::size_t(cl.panels.dimension()) == D && cl.panels.components() == cl.components
                            : cl.mean.size() == D && cl.basis.size() == D * cl.components;
    if (!loaded) throw CorruptStreamError("decode: the clip's cluster has no mean and basis of the codebook's dimension");
  }
  if (s.first_coefficient[s.clips] > motion.coefficients.size())
    throw CorruptStreamError("decode: fewer coefficients than the clips need");
  s.mean_only.assign(s.clips, 0);
  for (int c = 0; c < s.clips; ++c)
    s.mean_only[c] = std::all_of(motion.coefficients.begin() + s.first_coefficient[c],
                                 motion.coefficients.begin() + s.first_coefficient[c + 1], [](std::int32_t q) { return q == 0; });
  s.later_clip_at_mean_joins = motion.stream_version >= 5;
  s.rigid_bone = motion.stream_version >= 5 && rules == SolveRules::Portable ? s.layout.rigid_bone() : -1;
  const std::size_t branches = std::size_t((s.frames + kDecodeRunFrames - 1) / kDecodeRunFrames) * s.layout.bone_count();
  if (rules == SolveRules::Portable && !motion.run_branches.empty() && motion.run_branches.size() != branches)
    throw CorruptStreamError("decode: run branches do not match the frame count");
  return s;
}

namespace {

constexpr int kClipBatch = 4;  // clips of one cluster per pass over the basis (BasisPanels::multiply)

// The clips frame f's markers come from: `clip` alone at its frame t, or (covering 2, a shared
// boundary frame) the clip before at its last frame too, the two averaged. Format 5: a shared
// frame of two mean-only clips is the later clip's alone.
struct FrameCover {
  int clip, t, covering;
};
FrameCover frame_cover(const DecodeShape& shape, int f, int clip_frames) {
  const int step = clip_frames - 1;
  const bool shared = f > 0 && f % step == 0 && f / step < shape.clips;
  const int clip = std::min(f / step, shape.clips - 1);
  const bool later_only = shared && shape.later_clip_at_mean_joins && shape.mean_only[clip] && shape.mean_only[clip - 1];
  return {clip, f - clip * step, shared && !later_only ? 2 : 1};
}

// Frame t of a clip vector x (mean + basis · coefficients): its markers (3 × markers values,
// `stride`), through the Bernstein matrix, or frame t itself without Bezier.
[[gnu::always_inline]] inline void sample_clip_frame(const Codebook& codebook, const Eigen::MatrixXd& bernstein,
                                                    const double* x, int t, int stride, double* sample) {
  if (!codebook.bezier) {
    std::copy_n(x + t * stride, stride, sample);
    return;
  }
  const double b0 = bernstein(t, 0), b1 = bernstein(t, 1), b2 = bernstein(t, 2), b3 = bernstein(t, 3);
  for (int e = 0; e < stride; ++e)
    sample[e] = ((b0 * x[e] + b1 * x[stride + e]) + b2 * x[2 * stride + e]) + b3 * x[3 * stride + e];
}

// Format 5: the mean clips of the clusters that the mean-only clips of [first_clip, last_clip]
// use, solved once in anchor coordinates (the clip as stored). A frame that such a clip
// covers alone is this clip moved by the clip's anchor; the solve of every bone below the
// rigid bone is relative to its parent, so it is the same but for the rigid bone's channels
// (docs/FORMAT.md).
struct MeanClipSolves {
  std::vector<int> slot;                        // per cluster: its block below, or −1
  std::vector<double> channels;                 // per block: clip_frames rows of channels
  std::vector<Eigen::Matrix3d> rigid_rotation;  // per block × frame: the rigid bone's realised world rotation
  std::vector<Eigen::Vector3d> rigid_marker;    // per block × frame: the marker of its translation
  // Where the rigid bone's parent is (its ancestors' channels are constant): identity and the
  // origin for the root.
  Eigen::Matrix3d parent_rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d parent_point = Eigen::Vector3d::Zero();
};

// The realised world rotation and point of `bone` in `frame`, bone by bone from the root by
// the solver's own steps (BVH: a point moved by translation channels, else the offset).
void realised_bone(const DecodeShape& shape, int bone, const double* frame, Eigen::Matrix3d& rotation,
                   Eigen::Vector3d& point) {
  const Skeleton& s = shape.layout.skeleton();
  const ChannelSolver& solver = shape.layout.solver();
  std::vector<int> chain;
  for (int k = bone; k >= 0; k = s.bones[k].parent) chain.insert(chain.begin(), k);
  const std::vector<std::uint8_t> all(s.channel_count(), 1);  // keep every value of the frame
  std::vector<double> values(frame, frame + s.channel_count());
  rotation = Eigen::Matrix3d::Identity();
  point = Eigen::Vector3d::Zero();
  for (const int k : chain) {
    point = k == 0 || has_translation(s.bones[k])
                ? solver.solve_translation(k, rotation, point, Eigen::Vector3d::Zero(), values.data(), all.data())
                : Eigen::Vector3d(point + rotation * solver.bone(k).vector_cm);
    rotation = solver.realised_rotation(k, rotation, frame);
  }
}

MeanClipSolves solve_mean_clips(const Codebook& codebook, const EncodedMotion& motion, const DecodeShape& shape,
                                const Eigen::MatrixXd& bernstein, int first_clip, int last_clip) {
  MeanClipSolves m;
  if (!shape.reuses_mean_clips()) return m;
  m.slot.assign(codebook.clusters.size(), -1);
  std::vector<int> clusters;
  for (int c = first_clip; c <= last_clip; ++c)
    if (shape.mean_only[c] && m.slot[motion.cluster[c]] < 0) {
      m.slot[motion.cluster[c]] = static_cast<int>(clusters.size());
      clusters.push_back(motion.cluster[c]);
    }
  const int L = codebook.clip_frames, stride = 3 * shape.markers, channels = shape.channels;
  m.channels.assign(clusters.size() * L * channels, 0.0);
  m.rigid_rotation.resize(clusters.size() * L);
  m.rigid_marker.resize(clusters.size() * L);
  const int rigid = shape.rigid_bone, marker = shape.layout.translation_marker(rigid);
  std::vector<double> vector(std::size_t(codebook.rows_per_clip()) * stride), sample(stride);
  std::vector<MarkerLayout::LaneVector> lanes(shape.markers);
  MarkerLayout::LaneScratch scratch;
  for (std::size_t i = 0; i < clusters.size(); ++i) {
    const ClusterModel& cl = codebook.clusters[clusters[i]];
    for (std::size_t e = 0; e < vector.size(); ++e) vector[e] = double(cl.mean_q[e]) * codebook.mean_step_cm;
    double* block = m.channels.data() + i * L * channels;
    for (int t0 = 0; t0 < L; t0 += kLanes) {
      double* rows[kLanes];
      for (int l = 0; l < kLanes; ++l) {
        const int t = std::min(t0 + l, L - 1);  // lanes past the end repeat the last frame
        sample_clip_frame(codebook, bernstein, vector.data(), t, stride, sample.data());
        for (int k = 0; k < shape.markers; ++k) {
          lanes[k].x.set(l, sample[3 * k]);
          lanes[k].y.set(l, sample[3 * k + 1]);
          lanes[k].z.set(l, sample[3 * k + 2]);
        }
        m.rigid_marker[i * L + t] = Eigen::Vector3d(sample[3 * marker], sample[3 * marker + 1], sample[3 * marker + 2]);
        rows[l] = block + std::size_t(t) * channels;
      }
      shape.layout.channels_from_lane_markers(lanes.data(), rows, scratch);
    }
    if (i == 0 && rigid > 0) {
      const int parent = shape.layout.skeleton().bones[rigid].parent;
      realised_bone(shape, parent, block, m.parent_rotation, m.parent_point);
    }
    for (int t = 0; t < L; ++t)
      m.rigid_rotation[i * L + t] =
          shape.layout.solver().realised_rotation(rigid, m.parent_rotation, block + std::size_t(t) * channels);
  }
  return m;
}

// Scratch space of one task, reused from run to run: no allocation per frame or clip.
// Grows `v` to at least n elements (a thread's scratch: shrinking and growing it again would
// zero the difference each time).
template <typename T>
void at_least(std::vector<T>& v, std::size_t n) {
  if (v.size() < n) v.resize(n);
}

// A thread's (decode_runs): kept from motion to motion, so its buffers are grown, never
// allocated, zeroed and given back again (fresh scratch per range of runs: every motion of
// the shared data decoded in process 93.7 → 89.7 ms, best of 5).
struct RunScratch {
  std::vector<std::int64_t> sums;       // per covering clip: Σ basis_q · coefficient_q, exact
  std::vector<std::int32_t> packed;     // BasisPanels::multiply's
  std::vector<double> vector, sample;   // one clip's vector (mean + scale · sums); one frame's sample
  std::vector<Eigen::Vector3d> sum;     // per frame of the run × marker
  std::vector<char> reused;             // per frame of the run: from MeanClipSolves
  std::vector<int> solved;              // the run's other frames
  std::vector<MarkerLayout::LaneVector> lane_markers;  // kLanes frames' markers, a frame per lane
  MarkerLayout::LaneScratch solve;
  std::vector<double> spare;            // the channels of lanes past the run's end
};

// The marker sums of the run's frames [begin, end) from the clips that cover them, but for the
// frames flagged in s.reused. Compiled for each SIMD target below: the same C++ operations in
// the same order, so the same bits on each (nothing here may reorder or fuse them: no
// -ffast-math, -ffp-contract=off), only wider.
[[gnu::always_inline]] inline void run_markers_body(const CodecSettings& settings, const Codebook& codebook,
                                                   const EncodedMotion& motion, const DecodeShape& shape,
                                                   const Eigen::MatrixXd& bernstein, int begin, int end, RunScratch& s) {
  const int L = codebook.clip_frames, rows = codebook.rows_per_clip(), markers = shape.markers;
  const int D = rows * 3 * markers;
  const int first_clip = begin > 0 ? (begin - 1) / (L - 1) : 0, last_clip = std::min(shape.clips - 1, (end - 1) / (L - 1));
  const int n = last_clip - first_clip + 1;
  at_least(s.sums, std::size_t(n) * D);
  for (int i = 0; i < n;) {  // batches of consecutive clips of one cluster; a mean-only clip has none
    if (shape.mean_only[first_clip + i]) {
      ++i;
      continue;
    }
    const ClusterModel& cl = codebook.clusters[motion.cluster[first_clip + i]];
    const std::int32_t* q[kClipBatch];
    std::int64_t* out[kClipBatch];
    int count = 0;
    while (count < kClipBatch && i + count < n && !shape.mean_only[first_clip + i + count] &&
           motion.cluster[first_clip + i + count] == motion.cluster[first_clip + i]) {
      q[count] = motion.coefficients.data() + shape.first_coefficient[first_clip + i + count];
      out[count] = s.sums.data() + std::size_t(i + count) * D;
      ++count;
    }
    cl.panels.multiply(q, count, out, s.packed);
    i += count;
  }
  at_least(s.sum, std::size_t(end - begin) * markers);  // zeroed below for the frames solved
  for (int f = begin; f < end; ++f)
    if (!s.reused[f - begin]) std::fill_n(s.sum.data() + std::size_t(f - begin) * markers, markers, Eigen::Vector3d::Zero());
  const double scale = std::ldexp(1.0, -(codebook.basis_bits - 1)) * codebook.coefficient_step_cm;
  for (int i = 0; i < n; ++i) {
    const int c = first_clip + i, first = clip_first_frame(c, L), stride = 3 * markers;
    const int t_begin = std::max(0, begin - first), t_end = std::min(L, end - first);
    bool wanted = false;
    for (int t = t_begin; t < t_end; ++t) wanted = wanted || !s.reused[first + t - begin];
    if (!wanted) continue;
    // The vector holds control point after control point (or frame after frame without
    // Bezier), each marker after marker (x, y, z): element e is mean + scale · sum.
    const ClusterModel& cl = codebook.clusters[motion.cluster[c]];
    const std::int64_t* sum = s.sums.data() + std::size_t(i) * D;
    at_least(s.vector, D);
    if (shape.mean_only[c]) {  // its sums are 0: the same sum as for any other clip, without them
      const double zero = 0.0 * scale;
      for (int e = 0; e < D; ++e) s.vector[e] = double(cl.mean_q[e]) * codebook.mean_step_cm + zero;
    } else {
      for (int e = 0; e < D; ++e) s.vector[e] = double(cl.mean_q[e]) * codebook.mean_step_cm + double(sum[e]) * scale;
    }
    const ClipAnchor anchor = clip_anchor(settings, motion, c);
    const Eigen::Matrix3d turn = axis_rotation(1, anchor.yaw_deg, AngleMath::Portable);  // from_anchor
    const Eigen::Vector3d origin(anchor.x_cm, 0, anchor.z_cm);
    at_least(s.sample, stride);
    for (int t = t_begin; t < t_end; ++t) {
      // Not needed: a reused frame, or a join that is the later clip's alone.
      if (s.reused[first + t - begin]) continue;
      if (t == L - 1) {
        const FrameCover join = frame_cover(shape, first + t, L);
        if (join.clip != c && join.covering == 1) continue;
      }
      sample_clip_frame(codebook, bernstein, s.vector.data(), t, stride, s.sample.data());
      Eigen::Vector3d* out = s.sum.data() + std::size_t(first + t - begin) * markers;
      for (int m = 0; m < markers; ++m) {
        const Eigen::Vector3d p(s.sample[3 * m], s.sample[3 * m + 1], s.sample[3 * m + 2]);
        out[m] += turn * p + origin;
      }
    }
  }
}

#if defined(__x86_64__) || defined(__i386__)
[[gnu::target("avx2")]] void run_markers_avx2(const CodecSettings& settings, const Codebook& codebook,
                                              const EncodedMotion& motion, const DecodeShape& shape,
                                              const Eigen::MatrixXd& bernstein, int begin, int end, RunScratch& s) {
  run_markers_body(settings, codebook, motion, shape, bernstein, begin, end, s);
}
[[gnu::target("avx2,avx512f,avx512vl,avx512dq,avx512bw")]] void run_markers_avx512(
    const CodecSettings& settings, const Codebook& codebook, const EncodedMotion& motion, const DecodeShape& shape,
    const Eigen::MatrixXd& bernstein, int begin, int end, RunScratch& s) {
  run_markers_body(settings, codebook, motion, shape, bernstein, begin, end, s);
}
#endif

void run_markers(const CodecSettings& settings, const Codebook& codebook, const EncodedMotion& motion,
                 const DecodeShape& shape, const Eigen::MatrixXd& bernstein, int begin, int end, RunScratch& s) {
#if defined(__x86_64__) || defined(__i386__)
  const SimdTarget target = active_simd_target();
  if (target == SimdTarget::Avx512) return run_markers_avx512(settings, codebook, motion, shape, bernstein, begin, end, s);
  if (target == SimdTarget::Avx2) return run_markers_avx2(settings, codebook, motion, shape, bernstein, begin, end, s);
#endif
  run_markers_body(settings, codebook, motion, shape, bernstein, begin, end, s);
}

// The reused frames of a run (RunScratch::reused) from `mean`, their cluster's solved mean clip
// at the frame's t, with the rigid bone's channels solved again for the clip's anchor:
// translation onto its moved marker, rotation the mean clip's turned by the anchor's yaw.
void reuse_mean_clips(const CodecSettings& settings, const Codebook& codebook, const EncodedMotion& motion,
                      const DecodeShape& shape, const MeanClipSolves& mean, int begin, int end, const RunScratch& s,
                      double* out) {
  const ChannelSolver& solver = shape.layout.solver();
  const int L = codebook.clip_frames, rigid = shape.rigid_bone;
  Eigen::Matrix3d turn = Eigen::Matrix3d::Identity();
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  int turned_clip = -1;
  for (int f = begin; f < end; ++f) {
    if (!s.reused[f - begin]) continue;
    const FrameCover cover = frame_cover(shape, f, L);
    if (cover.clip != turned_clip) {
      const ClipAnchor anchor = clip_anchor(settings, motion, cover.clip);
      turn = axis_rotation(1, anchor.yaw_deg, AngleMath::Portable);
      origin = Eigen::Vector3d(anchor.x_cm, 0, anchor.z_cm);
      turned_clip = cover.clip;
    }
    const int block = mean.slot[motion.cluster[cover.clip]] * L + cover.t;
    double* row = out + std::size_t(f - begin) * shape.channels;
    std::copy_n(mean.channels.data() + std::size_t(block) * shape.channels, shape.channels, row);
    solver.solve_translation(rigid, mean.parent_rotation, mean.parent_point, turn * mean.rigid_marker[block] + origin, row);
    solver.solve_bone_rotation(rigid, mean.parent_rotation, turn * mean.rigid_rotation[block], row);
  }
}

int allowed_threads() {
  const std::size_t allowed = tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism);
  return static_cast<int>(std::min<std::size_t>(allowed, 1 << 16));
}

bool inside_tbb_work() { return tbb::this_task_arena::current_thread_index() != tbb::task_arena::not_initialized; }

// Run `run`'s channels into `out` ((end − begin) frames × channels), before fix-ups.
void decode_run(const CodecSettings& settings, const Codebook& codebook, const EncodedMotion& motion,
                const DecodeShape& shape, const Eigen::MatrixXd& bernstein, const MeanClipSolves& mean, int run, double* out,
                RunScratch& s) {
  const int L = codebook.clip_frames, markers = shape.markers, channels = shape.channels;
  const int begin = run * kDecodeRunFrames, end = std::min(shape.frames, begin + kDecodeRunFrames);
  s.reused.assign(end - begin, 0);
  s.solved.clear();
  for (int f = begin; f < end; ++f) {
    const FrameCover cover = frame_cover(shape, f, L);
    s.reused[f - begin] = shape.reuses_mean_clips() && cover.covering == 1 && shape.mean_only[cover.clip];
    if (!s.reused[f - begin]) s.solved.push_back(f);
  }
  run_markers(settings, codebook, motion, shape, bernstein, begin, end, s);
  reuse_mean_clips(settings, codebook, motion, shape, mean, begin, end, s, out);
  const ChannelSolver& solver = shape.layout.solver();
  const std::uint8_t* fixed = motion.constants.any() ? motion.constants.fixed.data() : nullptr;
  at_least(s.lane_markers, markers);
  s.spare.assign(channels, 0.0);
  const int solved = static_cast<int>(s.solved.size());
  for (int i0 = 0; i0 < solved; i0 += kLanes) {  // frames are solved on their own: kLanes at once
    double* rows[kLanes];
    for (int l = 0; l < kLanes; ++l) {
      const int f = s.solved[std::min(i0 + l, solved - 1)];  // lanes past the end repeat the last frame
      const double weight = 1.0 / frame_cover(shape, f, L).covering;
      const Eigen::Vector3d* sum = s.sum.data() + std::size_t(f - begin) * markers;
      for (int m = 0; m < markers; ++m) {
        s.lane_markers[m].x.set(l, sum[m].x() * weight);
        s.lane_markers[m].y.set(l, sum[m].y() * weight);
        s.lane_markers[m].z.set(l, sum[m].z() * weight);
      }
      rows[l] = i0 + l < solved ? out + std::size_t(f - begin) * channels : s.spare.data();
    }
    shape.layout.channels_from_lane_markers(s.lane_markers.data(), rows, s.solve);
  }
  solver.make_continuous(out, end - begin, fixed);  // each frame continuous with the one before
  if (!motion.run_branches.empty())
    solver.apply_branches(motion.run_branches.data() + std::size_t(run) * solver.bone_count(), out, end - begin);
}

// Runs [first_run, end_run) into `values` (from frame first_run · kDecodeRunFrames on).
void decode_runs(const CodecSettings& settings, const Codebook& codebook, const EncodedMotion& motion,
                 const DecodeShape& shape, int first_run, int end_run, double* values) {
  // The Bernstein matrix alone: BezierFit's pseudo-inverse (an Eigen product, whose first
  // use queries the cache sizes by cpuid, ≈ 6 µs each in the VMs measured) is the encoder's.
  const Eigen::MatrixXd bernstein = bernstein_matrix(codebook.clip_frames);
  const int L = codebook.clip_frames;
  const int first_frame = first_run * kDecodeRunFrames, last_frame = std::min(shape.frames, end_run * kDecodeRunFrames) - 1;
  const MeanClipSolves mean = solve_mean_clips(codebook, motion, shape, bernstein, frame_cover(shape, first_frame, L).clip,
                                               frame_cover(shape, last_frame, L).clip);
  auto runs = [&](const tbb::blocked_range<int>& r) {
    thread_local RunScratch scratch;  // (decode_run waits on no task: never in use twice on a thread)
    for (int run = r.begin(); run < r.end(); ++run)
      decode_run(settings, codebook, motion, shape, bernstein, mean, run,
                 values + std::size_t(run - first_run) * kDecodeRunFrames * shape.channels, scratch);
  };
  // The runs are the same however they are shared out, so are the numbers. One thread
  // allowed (`--threads 1`): all on this one. Within TBB's work (verify, the encoder: motions
  // decode side by side already) a long motion's runs are TBB tasks, a short one's run here.
  // Outside it (a one-motion `extract`, the Python module) TBB has not started, and its first
  // loop costs more than 16 runs take: the runs are cut into a part per CPU, at least
  // kPartRuns each, the parts run on side threads (docs/PIPELINE.md "The extract command on
  // two cores").
  constexpr int kSerialRuns = 16, kPartRuns = 2;
  const int count = end_run - first_run;
  if (count > kSerialRuns && inside_tbb_work() && allowed_threads() > 1)
    return tbb::parallel_for(tbb::blocked_range<int>(first_run, end_run), runs);
  const int parts = parts_outside_tbb(count, kPartRuns);  // 1: all on this thread
  const auto bound = [&](int p) { return first_run + static_cast<int>(static_cast<long long>(count) * p / parts); };
  run_beside(parts, [&](int p) { runs(tbb::blocked_range<int>(bound(p), bound(p + 1))); });
}

SolveRules rules_of(const EncodedMotion& motion) {
  return motion.stream_version >= 3 ? SolveRules::Portable : SolveRules::Tracked;
}

}  // namespace

namespace {
// An exponent of all ones carries into the top bit when 1 is added to it: counted with 64-bit
// adds and shifts, so the loop vectorises (a branch per value was 2 % of `verify`), and twice
// as wide with AVX2 (60,000 values: 17.6 → 8.5 µs). An integer count: the same on each target.
[[gnu::always_inline]] inline std::size_t count_non_finite_in(const double* values, std::size_t n) {
  constexpr std::uint64_t kExponent = 0x7ffULL << 52, kExponentOne = 1ULL << 52;
  std::uint64_t count = 0;
  for (std::size_t i = 0; i < n; ++i) count += ((std::bit_cast<std::uint64_t>(values[i]) & kExponent) + kExponentOne) >> 63;
  return static_cast<std::size_t>(count);
}
#if defined(__x86_64__)
[[gnu::target("avx2")]] std::size_t count_non_finite_avx2(const double* values, std::size_t n) {
  return count_non_finite_in(values, n);
}
#endif
}  // namespace

int parts_outside_tbb(long long units, long long per_part) {
  if (allowed_threads() <= 1 || inside_tbb_work()) return 1;
  return side_parts(units, per_part, allowed_threads());
}

std::size_t count_non_finite(const std::vector<double>& values) {
#if defined(__x86_64__)
  if (has_avx2(active_simd_target())) return count_non_finite_avx2(values.data(), values.size());
#endif
  return count_non_finite_in(values.data(), values.size());
}

std::vector<double> decode_channels(const CodecSettings& settings, const Codebook& codebook,
                                    const EncodedMotion& motion) {
  return decode_channels(settings, codebook, motion, {0, motion.frame_count});
}

std::vector<double> decode_channels(const CodecSettings& settings, const Codebook& codebook, const EncodedMotion& motion,
                                    FrameWindow window) {
  MOCAPZ_EXPECTS(window.first >= 0 && window.count >= 0 && window.first + window.count <= motion.frame_count,
                 "a window within the motion");
  const DecodeShape shape = decode_shape(codebook, motion, rules_of(motion));
  const std::size_t channels = shape.channels;
  if (window.count == 0) return {};
  if (shape.layout.rules() == SolveRules::Tracked) {  // formats 1–2: the whole motion, then the window
    std::vector<double> all = decode_tracked_channels(settings, codebook, motion, shape);
    if (window.first == 0 && window.count == motion.frame_count) return all;
    return std::vector<double>(all.begin() + window.first * channels, all.begin() + (window.first + window.count) * channels);
  }
  const int first_run = window.first / kDecodeRunFrames;
  const int end_run = (window.first + window.count - 1) / kDecodeRunFrames + 1;
  const int decoded_first = first_run * kDecodeRunFrames;
  const int decoded_end = std::min(motion.frame_count, end_run * kDecodeRunFrames);
  std::vector<double> values(std::size_t(decoded_end - decoded_first) * channels, 0.0);
  decode_runs(settings, codebook, motion, shape, first_run, end_run, values.data());
  if (decoded_first == window.first && decoded_end == window.first + window.count) return values;
  const std::size_t skip = std::size_t(window.first - decoded_first) * channels;
  return std::vector<double>(values.begin() + skip, values.begin() + skip + std::size_t(window.count) * channels);
}

std::vector<double> decode_channels_choosing_branches(const CodecSettings& settings, const Codebook& codebook,
                                                      EncodedMotion& motion, const Motion& original) {
  MOCAPZ_EXPECTS(motion.stream_version >= 3, "a motion of stream version 3 or later");
  motion.run_branches.clear();
  std::vector<double> values = decode_channels(settings, codebook, motion);
  const ChannelSolver solver(*motion.skeleton, AngleMath::Portable);
  const int bones = solver.bone_count(), channels = original.channel_count();
  const int runs = (motion.frame_count + kDecodeRunFrames - 1) / kDecodeRunFrames;
  const std::uint8_t* fixed = motion.constants.any() ? motion.constants.fixed.data() : nullptr;
  motion.run_branches.assign(std::size_t(runs) * bones, EulerContinuation{});
  for (int run = 0; run < runs; ++run) {
    const int begin = run * kDecodeRunFrames, end = std::min(motion.frame_count, begin + kDecodeRunFrames);
    EulerContinuation* branch = motion.run_branches.data() + std::size_t(run) * bones;
    double* first = values.data() + std::size_t(begin) * channels;
    // The first run starts nearest the original, every other one continues the run before.
    solver.nearest_branches(run == 0 ? original.frame(0) : first - channels, first, fixed, branch);
    for (int k = 0; k < bones; ++k)
      for (double& t : branch[k].turns)
        if (!(std::abs(t) <= kMaxRunTurns)) t = 0;  // an angle of millions of degrees: left where decoded
    solver.apply_branches(branch, first, end - begin);
  }
  return values;
}

Motion decode_motion(const CodecSettings& settings, const Codebook& codebook, const EncodedMotion& motion) {
  return decode_motion(settings, codebook, motion, {0, motion.frame_count});
}

namespace {

// The window's channels as a Motion, before its fix-ups.
Motion decoded_channels(const CodecSettings& settings, const Codebook& codebook, const EncodedMotion& motion,
                        FrameWindow window) {
  Motion out;
  out.skeleton = motion.skeleton;
  out.fps = motion.fps;
  out.frame_count = window.count;
  out.header_lines = motion.header_lines;
  out.amc_line_order = motion.amc_line_order;
  out.first_frame_number = motion.first_frame_number + window.first;
  out.significant_digits = motion.significant_digits;
  out.values = decode_channels(settings, codebook, motion, window);
  return out;
}

}  // namespace

Motion decode_motion(const CodecSettings& settings, const Codebook& codebook, const EncodedMotion& motion,
                     FrameWindow window) {
  Motion out = decoded_channels(settings, codebook, motion, window);
  const std::vector<double> steps = fixup_steps(*motion.skeleton, settings, motion.fixup_refinement);
  if (!motion.coded_fixup_offset.empty()) {
    apply_coded_fixups(codebook, motion, steps, out.values.data(), window.first, window.count);
  } else {
    std::vector<FixUp> unpacked;
    apply_fixups(fixups_of(motion, unpacked), steps, out.channel_count(), out.values.data(),
                 motion.skeleton->channel_offsets(), window.first, window.count);
  }
  return out;
}

std::vector<double> coded_fixup_terms(const CodecSettings& settings, const Codebook& codebook, const EncodedMotion& motion,
                                      FrameWindow window) {
  MOCAPZ_EXPECTS(!motion.coded_fixup_offset.empty(), "a motion read with coded fix-ups");
  std::vector<double> terms(std::size_t(window.count) * motion.skeleton->channel_count(), -0.0);
  apply_coded_fixups(codebook, motion, fixup_steps(*motion.skeleton, settings, motion.fixup_refinement), terms.data(),
                     window.first, window.count);
  return terms;
}

Motion decode_motion(const CodecSettings& settings, const Codebook& codebook, const EncodedMotion& motion,
                     FrameWindow window, const std::vector<double>& fixup_terms) {
  Motion out = decoded_channels(settings, codebook, motion, window);
  MOCAPZ_EXPECTS(fixup_terms.size() == out.values.size(), "a term for every value of the window");
  for (std::size_t i = 0; i < out.values.size(); ++i) out.values[i] = out.values[i] + fixup_terms[i];
  return out;
}

}  // namespace mocapz::codec
