// 3-vectors, 3×3 matrices and quaternions over T = double or Lanes (mocap/lanes.hpp), with
// every sum in exactly the order Eigen 3.4 evaluates it on x86-64's baseline (SSE2), which is
// what the scalar decoder of format 3 computes (docs/FORMAT.md). Written out so the lane
// decoder reproduces those bits, and so the numbers do not depend on how a given Eigen build
// vectorises (tests/test_lane_math.cpp holds each function to Eigen's bits).
//
// The orders: a matrix product's rows 0 and 1 are summed left to right (a packet of two rows),
// row 2 as a0 + (a1 + a2) (Eigen's scalar reduction halves); a product with the left factor
// transposed, a dot product and a squared norm left to right; a trace d0 + (d1 + d2); a
// quaternion's squared norm (x² + z²) + (y² + w²); a 3×3 elementwise product's sum as
// sum_of_products says.
#pragma once
#include "mocap/lanes.hpp"

namespace mocapz::lane_math {

template <class T>
struct Vec3 {
  T x, y, z;
  T& operator[](int i) { return i == 0 ? x : i == 1 ? y : z; }
  const T& operator[](int i) const { return i == 0 ? x : i == 1 ? y : z; }
};
template <class T>
struct Mat3 {
  T m[3][3];  // [row][column]
  T& operator()(int r, int c) { return m[r][c]; }
  const T& operator()(int r, int c) const { return m[r][c]; }
};
template <class T>
struct Quat {
  T x, y, z, w;
};

template <class T>
inline Vec3<T> operator+(const Vec3<T>& a, const Vec3<T>& b) {
  return {a.x + b.x, a.y + b.y, a.z + b.z};
}
template <class T>
inline Vec3<T> operator-(const Vec3<T>& a, const Vec3<T>& b) {
  return {a.x - b.x, a.y - b.y, a.z - b.z};
}
template <class T>
inline Vec3<T> operator*(const Vec3<T>& a, T s) {
  return {a.x * s, a.y * s, a.z * s};
}
template <class T>
inline Vec3<T> operator*(T s, const Vec3<T>& a) {
  return {s * a.x, s * a.y, s * a.z};
}
template <class T>
inline Vec3<T> operator/(const Vec3<T>& a, T s) {
  return {a.x / s, a.y / s, a.z / s};
}
template <class T>
inline T dot(const Vec3<T>& a, const Vec3<T>& b) {
  return (a.x * b.x + a.y * b.y) + a.z * b.z;
}
template <class T>
inline T squared_norm(const Vec3<T>& a) {
  return (a.x * a.x + a.y * a.y) + a.z * a.z;
}
template <class T>
inline Vec3<T> cross(const Vec3<T>& a, const Vec3<T>& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}

// Row r of A times the column (b0, b1, b2), in Eigen's order for row r.
template <class T>
inline T row_sum(int r, const T& p0, const T& p1, const T& p2) {
  return r < 2 ? (p0 + p1) + p2 : p0 + (p1 + p2);
}

// A·B, A·v, Aᵀ·B, Aᵀ·v, A·Bᵀ.
template <class T>
inline Mat3<T> operator*(const Mat3<T>& a, const Mat3<T>& b) {
  Mat3<T> c;
  for (int r = 0; r < 3; ++r)
    for (int k = 0; k < 3; ++k) c.m[r][k] = row_sum(r, a.m[r][0] * b.m[0][k], a.m[r][1] * b.m[1][k], a.m[r][2] * b.m[2][k]);
  return c;
}
template <class T>
inline Vec3<T> operator*(const Mat3<T>& a, const Vec3<T>& v) {
  Vec3<T> c;
  for (int r = 0; r < 3; ++r) c[r] = row_sum(r, a.m[r][0] * v.x, a.m[r][1] * v.y, a.m[r][2] * v.z);
  return c;
}
template <class T>
inline Mat3<T> transposed_times(const Mat3<T>& a, const Mat3<T>& b) {
  Mat3<T> c;
  for (int r = 0; r < 3; ++r)
    for (int k = 0; k < 3; ++k) c.m[r][k] = (a.m[0][r] * b.m[0][k] + a.m[1][r] * b.m[1][k]) + a.m[2][r] * b.m[2][k];
  return c;
}
template <class T>
inline Vec3<T> transposed_times(const Mat3<T>& a, const Vec3<T>& v) {
  Vec3<T> c;
  for (int r = 0; r < 3; ++r) c[r] = (a.m[0][r] * v.x + a.m[1][r] * v.y) + a.m[2][r] * v.z;
  return c;
}
template <class T>
inline Mat3<T> times_transposed(const Mat3<T>& a, const Mat3<T>& b) {
  Mat3<T> c;
  for (int r = 0; r < 3; ++r)
    for (int k = 0; k < 3; ++k) c.m[r][k] = row_sum(r, a.m[r][0] * b.m[k][0], a.m[r][1] * b.m[k][1], a.m[r][2] * b.m[k][2]);
  return c;
}
// Σ a_ij·b_ij (Eigen's cwiseProduct().sum(): packets of two over the column-major storage,
// halves summed pairwise, the ninth entry last).
template <class T>
inline T sum_of_products(const Mat3<T>& a, const Mat3<T>& b) {
  T x[9];
  for (int c = 0; c < 3; ++c)
    for (int r = 0; r < 3; ++r) x[3 * c + r] = a.m[r][c] * b.m[r][c];
  return (((x[0] + x[2]) + (x[4] + x[6])) + ((x[1] + x[3]) + (x[5] + x[7]))) + x[8];
}
template <class T>
inline T trace(const Mat3<T>& a) {
  return a.m[0][0] + (a.m[1][1] + a.m[2][2]);
}

// Quaternion product (Eigen's SSE2 kernel, Geometry_SIMD.h), normalisation (divided by the
// square root of the squared norm), rotation matrix (Eigen's toRotationMatrix).
template <class T>
inline Quat<T> operator*(const Quat<T>& a, const Quat<T>& b) {
  return {(a.w * b.x + a.y * b.z) - (a.z * b.y - a.x * b.w), (a.w * b.y + a.y * b.w) + (a.z * b.x - a.x * b.z),
          (a.w * b.z - a.y * b.x) + (a.z * b.w + a.x * b.y), (a.w * b.w - a.y * b.y) - (a.z * b.z + a.x * b.x)};
}
template <class T>
inline Quat<T> normalized(const Quat<T>& q) {
  const T n = sqrt((q.x * q.x + q.z * q.z) + (q.y * q.y + q.w * q.w));
  return {q.x / n, q.y / n, q.z / n, q.w / n};
}
template <class T>
inline Mat3<T> rotation_matrix(const Quat<T>& q) {
  const T tx = 2.0 * q.x, ty = 2.0 * q.y, tz = 2.0 * q.z;
  const T twx = tx * q.w, twy = ty * q.w, twz = tz * q.w;
  const T txx = tx * q.x, txy = ty * q.x, txz = tz * q.x;
  const T tyy = ty * q.y, tyz = tz * q.y, tzz = tz * q.z;
  Mat3<T> r;
  r.m[0][0] = 1.0 - (tyy + tzz), r.m[0][1] = txy - twz, r.m[0][2] = txz + twy;
  r.m[1][0] = txy + twz, r.m[1][1] = 1.0 - (txx + tzz), r.m[1][2] = tyz - twx;
  r.m[2][0] = txz - twy, r.m[2][1] = tyz + twx, r.m[2][2] = 1.0 - (txx + tyy);
  return r;
}

// Eigen's quaternion of a rotation matrix: from the trace when it is positive, else from the
// largest diagonal entry (every lane takes its own case).
template <class T>
inline Quat<T> quaternion_of(const Mat3<T>& m) {
  const T t = trace(m);
  const auto by_trace = t > T(0.0);
  // i = the largest diagonal entry's index (first wins a tie, as Eigen's comparisons do).
  const auto i1 = m.m[1][1] > m.m[0][0];
  const T dii = select(i1, m.m[1][1], m.m[0][0]);
  const auto i2 = m.m[2][2] > dii;
  const auto use1 = i1 && !i2, use0 = !i1 && !i2;
  T s = sqrt(select(by_trace, t, T(0.0)) + 1.0);
  const T w = 0.5 * s;
  s = 0.5 / s;
  const Quat<T> from_trace{(m.m[2][1] - m.m[1][2]) * s, (m.m[0][2] - m.m[2][0]) * s, (m.m[1][0] - m.m[0][1]) * s, w};
  if (!any(!by_trace)) return from_trace;
  Quat<T> cases[3];
  for (int i = 0; i < 3; ++i) {
    const int j = (i + 1) % 3, k = (j + 1) % 3;
    T s = sqrt(m.m[i][i] - m.m[j][j] - m.m[k][k] + 1.0);
    T c[3];
    c[i] = 0.5 * s;
    s = 0.5 / s;
    const T w = (m.m[k][j] - m.m[j][k]) * s;
    c[j] = (m.m[j][i] + m.m[i][j]) * s;
    c[k] = (m.m[k][i] + m.m[i][k]) * s;
    cases[i] = {c[0], c[1], c[2], w};
  }
  auto pick = [&](T Quat<T>::*part) {
    return select(by_trace, from_trace.*part, select(use0, cases[0].*part, select(use1, cases[1].*part, cases[2].*part)));
  };
  return {pick(&Quat<T>::x), pick(&Quat<T>::y), pick(&Quat<T>::z), pick(&Quat<T>::w)};
}

}  // namespace mocapz::lane_math
