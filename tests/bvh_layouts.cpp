#include "bvh_layouts.hpp"

#include <cmath>

#include "mocap/bvh.hpp"
#include "mocap/channel_solver.hpp"
#include "mocap/fk.hpp"
#include "mocap/rotation.hpp"

namespace mocapz::test {
namespace {

using Adjust = std::function<void(int frame, const Pose& source, Pose& wanted)>;

// Channels of `target` re-solved from `source`'s FK: target bone k takes the world rotation
// and point of source bone from[k] (-1: the identity at the origin), then `adjust` changes
// what is not a copy.
Motion solve_onto(const Motion& source, const Skeleton& target, const std::vector<int>& from, const Adjust& adjust = {}) {
  Motion out;
  out.skeleton = std::make_shared<const Skeleton>(target);
  out.fps = source.fps;
  out.frame_count = source.frame_count;
  out.header_lines = source.header_lines;
  const int channels = target.channel_count();
  out.values.assign(std::size_t(out.frame_count) * channels, 0.0);
  ForwardKinematics fk(*source.skeleton);
  ChannelSolver solver(target);
  Pose src, wanted;
  const std::size_t n = target.bones.size();
  wanted.rotation.resize(n);
  wanted.position.resize(n);
  for (int f = 0; f < source.frame_count; ++f) {
    fk.compute(source.frame(f), src);
    for (std::size_t k = 0; k < n; ++k) {
      wanted.rotation[k] = from[k] < 0 ? Eigen::Matrix3d::Identity() : src.rotation[from[k]];
      wanted.position[k] = from[k] < 0 ? Eigen::Vector3d::Zero() : src.position[from[k]];
    }
    if (adjust) adjust(f, src, wanted);
    solver.solve(wanted, out.frame(f), f > 0 ? out.frame(f - 1) : nullptr);
  }
  return out;
}

std::vector<int> identity_map(const Skeleton& s) {
  std::vector<int> from(s.bones.size());
  for (std::size_t k = 0; k < from.size(); ++k) from[k] = static_cast<int>(k);
  return from;
}

// Inserts `bone` at index `at` (its parent in the new indices), shifting later bones.
void insert_bone(Skeleton& s, std::vector<int>& from, int at, Bone bone, int source) {
  for (Bone& b : s.bones)
    if (b.parent >= at) ++b.parent;
  s.bones.insert(s.bones.begin() + at, std::move(bone));
  from.insert(from.begin() + at, source);
}

const std::vector<Channel> kPosition = {Channel::Tx, Channel::Ty, Channel::Tz};
std::vector<Channel> rotations(const char* order) {
  std::vector<Channel> r;
  for (const char* c = order; *c; ++c) r.push_back(*c == 'X' ? Channel::Rx : *c == 'Y' ? Channel::Ry : Channel::Rz);
  return r;
}
std::vector<Channel> concat(std::vector<Channel> a, const std::vector<Channel>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

// Every length of the motion × `scale` (offsets and position channels): the same motion in
// a unit of 1/scale cm.
Motion scaled(const Motion& m, double scale) {
  Skeleton s = *m.skeleton;
  for (Bone& b : s.bones) b.offset *= scale;
  s.cm_per_unit = 1.0 / scale;
  Motion out = m;
  out.skeleton = std::make_shared<const Skeleton>(s);
  const std::vector<int> offsets = s.channel_offsets();
  for (int f = 0; f < out.frame_count; ++f)
    for (std::size_t k = 0; k < s.bones.size(); ++k)
      for (std::size_t i = 0; i < s.bones[k].dofs.size(); ++i)
        if (!is_rotation(s.bones[k].dofs[i])) out.frame(f)[offsets[k] + i] *= scale;
  return out;
}

std::string replace_all(std::string text, const std::string& from, const std::string& to) {
  for (std::size_t at = text.find(from); at != std::string::npos; at = text.find(from, at + to.size()))
    text.replace(at, from.size(), to);
  return text;
}

// Text edits of a written file (std::regex is not used: GCC 12 warns inside it under ASan).
std::string each_line(const std::string& text, const std::function<std::string(const std::string&, int)>& edit) {
  std::string out;
  int line = 0;
  for (std::size_t start = 0; start < text.size();) {
    std::size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    out += edit(text.substr(start, end - start), line++);
    start = end + 1;
  }
  return out;
}

}  // namespace

Motion first_frames(const Motion& motion, int frames) {
  Motion out = motion;
  out.frame_count = std::min(frames, motion.frame_count);
  out.values.resize(std::size_t(out.frame_count) * motion.channel_count());
  return out;
}

std::vector<BvhLayout> bvh_layouts(const Motion& source) {
  const Skeleton& src = *source.skeleton;
  std::vector<BvhLayout> out;
  auto add = [&](const std::string& name, const Motion& m, double cm_per_unit = 1.0) {
    BvhLayout l;
    l.name = name;
    l.text = write_bvh(m);
    l.cm_per_unit = cm_per_unit;
    out.push_back(std::move(l));
    return &out.back();
  };

  {  // A dummy root at the origin above the hips (MotionBuilder, Mixamo): 6 constant channels.
    Skeleton s = src;
    std::vector<int> from = identity_map(s);
    Bone root;
    root.name = "Armature";
    root.dofs = concat(kPosition, rotations("ZXY"));
    insert_bone(s, from, 0, root, -1);
    s.bones[1].parent = 0;
    add("dummy_root", solve_onto(source, s, from));
  }
  {  // Every joint with 6 channels, ZXY: translations that never change, on every joint.
    Skeleton s = src;
    for (Bone& b : s.bones)
      if (!b.end_site) b.dofs = concat(kPosition, rotations("ZXY"));
    add("six_channels_zxy", solve_onto(source, s, identity_map(s)));
  }
  {  // Mixamo-like: dummy root, 6 channels everywhere, names with a colon.
    Skeleton s = src;
    std::vector<int> from = identity_map(s);
    for (Bone& b : s.bones) {
      if (!b.end_site) b.dofs = concat(kPosition, rotations("ZXY"));
      b.name = "mixamorig:" + b.name;
    }
    Bone root;
    root.name = "Armature";
    root.dofs = concat(kPosition, rotations("ZXY"));
    insert_bone(s, from, 0, root, -1);
    s.bones[1].parent = 0;
    BvhLayout* l = add("mixamo_like", solve_onto(source, s, from));
    l->rename = [](const std::string& n) { return "mixamorig:" + n; };
  }
  {  // A different Euler order per joint, positions listed after rotations on the root.
    static const char* const kOrders[] = {"XYZ", "YZX", "ZXY", "XZY", "YXZ", "ZYX"};
    Skeleton s = src;
    int i = 0;
    for (Bone& b : s.bones) {
      if (b.end_site || b.dofs.empty()) continue;
      const std::vector<Channel> r = rotations(kOrders[i++ % 6]);
      b.dofs = b.parent < 0 ? concat(r, {Channel::Tz, Channel::Tx, Channel::Ty}) : r;
    }
    add("mixed_euler_orders", solve_onto(source, s, identity_map(s)));
  }
  {  // A root with rotation channels only (turning), the body's translation on its child.
    Skeleton s = src;
    std::vector<int> from = identity_map(s);
    Bone root;
    root.name = "World";
    root.dofs = rotations("ZXY");
    insert_bone(s, from, 0, root, -1);
    s.bones[1].parent = 0;
    s.bones[1].dofs = concat(kPosition, rotations("ZYX"));
    add("root_rotation_only", solve_onto(source, s, from, [](int f, const Pose&, Pose& wanted) {
          wanted.rotation[0] = axis_rotation(1, 35.0 * std::sin(f / 40.0)) * axis_rotation(0, 5.0 * std::cos(f / 25.0));
        }));
  }
  {  // Bones that change length: position channels that vary, on a few joints (not the same motion).
    Skeleton s = src;
    const std::vector<int> old_offsets = src.channel_offsets();
    std::vector<int> stretched;
    for (std::size_t k = 1; k < s.bones.size(); k += 7)
      if (!s.bones[k].end_site) stretched.push_back(static_cast<int>(k));
    for (int k : stretched) s.bones[k].dofs = concat(kPosition, s.bones[k].dofs);
    Motion m;
    m.skeleton = std::make_shared<const Skeleton>(s);
    m.fps = source.fps;
    m.frame_count = source.frame_count;
    m.header_lines = source.header_lines;
    const std::vector<int> offsets = s.channel_offsets();
    m.values.assign(std::size_t(m.frame_count) * s.channel_count(), 0.0);
    for (int f = 0; f < m.frame_count; ++f)
      for (std::size_t k = 0; k < s.bones.size(); ++k) {
        const bool grows = std::find(stretched.begin(), stretched.end(), static_cast<int>(k)) != stretched.end();
        const int extra = grows ? 3 : 0;
        for (int a = 0; grows && a < 3; ++a) m.frame(f)[offsets[k] + a] = s.bones[k].offset[a] * (1.0 + 0.3 * std::sin(f / (9.0 + k)));
        for (std::size_t i = 0; i < src.bones[k].dofs.size(); ++i)
          m.frame(f)[offsets[k] + extra + i] = source.frame(f)[old_offsets[k] + i];
      }
    add("stretching_bones", m)->same_motion = false;
  }
  {  // Zero-length bones: a twist joint inserted at a joint's place, the joint 0 0 0 below it.
    Skeleton s = src;
    std::vector<int> from = identity_map(s);
    std::vector<int> twisted;  // new indices of the inserted joints
    for (const char* name : {"abdomen", "lShldr", "rThigh"}) {
      const int j = s.find_bone(name);
      if (j < 0) continue;
      Bone twist;
      twist.name = std::string(name) + "_twist";
      twist.parent = s.bones[j].parent;
      twist.offset = s.bones[j].offset;
      twist.dofs = rotations("ZXY");
      const int source_joint = from[j];
      insert_bone(s, from, j, twist, source_joint);
      s.bones[j + 1].parent = j;
      s.bones[j + 1].offset.setZero();
      twisted.push_back(j);
    }
    add("zero_length_bones", solve_onto(source, s, from, [&](int f, const Pose& source_pose, Pose& wanted) {
          for (int t : twisted) {
            const int p = s.bones[t].parent;
            wanted.rotation[t] = source_pose.rotation[from[p]] * axis_rotation(2, 20.0 * std::sin(f / 30.0 + t));
          }
        }));
  }
  {  // Leaf joints without End Site: every End Site becomes a JOINT with rotation channels.
    Skeleton s = src;
    for (Bone& b : s.bones)
      if (b.end_site) b.end_site = false, b.dofs = rotations("ZXY");
    add("leaf_joints_no_end_site", solve_onto(source, s, identity_map(s)));
  }
  {  // A root OFFSET away from the origin (the root's position channels replace it).
    Skeleton s = src;
    s.bones[0].offset = Eigen::Vector3d(12.5, 91.25, -7.75);
    Motion m = source;
    m.skeleton = std::make_shared<const Skeleton>(s);
    add("root_offset", m);
  }
  // Units: the same motion in mm, m and inches.
  add("units_mm", scaled(source, 10.0), 0.1);
  add("units_m", scaled(source, 0.01), 100.0);
  add("units_inch", scaled(source, 1.0 / 2.54), 2.54);
  {  // Frame rates: 1 fps and 119.875 fps (Frame Time 0.008342).
    Motion m = source;
    m.fps = 1.0;
    m.header_lines = {"1.0"};
    add("frame_time_1", m);
    m.fps = bvh_fps(0.008342);
    m.header_lines = {"0.008342"};
    add("frame_time_0_008342", m);
  }
  // Text quirks of real exporters, on the plain motion's text.
  const std::string plain = write_bvh(source);
  auto quirk = [&](const std::string& name, std::string text) {
    BvhLayout l;
    l.name = name;
    l.text = std::move(text);
    out.push_back(std::move(l));
  };
  quirk("frames_tab", replace_all(plain, "Frames: ", "Frames:\t"));
  // 3-digit exponents (Windows printf): every exponent, and zeros as -7.10543e-015.
  quirk("exponents_3_digits", each_line(plain, [](const std::string& l, int) {
          std::string out;
          for (std::size_t start = 0; start <= l.size();) {
            std::size_t end = l.find(' ', start);
            if (end == std::string::npos) end = l.size();
            std::string token = l.substr(start, end - start);
            const std::size_t e = token.find_first_of("eE");
            if (token == "0") token = "-7.10543e-015";
            const bool widen =
                e != std::string::npos && e + 4 == token.size() && (token[e + 1] == '-' || token[e + 1] == '+');
            for (std::size_t i = 0; i < token.size(); ++i) {  // e-05 -> e-005 (char by char: GCC 12's -Wrestrict)
              if (widen && i == e + 2) out += '0';
              out += token[i];
            }
            out += end < l.size() ? " " : "\n";
            start = end + 1;
          }
          return out;
        }));
  quirk("trailing_whitespace", each_line(plain, [](const std::string& l, int) { return l + " \t \n"; }));
  quirk("padded_names", each_line(plain, [](const std::string& l, int) {
          for (const char* keyword : {"ROOT ", "JOINT "}) {
            const std::size_t at = l.find(keyword);
            if (at == std::string::npos) continue;
            const std::size_t name = at + std::string(keyword).size();
            std::string padded = l.substr(0, name);
            padded.append("  ").append(l, name, std::string::npos).append("  \n");
            return padded;
          }
          return l + "\n";
        }));
  quirk("mixed_crlf", each_line(plain, [](const std::string& l, int i) { return l + (i % 2 ? "\r\n" : "\n"); }));
  return out;
}

}  // namespace mocapz::test
