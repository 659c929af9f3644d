#include "codec/model.hpp"

#include <cmath>

namespace mocapz::codec {

namespace {
template <typename Q>
void scale_into(const Q* q, std::size_t n, double step, std::vector<float>& out) {
  out.resize(n);
  for (std::size_t i = 0; i < n; ++i) out[i] = static_cast<float>(q[i] * step);
}

// The column-major D × p basis `q` dequantised into panels (model.hpp).
template <typename Q>
void scale_into_panels(const Q* q, std::size_t D, int p, double step, std::vector<float>& out) {
  constexpr int R = ClusterModel::kPanelRows;
  const std::size_t panels = (D + R - 1) / R;
  out.assign(panels * p * R, 0.0f);
  for (int j = 0; j < p; ++j)
    for (std::size_t d = 0; d < D; ++d)
      out[(d / R * p + j) * R + d % R] = static_cast<float>(q[std::size_t(j) * D + d] * step);
}

template <typename Q>
void scale_basis(const Q* q, std::size_t D, int p, double step, int stream_version, ClusterModel& m) {
  if (stream_version >= 3) {
    m.basis.clear();
    scale_into_panels(q, D, p, step, m.panels);
  } else {
    m.panels.clear();
    scale_into(q, D * p, step, m.basis);
  }
}
}  // namespace

void ClusterModel::dequantize(double mean_step_cm, int basis_bits) {
  const double step = std::ldexp(1.0, -(basis_bits - 1));
  scale_into(mean_q.data(), mean_q.size(), mean_step_cm, mean);
  scale_into(basis_q.data(), basis_q.size(), step, basis);
  scale_into_panels(basis_q.data(), mean_q.size(), components, step, panels);
}

void ClusterModel::load_dequantized(const std::int32_t* stored_mean, const std::int16_t* stored_basis, int dimension,
                                    double mean_step_cm, int basis_bits, int stream_version) {
  mean_q.clear();
  basis_q.clear();
  scale_into(stored_mean, std::size_t(dimension), mean_step_cm, mean);
  scale_basis(stored_basis, std::size_t(dimension), components, std::ldexp(1.0, -(basis_bits - 1)), stream_version,
              *this);
}

int Codebook::marker_count() const { return MarkerLayout(reference, marker_offset_cm).marker_count(); }

}  // namespace mocapz::codec
