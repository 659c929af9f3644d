#include "codec/model.hpp"

#include <cmath>

namespace mocapz::codec {

void ClusterModel::dequantize(double mean_step_cm, int basis_bits) {
  const double basis_step = std::ldexp(1.0, -(basis_bits - 1));
  mean.resize(mean_q.size());
  for (std::size_t i = 0; i < mean_q.size(); ++i) mean[i] = static_cast<float>(mean_q[i] * mean_step_cm);
  basis.resize(basis_q.size());
  for (std::size_t i = 0; i < basis_q.size(); ++i) basis[i] = static_cast<float>(basis_q[i] * basis_step);
}

int Codebook::marker_count() const { return MarkerLayout(reference, marker_offset_cm).marker_count(); }

}  // namespace mocapz::codec
