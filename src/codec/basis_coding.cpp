#include "codec/basis_coding.hpp"

#include <array>
#include <limits>

#include "entropy.hpp"
#include "mocap/error.hpp"

namespace mocapz::codec {
namespace {
constexpr int kRowContexts = 4;  // row 0, 1, 2, 3 and later
}  // namespace

std::vector<std::uint8_t> write_basis_stream(const ClusterModel& model, int dimension, int rows_per_clip) {
  const int p = model.components;
  MOCAPZ_EXPECTS(rows_per_clip > 0 && dimension % rows_per_clip == 0, "a dimension of whole rows");
  MOCAPZ_EXPECTS(model.basis_q.size() == std::size_t(p) * dimension && model.basis_shift.size() == std::size_t(p),
                 "a basis and a shift per component");
  const int width = dimension / rows_per_clip;
  RangeEncoder enc;
  std::array<IntegerContext, kRowContexts> ctx;
  for (int j = 0; j < p; ++j) {
    const int shift = model.basis_shift[j];
    const std::int32_t* b = model.basis_q.data() + std::size_t(j) * dimension;
    for (int r = 0; r < rows_per_clip; ++r)
      for (int i = 0; i < width; ++i) {
        const std::int32_t v = b[r * width + i];
        MOCAPZ_EXPECTS(v % (std::int32_t(1) << shift) == 0, "basis entries that are multiples of 2^shift");
        const std::int32_t above = r > 0 ? b[(r - 1) * width + i] >> shift : 0;
        enc.encode_integer(ctx[std::min(r, kRowContexts - 1)], (v >> shift) - above);
      }
  }
  return enc.finish();
}

std::vector<std::int16_t> read_basis_stream(const std::uint8_t* bytes, std::size_t size, int components,
                                            int dimension, int rows_per_clip, const std::uint8_t* shifts,
                                            int basis_bits) {
  MOCAPZ_EXPECTS(rows_per_clip > 0 && dimension % rows_per_clip == 0, "a dimension of whole rows");
  const int width = dimension / rows_per_clip;
  const std::int64_t limit = std::int64_t(1) << (basis_bits - 1);
  RangeDecoder dec(bytes, size);
  std::array<IntegerContext, kRowContexts> ctx;
  std::vector<std::int16_t> out(std::size_t(components) * dimension);
  std::vector<std::int64_t> row(width);  // the previous row's values, unshifted
  for (int j = 0; j < components; ++j) {
    const int shift = shifts[j];
    if (shift >= basis_bits - 1) throw CorruptStreamError("corrupt basis stream: shift out of range");
    std::int16_t* b = out.data() + std::size_t(j) * dimension;
    for (int r = 0; r < rows_per_clip; ++r)
      for (int i = 0; i < width; ++i) {
        const std::int64_t v = (r > 0 ? row[i] : 0) + dec.decode_integer(ctx[std::min(r, kRowContexts - 1)]);
        if (dec.overrun()) throw CorruptStreamError("corrupt basis stream: truncated");
        // |v| < 2^23 per step and at most 64 rows: no overflow before the check.
        const std::int64_t entry = v * (std::int64_t(1) << shift);
        if (entry <= -limit || entry >= limit) throw CorruptStreamError("corrupt basis stream: entry out of range");
        row[i] = v;
        b[r * width + i] = static_cast<std::int16_t>(entry);
      }
  }
  return out;
}

}  // namespace mocapz::codec
