#include "mocap/convert.hpp"

#include <charconv>
#include <cmath>

#include "mocap/channel_solver.hpp"
#include "mocap/fk.hpp"

namespace mocapz {
namespace {

const std::vector<Channel> kRotationZyx = {Channel::Rz, Channel::Ry, Channel::Rx};

// Re-expresses every frame of `source` on `target`: target bone k takes the world rotation
// of source bone rotation_from[k] (identity when -1) and the point of position_from[k].
Motion solve_frames(const Motion& source, std::shared_ptr<const Skeleton> target,
                    const std::vector<int>& rotation_from, const std::vector<int>& position_from) {
  Motion out;
  out.skeleton = target;
  out.fps = source.fps;
  out.frame_count = source.frame_count;
  const int channels = target->channel_count();
  out.values.assign(std::size_t(source.frame_count) * channels, 0.0);
  ForwardKinematics fk(*source.skeleton);
  ChannelSolver solver(*target);
  Pose from, wanted;
  wanted.rotation.resize(target->bones.size());
  wanted.position.resize(static_cast<std::size_t>(joint_point_count(*target)));
  for (int f = 0; f < source.frame_count; ++f) {
    fk.compute(source.frame(f), from);
    for (std::size_t k = 0; k < target->bones.size(); ++k) {
      wanted.rotation[k] = rotation_from[k] < 0 ? Eigen::Matrix3d::Identity() : from.rotation[rotation_from[k]];
      wanted.position[k] = position_from[k] < 0 ? Eigen::Vector3d::Zero() : from.position[position_from[k]];
    }
    solver.solve(wanted, out.frame(f), f > 0 ? out.frame(f - 1) : nullptr);
  }
  return out;
}

}  // namespace

Conversion amc_to_bvh(const Motion& amc) {
  const Skeleton& asf = *amc.skeleton;
  auto bvh = std::make_shared<Skeleton>();
  bvh->format = SkeletonFormat::Bvh;
  bvh->name = asf.name;
  bvh->cm_per_unit = 1.0;
  std::vector<int> rotation_from, position_from, joint_of(asf.bones.size(), -1);
  const std::vector<int> start = start_points(asf);
  Conversion result;
  result.point_of_source_bone.assign(static_cast<std::size_t>(joint_point_count(asf)), -1);
  const std::vector<Channel> kMovingZyx = {Channel::Tx, Channel::Ty, Channel::Tz, Channel::Rz, Channel::Ry, Channel::Rx};
  for (std::size_t k = 0; k < asf.bones.size(); ++k) {
    const Bone& a = asf.bones[k];
    Bone j;
    j.name = a.name;
    if (a.parent < 0) {
      j.dofs = kMovingZyx;
      j.offset = asf.root_position * asf.cm_per_unit;
      position_from.push_back(0);
      result.point_of_source_bone[0] = 0;
    } else {
      // It moves against its parent joint (position channels) when the bone translates its
      // start or its parent bone changes length.
      j.dofs = start[k] >= 0 || has_length(asf.bones[a.parent]) ? kMovingZyx : kRotationZyx;
      j.parent = joint_of[a.parent];
      const Bone& p = asf.bones[a.parent];
      // The joint sits at the bone's start: the parent's end (moved by its translation).
      j.offset = p.parent < 0 ? Eigen::Vector3d::Zero() : Eigen::Vector3d(p.direction * p.length * asf.cm_per_unit);
      position_from.push_back(start[k] >= 0 ? start[k] : a.parent);
      if (start[k] >= 0) result.point_of_source_bone[start[k]] = static_cast<int>(bvh->bones.size());
    }
    joint_of[k] = static_cast<int>(bvh->bones.size());
    bvh->bones.push_back(std::move(j));
    rotation_from.push_back(static_cast<int>(k));
  }
  // The end of each bone is the joint of a child that does not translate; other bones get
  // an End Site there.
  std::vector<int> end_joint(asf.bones.size(), -1);
  for (std::size_t c = 1; c < asf.bones.size(); ++c) {
    const int p = asf.bones[c].parent;
    if (p > 0 && start[c] < 0 && end_joint[p] < 0) end_joint[p] = joint_of[c];
  }
  for (std::size_t k = 1; k < asf.bones.size(); ++k) {
    if (end_joint[k] >= 0) {
      result.point_of_source_bone[k] = end_joint[k];
      continue;
    }
    const Bone& a = asf.bones[k];
    Bone end;
    end.name = a.name + "_End";
    end.parent = joint_of[k];
    // A bone that changes length ends in a joint that moves (a bare leaf, no End Site).
    end.end_site = !has_length(a);
    if (has_length(a)) end.dofs = {Channel::Tx, Channel::Ty, Channel::Tz};
    end.offset = a.direction * a.length * asf.cm_per_unit;
    result.point_of_source_bone[k] = static_cast<int>(bvh->bones.size());
    bvh->bones.push_back(std::move(end));
    rotation_from.push_back(-1);
    position_from.push_back(static_cast<int>(k));
  }
  // BVH lists joints depth-first; our order (ASF order, then End Sites) has parents first,
  // which is all the writer and FK need.
  result.motion = solve_frames(amc, bvh, rotation_from, position_from);
  return result;
}

Conversion bvh_to_amc(const Motion& bvh) {
  const Skeleton& src = *bvh.skeleton;
  constexpr double kAsfLength = 0.45;  // CMU's unit: 1/0.45 inch
  auto asf = std::make_shared<Skeleton>();
  asf->format = SkeletonFormat::Asf;
  asf->name = src.name;
  asf->asf_length = kAsfLength;
  asf->cm_per_unit = 2.54 / kAsfLength;
  const double units_per_cm = 1.0 / asf->cm_per_unit;
  std::vector<int> rotation_from, position_from;
  Conversion result;
  result.point_of_source_bone.resize(src.bones.size());
  for (std::size_t j = 0; j < src.bones.size(); ++j) {
    const Bone& b = src.bones[j];
    Bone a;
    a.name = j == 0 ? "root" : b.name;
    a.asf_id = static_cast<int>(j);
    if (b.parent < 0) {
      a.dofs = {Channel::Tx, Channel::Ty, Channel::Tz, Channel::Rx, Channel::Ry, Channel::Rz};
      rotation_from.push_back(0);
    } else {
      a.parent = b.parent;  // bone j spans joint parent(j) → j; its parent bone spans → parent(j)
      const Eigen::Vector3d v = b.offset * src.cm_per_unit * units_per_cm;
      a.length = v.norm();
      a.direction = a.length > 0 ? Eigen::Vector3d(v / a.length) : Eigen::Vector3d(0, 0, 1);
      // It turns with its parent joint; a child of the root turns with the root bone itself.
      const bool parent_is_root = src.bones[b.parent].parent < 0;
      if (!parent_is_root) a.dofs = {Channel::Rx, Channel::Ry, Channel::Rz};
      rotation_from.push_back(b.parent);
    }
    position_from.push_back(static_cast<int>(j));
    result.point_of_source_bone[j] = static_cast<int>(j);
    asf->bones.push_back(std::move(a));
  }
  // ASF needs unique names; the BVH root's own name may come back as a bone name.
  result.motion = solve_frames(bvh, asf, rotation_from, position_from);
  result.motion.header_lines = {":FULLY-SPECIFIED", ":DEGREES"};
  for (std::size_t k = 0; k < asf->bones.size(); ++k)
    if (!asf->bones[k].dofs.empty()) result.motion.amc_line_order.push_back(static_cast<int>(k));
  return result;
}

ConversionError conversion_error(const Motion& source, const Conversion& c) {
  const std::vector<Eigen::Vector3d> a = joint_positions(source), b = joint_positions(c.motion);
  const std::size_t n = static_cast<std::size_t>(joint_point_count(*source.skeleton)),
                    m = static_cast<std::size_t>(joint_point_count(*c.motion.skeleton));
  ConversionError e;
  for (int f = 0; f < source.frame_count; ++f)
    for (std::size_t k = 0; k < n; ++k) {
      if (c.point_of_source_bone[k] < 0) continue;
      const double d = (a[f * n + k] - b[f * m + static_cast<std::size_t>(c.point_of_source_bone[k])]).norm();
      if (d > e.max_cm) e.max_cm = d, e.bone = static_cast<int>(k);
    }
  return e;
}

void write_positions_csv(const Motion& motion, std::ostream& out) {
  const std::vector<Eigen::Vector3d> points = joint_positions(motion);
  const std::size_t n = static_cast<std::size_t>(joint_point_count(*motion.skeleton));
  std::vector<std::string> names(n);
  for (std::size_t k = 0; k < n; ++k) names[k] = joint_point_name(*motion.skeleton, static_cast<int>(k));
  out << "frame,joint,x,y,z\n";
  char buffer[32];
  for (int f = 0; f < motion.frame_count; ++f) {
    for (std::size_t k = 0; k < n; ++k) {
      out << f << ',' << names[k];
      const Eigen::Vector3d& p = points[std::size_t(f) * n + k];
      for (int q = 0; q < 3; ++q) {
        auto r = std::to_chars(buffer, buffer + sizeof buffer, p[q], std::chars_format::fixed, 4);
        out << ',' << std::string_view(buffer, r.ptr - buffer);
      }
      out << '\n';
    }
  }
}

}  // namespace mocapz
