#include "codec/model.hpp"

#include <cmath>

namespace mocapz::codec {

namespace {
template <typename Q>
void scale_into(const Q* q, std::size_t n, double step, std::vector<float>& out) {
  out.resize(n);
  for (std::size_t i = 0; i < n; ++i) out[i] = static_cast<float>(q[i] * step);
}
}  // namespace

void ClusterModel::dequantize(double mean_step_cm, int basis_bits) {
  scale_into(mean_q.data(), mean_q.size(), mean_step_cm, mean);
  scale_into(basis_q.data(), basis_q.size(), std::ldexp(1.0, -(basis_bits - 1)), basis);
}

void ClusterModel::load_dequantized(const std::int32_t* stored_mean, const std::int16_t* stored_basis, int dimension,
                                    double mean_step_cm, int basis_bits) {
  mean_q.clear();
  basis_q.clear();
  scale_into(stored_mean, std::size_t(dimension), mean_step_cm, mean);
  scale_into(stored_basis, std::size_t(dimension) * components, std::ldexp(1.0, -(basis_bits - 1)), basis);
}

int Codebook::marker_count() const { return MarkerLayout(reference, marker_offset_cm).marker_count(); }

}  // namespace mocapz::codec
