// Newton's method for the rotation R maximising tr(Rᵀ·M), from a start q: one template for the
// scalar decoders (T = double: rotation.cpp's refine_rotation) and the lane decoder (T = Lanes:
// src/codec/markers_lanes.cpp), so the two are the same arithmetic by construction.
//
// f(R·exp[w]) = tr(Y) + g·w − ½ wᵀ·B·w + O(|w|³) with Y = Rᵀ·M, g = vee(Y − Yᵀ) and
// B = tr(Y)·I − sym(Y): the Newton step is w = B⁻¹·g, valid while B is positive definite
// (always at the maximum of a full-rank M). The step is applied as the quaternion (1, w/2)
// normalised: a rotation by 2·atan(|w|/2), exact to O(|w|³), so convergence stays quadratic.
#pragma once
#include "mocap/lane_math.hpp"

namespace mocapz {

// Refines q for the lanes in `active` (T = double: a bool); returns the lanes that converged
// (|w| < 1e-3 rad) within 8 steps. A lane stops, not converged, where B is not positive
// definite; q keeps its last step there.
template <class T, class Mask>
Mask refine_rotation_steps(const lane_math::Mat3<T>& m, lane_math::Quat<T>& q, Mask active) {
  using lane_math::Quat;
  Mask ok = T(0.0) > T(0.0);  // none
  for (int iteration = 0; iteration < 8 && any(active); ++iteration) {
    const lane_math::Mat3<T> y = lane_math::transposed_times(lane_math::rotation_matrix(q), m);
    const T t = lane_math::trace(y);
    const T g0 = y(2, 1) - y(1, 2), g1 = y(0, 2) - y(2, 0), g2 = y(1, 0) - y(0, 1);
    // B is symmetric: six entries, and its adjugate (B⁻¹ = adj(B) / det B).
    const T b00 = t - y(0, 0), b11 = t - y(1, 1), b22 = t - y(2, 2);
    const T b01 = -0.5 * (y(0, 1) + y(1, 0)), b02 = -0.5 * (y(0, 2) + y(2, 0)), b12 = -0.5 * (y(1, 2) + y(2, 1));
    const T a00 = b11 * b22 - b12 * b12, a01 = b02 * b12 - b01 * b22, a02 = b01 * b12 - b02 * b11;
    const T a11 = b00 * b22 - b02 * b02, a12 = b01 * b02 - b00 * b12, a22 = b00 * b11 - b01 * b01;
    const T det = b00 * a00 + b01 * a01 + b02 * a02;
    // Positive definite by its leading minors (Sylvester), relative to the scale of M.
    active = active && t > T(0.0) && b00 > 1e-6 * t && a22 > 1e-12 * t * t && det > 1e-18 * t * t * t;
    const T inv = 1.0 / det;
    const T w0 = (a00 * g0 + a01 * g1 + a02 * g2) * inv, w1 = (a01 * g0 + a11 * g1 + a12 * g2) * inv,
            w2 = (a02 * g0 + a12 * g1 + a22 * g2) * inv;
    const Quat<T> next = lane_math::normalized(q * Quat<T>{0.5 * w0, 0.5 * w1, 0.5 * w2, T(1.0)});
    q = {select(active, next.x, q.x), select(active, next.y, q.y), select(active, next.z, q.z),
         select(active, next.w, q.w)};
    // |w| < 1e-3 rad: quadratic convergence leaves ~1e-6 rad, 1e-5 cm on a 12 cm lever (the
    // encoder runs this same code, so its fix-ups see exactly these numbers).
    const Mask done = active && (w0 * w0 + w1 * w1 + w2 * w2 < T(1e-6));
    ok = ok || done;
    active = active && !done;
  }
  return ok;
}

}  // namespace mocapz
