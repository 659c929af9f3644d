#include "bezier.hpp"

#include <Eigen/Cholesky>
#include <stdexcept>

#include "mocap/error.hpp"

namespace mocapz::codec {

Eigen::MatrixXd bernstein_matrix(int frames) {
  MOCAPZ_EXPECTS(frames >= 4, "a cubic Bezier fit of at least 4 frames");
  Eigen::MatrixXd basis(frames, 4);
  for (int i = 0; i < frames; ++i) {
    const double t = static_cast<double>(i) / (frames - 1), u = 1.0 - t;
    basis(i, 0) = u * u * u;
    basis(i, 1) = 3 * u * u * t;
    basis(i, 2) = 3 * u * t * t;
    basis(i, 3) = t * t * t;
  }
  return basis;
}

BezierFit::BezierFit(int frames) : basis_(bernstein_matrix(frames)) {
  // (BᵀB)⁻¹Bᵀ through a Cholesky solve: BᵀB is 4×4 and well conditioned for frames >= 4.
  const Eigen::Matrix4d gram = basis_.transpose() * basis_;
  pseudo_inverse_ = gram.llt().solve(basis_.transpose());
}

}  // namespace mocapz::codec
