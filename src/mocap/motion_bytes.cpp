// Skeletons and motion details to and from bytes. See motion_bytes.hpp.
#include "mocap/motion_bytes.hpp"

#include "mocap/bytes.hpp"

namespace mocapz {
namespace {

// A field added to Bone, Skeleton or Motion changes their size: then it must be added here
// too (the MPI test, tests/mpi_test.sh, compares archives with the one-process job's).
static_assert(sizeof(Bone) == 240 && sizeof(Skeleton) == 200 && sizeof(Motion) == 112,
              "Bone, Skeleton or Motion changed: serialise the new field below");

void put_vector3(std::vector<std::uint8_t>& out, const Eigen::Vector3d& v) {
  for (int i = 0; i < 3; ++i) bytes::put_value(out, v[i]);
}
Eigen::Vector3d take_vector3(const std::uint8_t*& in, const std::uint8_t* end) {
  Eigen::Vector3d v;
  for (int i = 0; i < 3; ++i) v[i] = bytes::take_value<double>(in, end);
  return v;
}

}  // namespace

void put_skeleton(std::vector<std::uint8_t>& out, const Skeleton& s) {
  bytes::put_value(out, s.format);
  bytes::put_string(out, s.name);
  bytes::put_value(out, static_cast<std::uint64_t>(s.bones.size()));
  for (const Bone& b : s.bones) {
    bytes::put_string(out, b.name);
    bytes::put_value(out, b.parent);
    bytes::put_sized(out, b.dofs);
    bytes::put_value(out, b.asf_id);
    put_vector3(out, b.direction);
    bytes::put_value(out, b.length);
    put_vector3(out, b.axis_deg);
    bytes::put_string(out, b.axis_order);
    bytes::put_sized(out, b.limits);
    bytes::put_strings(out, b.extra_lines);
    put_vector3(out, b.offset);
    bytes::put_value(out, b.end_site);
  }
  bytes::put_value(out, s.cm_per_unit);
  bytes::put_string(out, s.asf_version);
  bytes::put_value(out, s.asf_mass);
  bytes::put_value(out, s.asf_length);
  bytes::put_value(out, s.asf_angle_radians);
  bytes::put_strings(out, s.asf_documentation);
  bytes::put_strings(out, s.header_comments);
  put_vector3(out, s.root_position);
}

Skeleton take_skeleton(const std::uint8_t*& in, const std::uint8_t* end) {
  Skeleton s;
  s.format = bytes::take_value<SkeletonFormat>(in, end);
  s.name = bytes::take_string(in, end);
  const auto bones = bytes::take_value<std::uint64_t>(in, end);
  MOCAPZ_EXPECTS(bones <= static_cast<std::uint64_t>(end - in), "a buffer holding the bones");
  s.bones.resize(bones);
  for (Bone& b : s.bones) {
    b.name = bytes::take_string(in, end);
    b.parent = bytes::take_value<int>(in, end);
    bytes::take_sized(in, end, b.dofs);
    b.asf_id = bytes::take_value<int>(in, end);
    b.direction = take_vector3(in, end);
    b.length = bytes::take_value<double>(in, end);
    b.axis_deg = take_vector3(in, end);
    b.axis_order = bytes::take_string(in, end);
    bytes::take_sized(in, end, b.limits);
    b.extra_lines = bytes::take_strings(in, end);
    b.offset = take_vector3(in, end);
    b.end_site = bytes::take_value<bool>(in, end);
  }
  s.cm_per_unit = bytes::take_value<double>(in, end);
  s.asf_version = bytes::take_string(in, end);
  s.asf_mass = bytes::take_value<double>(in, end);
  s.asf_length = bytes::take_value<double>(in, end);
  s.asf_angle_radians = bytes::take_value<bool>(in, end);
  s.asf_documentation = bytes::take_strings(in, end);
  s.header_comments = bytes::take_strings(in, end);
  s.root_position = take_vector3(in, end);
  return s;
}

void put_motion_details(std::vector<std::uint8_t>& out, const Motion& m) {
  bytes::put_value(out, m.fps);
  bytes::put_value(out, m.frame_count);
  bytes::put_strings(out, m.header_lines);
  bytes::put_sized(out, m.amc_line_order);
  bytes::put_value(out, m.first_frame_number);
  bytes::put_value(out, m.significant_digits);
}

void take_motion_details(const std::uint8_t*& in, const std::uint8_t* end, Motion& m) {
  m.fps = bytes::take_value<double>(in, end);
  m.frame_count = bytes::take_value<int>(in, end);
  m.header_lines = bytes::take_strings(in, end);
  bytes::take_sized(in, end, m.amc_line_order);
  m.first_frame_number = bytes::take_value<int>(in, end);
  m.significant_digits = bytes::take_value<int>(in, end);
}

}  // namespace mocapz
