// ForwardKinematics::compute_lanes: compute() for kLanes frames at once, a frame per lane.
// Every step is fk.cpp's arithmetic in the order Eigen evaluates it there (mocap/lane_math.hpp:
// products into temporaries left to right, each sum in Eigen's order; the same sines and
// cosines, mocap/portable_trig.hpp), so each lane holds exactly the scalar bits
// (tests/test_fk.cpp compares them on every target). The body is compiled for SSE2, AVX2 and
// AVX-512 (flatten: everything it calls is inlined and compiled for that target), as the lane
// decoder's is (docs/PIPELINE.md "The lane decoder").
#include "mocap/fk.hpp"

#include <algorithm>

#include "mocap/lane_eigen.hpp"
#include "mocap/portable_trig.hpp"
#include "mocap/simd_target.hpp"

namespace mocapz {
namespace {

using LV = lane_math::Vec3<Lanes>;
using LM = lane_math::Mat3<Lanes>;

using lane_math::broadcast;
using lane_math::lane_of;

struct LaneLocal {
  LM rotation;
  LV translation;
  Lanes stretch;
};

// fk.cpp's apply_channels, lane by lane.
LaneLocal lane_channels(bool fixed_axes, const std::vector<Channel>& dofs, const double* const* frames, int first,
                        double cm_per_unit) {
  LaneLocal out{lane_math::lane_identity(), broadcast(Eigen::Vector3d(Eigen::Vector3d::Zero())), Lanes(0.0)};
  for (std::size_t i = 0; i < dofs.size(); ++i) {
    const Lanes v = gather(frames, first + static_cast<int>(i));
    const Channel c = dofs[i];
    if (is_length(c)) {
      out.stretch = v;
      continue;
    }
    if (is_translation(c)) {
      Lanes& t = out.translation[channel_axis(c)];
      t = t + v * Lanes(cm_per_unit);
      continue;
    }
    const int a = channel_axis(c), j = (a + 1) % 3, k = (a + 2) % 3;
    Lanes sn, cs;
    portable::sincos_degrees(v, sn, cs);
    LM& m = out.rotation;
    for (int e = 0; e < 3; ++e) {
      if (fixed_axes) {
        const Lanes rj = m.m[j][e], rk = m.m[k][e];
        m.m[j][e] = cs * rj - sn * rk;
        m.m[k][e] = sn * rj + cs * rk;
      } else {
        const Lanes cj = m.m[e][j], ck = m.m[e][k];
        m.m[e][j] = cs * cj + sn * ck;
        m.m[e][k] = -sn * cj + cs * ck;
      }
    }
  }
  return out;
}

}  // namespace

void ForwardKinematics::compute_lanes_body(const double* const* frames, Placed* out, bool with_locals) const {
  const bool asf = format_ == SkeletonFormat::Asf;
  const std::size_t n = bones_.size();
  std::vector<LM> rotation(n);
  std::vector<LV> position(n);
  for (int l = 0; l < kLanes; ++l) {
    resize(out[l].pose);
    out[l].locals.resize(with_locals ? n : 0);
  }
  const LM identity = lane_math::lane_identity();
  const LV zero = broadcast(Eigen::Vector3d(Eigen::Vector3d::Zero()));
  for (std::size_t k = 0; k < n; ++k) {
    const BoneFk& b = bones_[k];
    const LaneLocal local = lane_channels(asf, b.dofs, frames, b.first_value, cm_per_unit_);
    const LM& parent_rotation = b.parent < 0 ? identity : rotation[b.parent];
    const LV& parent_position = b.parent < 0 ? zero : position[b.parent];
    if (asf) {
      rotation[k] = ((parent_rotation * broadcast(b.pre)) * local.rotation) * broadcast(b.post);
      if (b.parent < 0) {
        position[k] = broadcast(b.base_cm) + local.translation;
      } else {
        LV start = parent_position;
        if (b.translates_start) {
          start = parent_position + parent_rotation * (broadcast(b.pre) * local.translation);
          for (int l = 0; l < kLanes; ++l) out[l].pose.position[b.start_point] = lane_of(start, l);
        }
        position[k] = b.stretches ? start + rotation[k] * (broadcast(b.vector_cm) + local.stretch * broadcast(b.length_dir_cm))
                                  : start + rotation[k] * broadcast(b.vector_cm);
      }
    } else {
      rotation[k] = parent_rotation * local.rotation;
      position[k] = parent_position + parent_rotation * (broadcast(b.base_cm) + local.translation);
    }
    for (int l = 0; l < kLanes; ++l) {
      out[l].pose.rotation[k] = lane_of(rotation[k], l);
      out[l].pose.position[k] = lane_of(position[k], l);
      if (!with_locals) continue;
      Local& o = out[l].locals[k];
      o.rotation = lane_of(local.rotation, l);
      o.translation = lane_of(local.translation, l);
      o.stretch = local.stretch[l];
    }
  }
}

__attribute__((flatten)) void ForwardKinematics::compute_lanes_sse2(const double* const* frames, Placed* out,
                                                                     bool with_locals) const {
  compute_lanes_body(frames, out, with_locals);
}
__attribute__((target("avx2"), flatten)) void ForwardKinematics::compute_lanes_avx2(const double* const* frames,
                                                                                     Placed* out, bool with_locals) const {
  compute_lanes_body(frames, out, with_locals);
}
__attribute__((target("avx2,avx512f,avx512vl,avx512dq,avx512bw"), flatten)) void ForwardKinematics::compute_lanes_avx512(
    const double* const* frames, Placed* out, bool with_locals) const {
  compute_lanes_body(frames, out, with_locals);
}

void ForwardKinematics::compute_lanes(const double* const* frames, Placed* out, bool with_locals) const {
  switch (active_simd_target()) {
    case SimdTarget::Avx512: return compute_lanes_avx512(frames, out, with_locals);
    case SimdTarget::Avx2: return compute_lanes_avx2(frames, out, with_locals);
    case SimdTarget::Sse2: return compute_lanes_sse2(frames, out, with_locals);
    case SimdTarget::Scalar: break;
  }
  for (int l = 0; l < kLanes; ++l) {
    resize(out[l].pose);
    out[l].locals.resize(with_locals ? bones_.size() : 0);
    Local local;
    for (int k = 0; k < bone_count(); ++k) {
      this->local(k, frames[l], with_locals ? out[l].locals[k] : local);
      place(k, with_locals ? out[l].locals[k] : local, out[l].pose);
    }
  }
}

FramePoses::FramePoses(const ForwardKinematics& fk, const double* values, int frame_count, int channels,
                       bool with_locals)
    : fk_(fk), values_(values), frame_count_(frame_count), channels_(channels), with_locals_(with_locals) {}

const ForwardKinematics::Placed& FramePoses::at(int frame) {
  if (first_ < 0 || frame < first_ || frame >= first_ + kLanes) {
    first_ = frame;
    const double* frames[kLanes];
    for (int l = 0; l < kLanes; ++l)
      frames[l] = values_ + static_cast<std::size_t>(std::min(frame + l, frame_count_ - 1)) * channels_;
    fk_.compute_lanes(frames, batch_, with_locals_);
  }
  return batch_[frame - first_];
}

}  // namespace mocapz
