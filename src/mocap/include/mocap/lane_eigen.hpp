// Between Eigen's 3-vectors and 3×3 matrices and their lane forms (mocap/lane_math.hpp): one
// value in every lane, one lane out, one lane in. For the lane code's edges (the FK's and the
// decoder's), inlined into each SIMD target's body.
#pragma once
#include <Eigen/Core>

#include "mocap/lane_math.hpp"

namespace mocapz::lane_math {

inline Vec3<Lanes> broadcast(const Eigen::Vector3d& e) { return {e.x(), e.y(), e.z()}; }
inline Mat3<Lanes> broadcast(const Eigen::Matrix3d& e) {
  Mat3<Lanes> m;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) m.m[r][c] = e(r, c);
  return m;
}
inline Mat3<Lanes> lane_identity() { return broadcast(Eigen::Matrix3d(Eigen::Matrix3d::Identity())); }

inline Eigen::Vector3d lane_of(const Vec3<Lanes>& v, int l) { return {v.x[l], v.y[l], v.z[l]}; }
inline Eigen::Matrix3d lane_of(const Mat3<Lanes>& m, int l) {
  Eigen::Matrix3d e;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) e(r, c) = m.m[r][c][l];
  return e;
}

inline void set_lane(Vec3<Lanes>& v, int l, const Eigen::Vector3d& e) {
  v.x.set(l, e.x()), v.y.set(l, e.y()), v.z.set(l, e.z());
}
inline void set_lane(Mat3<Lanes>& m, int l, const Eigen::Matrix3d& e) {
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) m.m[r][c].set(l, e(r, c));
}

}  // namespace mocapz::lane_math
