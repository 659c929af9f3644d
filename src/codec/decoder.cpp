#include "codec/decoder.hpp"

#include <stdexcept>

#include "codec/bezier.hpp"
#include "codec/clips.hpp"
#include "codec/fixups.hpp"

namespace mocapz::codec {

ClipAnchor clip_anchor(const CodecSettings& settings, const EncodedMotion& motion, int clip) {
  const std::int32_t* a = motion.anchor_q.data() + 3 * clip;
  return {a[0] * settings.anchor_step_cm, a[1] * settings.anchor_step_cm, a[2] * settings.anchor_yaw_step_deg};
}

std::vector<double> decode_channels(const CodecSettings& settings, const Codebook& codebook,
                                    const EncodedMotion& motion) {
  const int L = codebook.clip_frames;
  const MarkerLayout layout(motion.skeleton, codebook.marker_offset_cm);
  const int markers = layout.marker_count();
  const int D = codebook.dimension();
  const int frames = motion.frame_count;
  if (motion.clip_count() != clip_count(frames, L) || motion.anchor_q.size() != 3u * motion.clip_count())
    throw std::invalid_argument("decode: clip records do not match the frame count");
  const BezierFit bezier(L);

  // Marker sums per frame: boundary frames get both clips' values, averaged.
  std::vector<Eigen::Vector3d> sum(std::size_t(frames) * markers, Eigen::Vector3d::Zero());
  std::vector<int> count(frames, 0);
  Eigen::VectorXd x(D);
  Eigen::VectorXf coefficients(D);
  std::size_t cursor = 0;
  for (int c = 0; c < motion.clip_count(); ++c) {
    const ClusterModel& cl = codebook.clusters.at(motion.cluster[c]);
    if (cursor + cl.components > motion.coefficients.size())
      throw std::invalid_argument("decode: fewer coefficients than the clips need");
    // x = mean + basis · coefficients, one vectorised matrix-vector product in float (the
    // encoder runs this same code, so its fix-ups see exactly these numbers).
    const Eigen::Map<const Eigen::MatrixXf> basis(cl.basis.data(), D, cl.components);
    for (int j = 0; j < cl.components; ++j)
      coefficients[j] = static_cast<float>(motion.coefficients[cursor + j] * codebook.coefficient_step);
    const Eigen::VectorXf xf = Eigen::Map<const Eigen::VectorXf>(cl.mean.data(), D) + basis * coefficients.head(cl.components);
    x = xf.cast<double>();
    cursor += cl.components;
    // x holds control point after control point, each marker after marker (x, y, z).
    const Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> control(
        x.data(), codebook.rows_per_clip(), 3 * markers);
    const Eigen::MatrixXd samples = codebook.bezier ? Eigen::MatrixXd(bezier.basis() * control) : Eigen::MatrixXd(control);
    const ClipAnchor anchor = clip_anchor(settings, motion, c);
    const Eigen::Matrix3d turn = yaw_rotation(anchor.yaw_deg);  // from_anchor, once per clip
    const Eigen::Vector3d origin(anchor.x_cm, 0, anchor.z_cm);
    const int first = clip_first_frame(c, L);
    for (int i = 0; i < L && first + i < frames; ++i) {
      Eigen::Vector3d* out = sum.data() + std::size_t(first + i) * markers;
      for (int m = 0; m < markers; ++m) out[m] += turn * samples.block<1, 3>(i, 3 * m).transpose() + origin;
      ++count[first + i];
    }
  }

  const int channels = motion.skeleton->channel_count();
  std::vector<double> values(std::size_t(frames) * channels, 0.0);
  std::vector<Eigen::Vector3d> frame_markers(markers);
  MarkerLayout::Tracker tracker;  // frames in order: each bone's rotation starts from the last
  for (int f = 0; f < frames; ++f) {
    const double weight = 1.0 / count[f];
    for (int m = 0; m < markers; ++m) frame_markers[m] = sum[std::size_t(f) * markers + m] * weight;
    layout.channels_from_markers(frame_markers.data(), values.data() + std::size_t(f) * channels,
                                 f > 0 ? values.data() + std::size_t(f - 1) * channels : nullptr, &tracker);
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
  apply_fixups(motion.fixups, fixup_steps(*motion.skeleton, settings), out.channel_count(), out.values.data(),
               motion.skeleton->channel_offsets());
  return out;
}

}  // namespace mocapz::codec
