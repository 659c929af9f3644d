#include "codec/decoder.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <stdexcept>

#include "codec/clips.hpp"
#include "mocap/error.hpp"
#include "bezier.hpp"
#include "fixups.hpp"

namespace mocapz::codec {

ClipAnchor clip_anchor(const CodecSettings& settings, const EncodedMotion& motion, int clip) {
  const std::int32_t* a = motion.anchor_q.data() + 3 * clip;
  return {a[0] * settings.anchor_step_cm, a[1] * settings.anchor_step_cm, a[2] * settings.anchor_yaw_step_deg};
}

namespace {

// Scratch space of add_clip_markers, reused from clip to clip.
struct ClipScratch {
  Eigen::VectorXf coefficients, xf;
  Eigen::VectorXd x;
  Eigen::MatrixXd samples;
};

// Adds clip c's decoded marker samples (relative to its anchor) to the frames it covers.
void add_clip_markers(const CodecSettings& settings, const Codebook& codebook, const EncodedMotion& motion,
                      const BezierFit& bezier, int c, std::size_t first_coefficient, int markers, Eigen::Vector3d* sum,
                      ClipScratch& s) {
  const int L = codebook.clip_frames;
  const int D = codebook.rows_per_clip() * 3 * markers;  // codebook.dimension() builds a layout
  const ClusterModel& cl = codebook.clusters[motion.cluster[c]];
  // x = mean + basis · coefficients, one vectorised matrix-vector product in float (the
  // encoder runs this same code, so its fix-ups see exactly these numbers).
  const Eigen::Map<const Eigen::MatrixXf> basis(cl.basis.data(), D, cl.components);
  s.coefficients.resize(cl.components);
  for (int j = 0; j < cl.components; ++j)
    s.coefficients[j] = static_cast<float>(motion.coefficients[first_coefficient + j] * codebook.coefficient_step_cm);
  s.xf = Eigen::Map<const Eigen::VectorXf>(cl.mean.data(), D);
  s.xf.noalias() += basis * s.coefficients;
  s.x = s.xf.cast<double>();
  // x holds control point after control point, each marker after marker (x, y, z).
  const Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> control(
      s.x.data(), codebook.rows_per_clip(), 3 * markers);
  if (codebook.bezier)
    s.samples.noalias() = bezier.basis() * control;
  else
    s.samples = control;
  const ClipAnchor anchor = clip_anchor(settings, motion, c);
  const Eigen::Matrix3d turn = yaw_rotation(anchor.yaw_deg);  // from_anchor, once per clip
  const Eigen::Vector3d origin(anchor.x_cm, 0, anchor.z_cm);
  const int first = clip_first_frame(c, L);
  for (int i = 0; i < L && first + i < motion.frame_count; ++i) {
    Eigen::Vector3d* out = sum + std::size_t(first + i) * markers;
    for (int m = 0; m < markers; ++m) out[m] += turn * s.samples.block<1, 3>(i, 3 * m).transpose() + origin;
  }
}

}  // namespace

std::vector<double> decode_channels(const CodecSettings& settings, const Codebook& codebook,
                                    const EncodedMotion& motion) {
  const int L = codebook.clip_frames;
  if (motion.constants.any() && motion.constants.fixed.size() != std::size_t(motion.skeleton->channel_count()))
    throw CorruptStreamError("decode: constant channels do not match the skeleton");
  const MarkerLayout layout(motion.skeleton, codebook.marker_offset_cm, &motion.constants);
  const int markers = layout.marker_count();
  const int frames = motion.frame_count;
  const int clips = motion.clip_count();
  if (clips != clip_count(frames, L) || motion.anchor_q.size() != 3u * clips)
    throw CorruptStreamError("decode: clip records do not match the frame count");
  std::vector<std::size_t> first_coefficient(clips + 1, 0);
  for (int c = 0; c < clips; ++c) {
    const int cluster = motion.cluster[c];
    if (cluster < 0 || cluster >= static_cast<int>(codebook.clusters.size()))
      throw CorruptStreamError("decode: cluster id out of range");
    first_coefficient[c + 1] = first_coefficient[c] + codebook.clusters[cluster].components;
  }
  if (first_coefficient[clips] > motion.coefficients.size())
    throw CorruptStreamError("decode: fewer coefficients than the clips need");
  const BezierFit bezier(L);

  // Marker sums per frame: a boundary frame gets both clips' values, averaged. Clips of one
  // parity never share a frame, so each parity runs in parallel (and a + b = b + a: the
  // sums do not depend on the order).
  std::vector<Eigen::Vector3d> sum(std::size_t(frames) * markers, Eigen::Vector3d::Zero());
  for (int parity = 0; parity < 2; ++parity)
    tbb::parallel_for(tbb::blocked_range<int>(0, (clips + 1 - parity) / 2, 8), [&](const tbb::blocked_range<int>& r) {
      ClipScratch scratch;
      for (int half = r.begin(); half < r.end(); ++half) {
        const int c = 2 * half + parity;
        add_clip_markers(settings, codebook, motion, bezier, c, first_coefficient[c], markers, sum.data(), scratch);
      }
    });

  // Markers → channels in independent runs of frames (the tracker and the Euler hint start
  // afresh at each), in parallel; then each run is made continuous with the one before.
  const int channels = motion.skeleton->channel_count();
  std::vector<double> values(std::size_t(frames) * channels, 0.0);
  const int runs = (frames + kDecodeRunFrames - 1) / kDecodeRunFrames;
  tbb::parallel_for(0, runs, [&](int run) {
    std::vector<Eigen::Vector3d> frame_markers(markers);
    MarkerLayout::Tracker tracker;  // frames in order: each bone's rotation starts from the last
    const int begin = run * kDecodeRunFrames, end = std::min(frames, begin + kDecodeRunFrames);
    for (int f = begin; f < end; ++f) {
      const int covering = (f > 0 && f % (L - 1) == 0 && f / (L - 1) < clips) ? 2 : 1;  // clips sharing frame f
      const double weight = 1.0 / covering;
      for (int m = 0; m < markers; ++m) frame_markers[m] = sum[std::size_t(f) * markers + m] * weight;
      layout.channels_from_markers(frame_markers.data(), values.data() + std::size_t(f) * channels,
                                   f > begin ? values.data() + std::size_t(f - 1) * channels : nullptr, &tracker);
    }
  });
  for (int run = 1; run < runs; ++run) {
    const int begin = run * kDecodeRunFrames, end = std::min(frames, begin + kDecodeRunFrames);
    layout.solver().continue_angles(values.data() + std::size_t(begin - 1) * channels,
                                    values.data() + std::size_t(begin) * channels, end - begin);
  }
  return values;
}

Motion decode_motion(const CodecSettings& settings, const Codebook& codebook, const EncodedMotion& motion) {
  Motion out;
  out.skeleton = motion.skeleton;
  out.fps = motion.fps;
  out.frame_count = motion.frame_count;
  out.header_lines = motion.header_lines;
  out.amc_line_order = motion.amc_line_order;
  out.first_frame_number = motion.first_frame_number;
  out.values = decode_channels(settings, codebook, motion);
  apply_fixups(motion.fixups, fixup_steps(*motion.skeleton, settings, motion.fixup_refinement), out.channel_count(),
               out.values.data(),
               motion.skeleton->channel_offsets());
  return out;
}

}  // namespace mocapz::codec
