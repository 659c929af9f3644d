// Cubic Bezier least-squares fit of a clip's trajectories (docs/METHOD.md §4.3): with the Bernstein
// matrix B (frames × 4) at t_i = i/(frames−1), control points = (BᵀB)⁻¹Bᵀ·X — one small
// precomputed matrix per clip length, applied to every marker coordinate at once.
#pragma once
#include <Eigen/Core>

namespace mocapz::codec {

// B: frames × 4 Bernstein values at t_i = i/(frames−1) (frames >= 4): all a decoder needs.
Eigen::MatrixXd bernstein_matrix(int frames);

class BezierFit {
 public:
  explicit BezierFit(int frames);  // frames >= 4 (a cubic needs four samples)

  int frames() const { return static_cast<int>(basis_.rows()); }
  // X: frames × columns (one column per coordinate) → 4 × columns control points.
  Eigen::MatrixXd fit(const Eigen::MatrixXd& samples) const { return pseudo_inverse_ * samples; }
  // 4 × columns control points → frames × columns samples.
  Eigen::MatrixXd evaluate(const Eigen::MatrixXd& control) const { return basis_ * control; }
  const Eigen::MatrixXd& basis() const { return basis_; }

 private:
  Eigen::MatrixXd basis_;           // frames × 4 Bernstein values
  Eigen::MatrixXd pseudo_inverse_;  // 4 × frames
};

}  // namespace mocapz::codec
