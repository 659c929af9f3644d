#include "codec/model.hpp"

#include <cmath>

#include "codec/spill.hpp"
#include "mocap/error.hpp"

namespace mocapz::codec {

namespace {
template <typename Q>
void scale_into(const Q* q, std::size_t n, double step, std::vector<float>& out) {
  out.resize(n);
  for (std::size_t i = 0; i < n; ++i) out[i] = static_cast<float>(q[i] * step);
}

}  // namespace

int EncodedMotion::clip_count() const { return static_cast<int>(spilled ? spilled->clusters : cluster.size()); }
bool EncodedMotion::fixups_packed() const {
  return !packed_fixups.empty() || (spilled && spilled->packed_fixup_bytes > 0);
}

void ClusterModel::dequantize(double mean_step_cm, int basis_bits) {
  scale_into(mean_q.data(), mean_q.size(), mean_step_cm, mean);
  scale_into(basis_q.data(), basis_q.size(), std::ldexp(1.0, -(basis_bits - 1)), basis);
  const std::vector<std::int16_t> narrow(basis_q.begin(), basis_q.end());  // within ±2^(basis_bits−1)
  panels = BasisPanels(narrow.data(), static_cast<int>(mean_q.size()), components);
}

void ClusterModel::load_dequantized(const std::int32_t* stored_mean, const std::int16_t* stored_basis, int dimension,
                                    double mean_step_cm, int basis_bits, int stream_version) {
  basis_q.clear();
  if (stream_version >= 3) {
    mean_q.assign(stored_mean, stored_mean + dimension);
    mean.clear();
    basis.clear();
    panels = BasisPanels(stored_basis, dimension, components);
    return;
  }
  mean_q.clear();
  panels = {};
  scale_into(stored_mean, std::size_t(dimension), mean_step_cm, mean);
  scale_into(stored_basis, std::size_t(dimension) * components, std::ldexp(1.0, -(basis_bits - 1)), basis);
}

void ClusterModel::load_panels(const std::int32_t* stored_mean, int dimension, BasisPanels&& basis_panels) {
  basis_q.clear();
  mean.clear();
  basis.clear();
  mean_q.assign(stored_mean, stored_mean + dimension);
  panels = std::move(basis_panels);
}

FixUpDelta::FixUpDelta(const std::vector<std::int32_t>& v) {
  resize(v.size());
  std::copy(v.begin(), v.end(), value_);
}

void FixUpDelta::too_many_dofs() { contract_violated("FixUpDelta::resize", "at most 7 dofs per bone (both parsers refuse more)"); }

int Codebook::marker_count() const { return MarkerLayout(reference, marker_offset_cm).marker_count(); }

}  // namespace mocapz::codec
