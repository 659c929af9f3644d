// The decoder of archive formats 1–2, kept as those versions wrote it so their archives decode
// to the same numbers (tests/test_frozen_archive.cpp): Eigen's float matrix–vector product per
// clip, trackers that carry each bone's rotation from frame to frame within a run, libm
// trigonometry, and runs joined by ChannelSolver::continue_angles.
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>

#include "codec/clips.hpp"
#include "codec/decoder.hpp"
#include "bezier.hpp"
#include "decode_shape.hpp"

namespace mocapz::codec {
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
  // x = mean + basis · coefficients, one vectorised matrix-vector product in float.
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

std::vector<double> decode_tracked_channels(const CodecSettings& settings, const Codebook& codebook,
                                            const EncodedMotion& motion, const DecodeShape& shape) {
  const int L = codebook.clip_frames;
  const MarkerLayout& layout = shape.layout;
  const int markers = shape.markers, frames = shape.frames, clips = shape.clips, channels = shape.channels;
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
        add_clip_markers(settings, codebook, motion, bezier, c, shape.first_coefficient[c], markers, sum.data(), scratch);
      }
    });

  // Markers → channels in independent runs of frames (the tracker and the Euler hint start
  // afresh at each), in parallel; then each run is made continuous with the one before.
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

}  // namespace mocapz::codec
