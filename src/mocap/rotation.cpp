#include "mocap/rotation.hpp"

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <Eigen/SVD>
#include <cassert>
#include <cmath>
#include <numbers>

#include "mocap/portable_trig.hpp"
#include "mocap/refine_rotation.hpp"

namespace mocapz {
namespace {

// asin and sin/cos from libm or the portable polynomials (atan2: atan2_with, rotation.hpp).
double asin_of(AngleMath math, double s) { return math == AngleMath::Portable ? portable::asin(s) : std::asin(s); }
void sincos_of_radians(AngleMath math, double radians, double& s, double& c) {
  if (math == AngleMath::Portable) return portable::sincos_degrees(radians * kDegPerRad, s, c);
  s = std::sin(radians);
  c = std::cos(radians);
}

}  // namespace

double atan2_with(AngleMath math, double y, double x) {
  return math == AngleMath::Portable ? portable::atan2(y, x) : std::atan2(y, x);
}

Eigen::Matrix3d axis_rotation(int axis, double degrees, AngleMath math) {
  double c, s;
  if (math == AngleMath::Portable) {
    portable::sincos_degrees(degrees, s, c);
  } else {
    const double r = degrees * kRadPerDeg;
    c = std::cos(r), s = std::sin(r);
  }
  Eigen::Matrix3d m;
  switch (axis) {
    case 0: m << 1, 0, 0, 0, c, -s, 0, s, c; break;
    case 1: m << c, 0, s, 0, 1, 0, -s, 0, c; break;
    default: m << c, -s, 0, s, c, 0, 0, 0, 1; break;
  }
  return m;
}

Eigen::Matrix3d euler_to_matrix(std::span<const int> axes, std::span<const double> degrees, AngleMath math) {
  assert(axes.size() == degrees.size());
  Eigen::Matrix3d m = Eigen::Matrix3d::Identity();
  for (std::size_t i = 0; i < axes.size(); ++i) m = m * axis_rotation(axes[i], degrees[i], math);
  return m;
}

double project_to_axis(const Eigen::Matrix3d& M, int axis, AngleMath math) {
  const int j = (axis + 1) % 3, k = (axis + 2) % 3;
  return atan2_with(math, M(k, j) - M(j, k), M(j, j) + M(k, k)) * kDegPerRad;
}

namespace {
// R = R_i(a)·R_j(b)·R_k(c) with i,j,k distinct.
void decompose_three(const Eigen::Matrix3d& R, int i, int j, int k, double out[3], AngleMath math) {
  const bool cyclic = (j == (i + 1) % 3);
  const double s = cyclic ? 1.0 : -1.0;
  const double sb = std::clamp(s * R(i, k), -1.0, 1.0);
  const double b = asin_of(math, sb);
  double a, c;
  if (std::abs(sb) < 1.0 - 1e-12) {
    a = atan2_with(math, -s * R(j, k), R(k, k));
    c = atan2_with(math, -s * R(i, j), R(i, i));
  } else {
    // Gimbal lock: only a±c is determined; put it all in a.
    c = 0.0;
    a = atan2_with(math, s * R(k, j), R(j, j));
  }
  out[0] = a * kDegPerRad;
  out[1] = b * kDegPerRad;
  out[2] = c * kDegPerRad;
}
}  // namespace

void axis_rotation_parts(int axis, Eigen::Matrix3d parts[3]) {
  parts[0] = Eigen::Matrix3d::Zero();
  parts[0](axis, axis) = 1.0;
  parts[1] = Eigen::Matrix3d::Identity() - parts[0];
  parts[2] = Eigen::Matrix3d::Zero();
  const int j1 = (axis + 1) % 3, k1 = (axis + 2) % 3;
  parts[2](k1, j1) = 1.0;
  parts[2](j1, k1) = -1.0;
}

namespace {
// The angles (a, b), degrees, maximising tr((R_i(a)·R_j(b))ᵀ·M), i ≠ j, by Newton from
// (a, b). With u(a) = (1, cos a, sin a) and R_i(a) = P_i + cos a·C_i + sin a·S_i (P the
// axis projector, C = I − P, S the cross-product matrix), the objective is u(a)ᵀ·K·u(b)
// with K_pq = ⟨A_p, M·B_qᵀ⟩: 9 numbers, then each step is two sin/cos pairs. Returns false
// if the Hessian is not negative definite or it does not converge (the caller falls back).
bool project_to_two_axes(const Eigen::Matrix3d& M, int i, int j, double& a_deg, double& b_deg, AngleMath math) {
  Eigen::Matrix3d A[3], B[3];
  axis_rotation_parts(i, A);
  axis_rotation_parts(j, B);
  Eigen::Matrix3d K;
  for (int q = 0; q < 3; ++q) {
    const Eigen::Matrix3d mb = M * B[q].transpose();
    for (int p = 0; p < 3; ++p) K(p, q) = A[p].cwiseProduct(mb).sum();
  }
  double a = a_deg * kRadPerDeg, b = b_deg * kRadPerDeg;
  for (int iteration = 0; iteration < 12; ++iteration) {
    double ca, sa, cb, sb;
    sincos_of_radians(math, a, sa, ca);
    sincos_of_radians(math, b, sb, cb);
    const Eigen::Vector3d u(1, ca, sa), du(0, -sa, ca), ddu(0, -ca, -sa);
    const Eigen::Vector3d v(1, cb, sb), dv(0, -sb, cb), ddv(0, -cb, -sb);
    const Eigen::Vector3d kv = K * v, kdv = K * dv;
    const double ga = du.dot(kv), gb = u.dot(kdv);
    const double haa = ddu.dot(kv), hbb = u.dot(K * ddv), hab = du.dot(kdv);
    const double det = haa * hbb - hab * hab;
    if (!(haa < 0) || !(det > 0)) return false;
    // δ = −H⁻¹·g
    const double da = -(hbb * ga - hab * gb) / det, db = -(haa * gb - hab * ga) / det;
    a += da;
    b += db;
    if (da * da + db * db < 1e-20) {  // radians²
      a_deg = a * kDegPerRad;
      b_deg = b * kDegPerRad;
      return true;
    }
  }
  return false;
}
}  // namespace

void matrix_to_euler(const Eigen::Matrix3d& R, std::span<const int> axes, std::span<double> degrees,
                     std::span<const double> hint, AngleMath math) {
  assert(axes.size() == degrees.size());
  const std::size_t n = axes.size();
  if (n == 0) return;
  if (n == 1) {
    degrees[0] = project_to_axis(R, axes[0], math);
  } else if (n == 3 && axes[0] != axes[1] && axes[1] != axes[2] && axes[0] != axes[2]) {
    double a[3];
    decompose_three(R, axes[0], axes[1], axes[2], a, math);
    for (int q = 0; q < 3; ++q) degrees[q] = a[q];
    if (!hint.empty()) apply_continuation(euler_continuation(degrees, hint, true), degrees);
    return;
  } else {
    // Two axes (or a repeated axis): alternate closed-form one-axis projections, each the
    // exact minimiser given the others (block coordinate descent; converges in a few steps).
    std::vector<double> angle(n, 0.0);
    if (n == 2 && axes[0] != axes[1]) {
      // Start from the exact three-axis decomposition with the missing axis last, then
      // Newton; coordinate descent only if Newton does not settle.
      double a[3];
      decompose_three(R, axes[0], axes[1], 3 - axes[0] - axes[1], a, math);
      if (project_to_two_axes(R, axes[0], axes[1], a[0], a[1], math)) {
        degrees[0] = a[0];
        degrees[1] = a[1];
        if (!hint.empty())
          for (std::size_t q = 0; q < n; ++q) degrees[q] = nearest_turn(degrees[q], hint[q]);
        return;
      }
      angle[0] = a[0];
      angle[1] = a[1];
    } else if (!hint.empty()) {
      for (std::size_t q = 0; q < n; ++q) angle[q] = hint[q];
    }
    for (int iteration = 0; iteration < 8; ++iteration) {
      double moved = 0;
      for (std::size_t q = 0; q < n; ++q) {
        Eigen::Matrix3d left = Eigen::Matrix3d::Identity(), right = Eigen::Matrix3d::Identity();
        for (std::size_t p = 0; p < q; ++p) left = left * axis_rotation(axes[p], angle[p], math);
        for (std::size_t p = q + 1; p < n; ++p) right = right * axis_rotation(axes[p], angle[p], math);
        const double updated = project_to_axis(left.transpose() * R * right.transpose(), axes[q], math);
        moved = std::max(moved, std::abs(updated - angle[q]));
        angle[q] = updated;
      }
      if (moved < 1e-10) break;  // degrees: converged
    }
    for (std::size_t q = 0; q < n; ++q) degrees[q] = angle[q];
  }
  if (!hint.empty())
    for (std::size_t q = 0; q < n; ++q) degrees[q] = nearest_turn(degrees[q], hint[q]);
}

Eigen::Matrix3d nearest_rotation(const Eigen::Matrix3d& m, AngleMath math) {
  const double scale = m.norm();
  if (scale > 0 && m.determinant() > 1e-9 * scale * scale * scale) {
    Eigen::Matrix3d x = m / scale;
    for (int iteration = 0; iteration < 30; ++iteration) {
      // Determinant scaling speeds the first steps; near convergence it is 1 anyway.
      // Portable: Higham's Frobenius-norm scaling instead (a square root, not libm's cbrt).
      const Eigen::Matrix3d inverse_t = x.inverse().transpose();
      const double gamma = iteration >= 4                  ? 1.0
                           : math == AngleMath::Portable ? std::sqrt(std::sqrt(inverse_t.squaredNorm() / x.squaredNorm()))
                                                          : std::cbrt(1.0 / std::abs(x.determinant()));
      const Eigen::Matrix3d next = 0.5 * (gamma * x + inverse_t / gamma);
      const double change = (next - x).squaredNorm();
      x = next;
      if (change < 1e-20) break;  // quadratic convergence: x is now exact to ~1e-20
    }
    return x;
  }
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(m, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d fix = Eigen::Matrix3d::Identity();
  fix(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0 ? -1.0 : 1.0;
  return svd.matrixU() * fix * svd.matrixV().transpose();
}

bool refine_rotation(const Eigen::Matrix3d& m, Eigen::Quaterniond& q) {
  lane_math::Mat3<double> lm;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) lm(r, c) = m(r, c);
  lane_math::Quat<double> lq{q.x(), q.y(), q.z(), q.w()};
  const bool converged = refine_rotation_steps(lm, lq, true);
  q = Eigen::Quaterniond(lq.w, lq.x, lq.y, lq.z);
  return converged;
}

double deg_to_rad_exact(double deg) {
  if (!std::isfinite(deg)) return deg;
  double r = deg * kRadPerDeg;
  if (r * kDegPerRad == deg) return r;
  double up = r, down = r;
  for (int i = 0; i < 8; ++i) {
    up = std::nextafter(up, INFINITY);
    if (up * kDegPerRad == deg) return up;
    down = std::nextafter(down, -INFINITY);
    if (down * kDegPerRad == deg) return down;
  }
  return r;
}

std::vector<int> asf_axis_order_to_matrix_axes(const std::string& order) {
  std::vector<int> axes;
  for (auto it = order.rbegin(); it != order.rend(); ++it) {
    const char c = static_cast<char>(*it | 0x20);
    axes.push_back(c == 'x' ? 0 : c == 'y' ? 1 : 2);
  }
  return axes;
}

}  // namespace mocapz
