// The format-3 decoder's basis product in integers (docs/FORMAT.md): a clip vector is
// mean + scale · Σⱼ basis_qⱼ · coefficient_qⱼ with the sum taken exactly, so no SIMD width,
// order or instruction set can change a bit. The int16 basis is multiplied as stored (no
// float copy: half the memory a float basis takes), two components per multiply-add
// (pmaddwd), in panels of kPanelRows rows.
#pragma once
#include <cstdint>
#include <vector>

#include "mocap/simd_target.hpp"

namespace mocapz::codec {

// The SIMD targets (mocap/simd_target.hpp), named here too: the product was their first user.
using mocapz::active_simd_target;
using mocapz::available_simd_targets;
using mocapz::best_simd_target;
using mocapz::ForcedSimdTarget;
using mocapz::has_avx2;
using mocapz::simd_target_name;
using mocapz::SimdTarget;

class BasisPanels {
 public:
  static constexpr int kPanelRows = 8;
  BasisPanels() = default;
  // `basis_q`: D × p int16 values, column after column.
  BasisPanels(const std::int16_t* basis_q, int dimension, int components);
  // Every entry 0, then entry (d, j) written at entries()[offset(d, j)] and the panels
  // finished by found_largest(), or set_largest() by a reader that saw every entry as it
  // decoded them. The offset is the column's, offset(d, 0), plus the component's, offset(0, j).
  BasisPanels(int dimension, int components);
  std::size_t offset(int d, int j) const {
    return ((std::size_t(d / kPanelRows) * pairs_ + j / 2) * kPanelRows + d % kPanelRows) * 2 + j % 2;
  }
  std::int16_t* entries() { return data_.data(); }
  void found_largest();  // max |entry| of entries(), after writing there
  void set_largest(int largest) { largest_ = largest; }  // the same, known
  int dimension() const { return dimension_; }
  int components() const { return components_; }
  std::size_t bytes() const { return data_.size() * sizeof(std::int16_t); }

  // out[c][d] = Σⱼ basis_q[d][j] · coefficients[c][j] for `count` ≤ 4 clips, exactly (int64
  // where int32 could overflow). `scratch` is reused from call to call (no allocation per clip).
  void multiply(const std::int32_t* const* coefficients, int count, std::int64_t* const* out,
                std::vector<std::int32_t>& scratch) const;

 private:
  int dimension_ = 0, components_ = 0, pairs_ = 0;
  int largest_ = 0;                  // max |basis_q|
  std::vector<std::int16_t> data_;   // per panel, per component pair, per row: (b[2k], b[2k+1])
};

}  // namespace mocapz::codec
