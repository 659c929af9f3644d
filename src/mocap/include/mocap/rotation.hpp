// Rotations from Euler channels and back. Two conventions meet here:
//  - ASF/AMC: the listed order is the order rotations are applied about fixed axes, so
//    `rx ry rz` (or axis `XYZ`) is the matrix Rz·Ry·Rx.
//  - BVH: each rotation is about the joint's current axes, R = R_first·R_second·R_third.
// Both reduce to a product of axis rotations in "matrix order" (left to right), which is
// what these functions take. Angles are in degrees.
#pragma once
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <numbers>
#include <span>
#include <vector>

namespace mocapz {

// The one pair of angle conversions (degrees are the model's unit, METHOD.md §2.1).
inline constexpr double kDegPerRad = 180.0 / std::numbers::pi;
inline constexpr double kRadPerDeg = std::numbers::pi / 180.0;

// Where the trigonometry of the conversions below comes from: libm (everything outside the
// decoder, and the decoder of archive formats 1–2, whose numbers it defined) or the portable
// polynomials of mocap/portable_trig.hpp (the decoder of format 3: the same bits on every
// machine, docs/FORMAT.md).
enum class AngleMath { Libm, Portable };
double atan2_with(AngleMath math, double y, double x);  // radians

Eigen::Matrix3d axis_rotation(int axis, double degrees, AngleMath math = AngleMath::Libm);  // axis 0=x 1=y 2=z

// R = R_{axes[0]}(deg[0]) · R_{axes[1]}(deg[1]) · ... (matrix order).
Eigen::Matrix3d euler_to_matrix(std::span<const int> axes, std::span<const double> degrees,
                                AngleMath math = AngleMath::Libm);

// Angles (degrees) with euler_to_matrix(axes, angles) closest to R. Three distinct axes:
// exact inverse (angles in (-180,180], middle in [-90,90]). One or two axes: the
// least-squares projection of R onto rotations of that form (for a bone with fewer dof).
// `hint` (optional, same size as axes) picks the solution branch nearest to it, so a
// decoded track does not jump by 360°.
void matrix_to_euler(const Eigen::Matrix3d& R, std::span<const int> axes, std::span<double> degrees,
                     std::span<const double> hint = {}, AngleMath math = AngleMath::Libm);

// How to write decoded Euler angles nearest to `hint` (e.g. the previous frame's): for three
// distinct axes possibly the other branch (a+180, 180−b, c+180), then whole turns per angle.
// The same rotation either way; what matrix_to_euler does with a hint, reusable on a run of
// frames decoded without one.
struct EulerContinuation {
  bool flip = false;
  double turns[3] = {0, 0, 0};  // whole turns (360°) added to each angle, after the flip
};
// Brings `angle` within 180° of `reference` by whole turns.
inline double nearest_turn(double angle, double reference) {
  const double d = reference - angle;
  return std::abs(d) < 180.0 ? angle : angle + 360.0 * std::round(d / 360.0);
}
// Inline: the decoder runs them for every bone of every frame.
inline EulerContinuation euler_continuation(std::span<const double> degrees, std::span<const double> hint, bool three_distinct) {
  EulerContinuation c;
  const std::size_t n = degrees.size();
  double angle[3] = {0, 0, 0};
  for (std::size_t q = 0; q < n; ++q) angle[q] = degrees[q];
  if (three_distinct && n == 3) {
    // The other branch (a+180, 180-b, c+180) may sit nearer the hint.
    const double alt[3] = {degrees[0] + 180.0, 180.0 - degrees[1], degrees[2] + 180.0};
    double d0 = 0, d1 = 0;
    for (int q = 0; q < 3; ++q) {
      d0 += std::abs(nearest_turn(degrees[q], hint[q]) - hint[q]);
      d1 += std::abs(nearest_turn(alt[q], hint[q]) - hint[q]);
    }
    c.flip = d1 < d0;
    if (c.flip)
      for (int q = 0; q < 3; ++q) angle[q] = alt[q];
  }
  for (std::size_t q = 0; q < n; ++q) {
    const double d = hint[q] - angle[q];
    c.turns[q] = std::abs(d) < 180.0 ? 0.0 : std::round(d / 360.0);  // as nearest_turn
  }
  return c;
}

inline void apply_continuation(const EulerContinuation& c, std::span<double> degrees) {
  if (c.flip && degrees.size() == 3) {
    degrees[0] += 180.0;
    degrees[1] = 180.0 - degrees[1];
    degrees[2] += 180.0;
  }
  for (std::size_t q = 0; q < degrees.size(); ++q)
    if (c.turns[q] != 0.0) degrees[q] += 360.0 * c.turns[q];
}

// R_axis(a) = P + cos a·C + sin a·S: the axis projector P, C = I − P and the cross-product
// matrix S, in parts[0..2] (the two-axis Euler projection's building blocks).
void axis_rotation_parts(int axis, Eigen::Matrix3d parts[3]);

// The angle θ (degrees) minimising ||M - R_axis(θ)||_F: the projection onto one axis.
double project_to_axis(const Eigen::Matrix3d& M, int axis, AngleMath math = AngleMath::Libm);

// The rotation R maximising trace(Rᵀ·M) (the orthogonal polar factor of M, det-corrected):
// what Kabsch needs. Newton iteration with determinant scaling (portable: Frobenius-norm
// scaling) when det(M) > 0 (a few 3×3 inverses), the SVD otherwise.
Eigen::Matrix3d nearest_rotation(const Eigen::Matrix3d& m, AngleMath math = AngleMath::Libm);

// The same maximiser, found from a nearby rotation `q` (e.g. the previous frame's): Newton
// steps on the rotation group (a 3×3 solve each, no inverse, no trigonometry), usually 2–3
// from a frame apart. Updates `q`. Returns false, leaving `q` unusable, when `q` is too far
// for Newton to be safe (the caller then uses nearest_rotation).
bool refine_rotation(const Eigen::Matrix3d& m, Eigen::Quaterniond& q);

// Degrees → the radians value that reads back (× 180/π) to exactly `deg` when one exists
// within a few ulps, else the nearest: what lets `angle rad` files rewrite losslessly.
double deg_to_rad_exact(double deg);

// Axis order string ("XYZ") → axes in matrix order for the ASF convention (reversed).
std::vector<int> asf_axis_order_to_matrix_axes(const std::string& order);

}  // namespace mocapz
