// Format 4's codebook bases as entropy-coded bytes (docs/FORMAT.md "/codebooks"), one stream
// per cluster so a reader decodes only the clusters its motions use.
//
// A basis component j is D entries that are multiples of 2^shift_j (the encoder drops the low
// bits a component of small variance does not need: docs/CODEC.md). They are laid out as
// rows_per_clip rows (the clip's control points or frames) of 3·markers values; a component
// varies smoothly from row to row, so row 0 is coded as it is and every later row as the
// change from the row before, in a static prefix code (Huffman, per context: row 0, or the size
// of the value above) that decodes with one table lookup per entry.
#pragma once
#include <cstdint>
#include <vector>

#include "codec/basis_product.hpp"
#include "codec/model.hpp"

namespace mocapz::codec {

// Format 7 codes component j in stream j mod kBasisStreams, so a reader decodes two entries
// at once, two independent chains of table lookups (formats 4–6: one stream, component after
// component). Two, not four: four streams' bit buffers spill out of the registers, no faster
// than two (the ×5 database's 156-component basis: one stream 1.07 ms, two 0.89;
// docs/PIPELINE.md).
inline constexpr int kBasisStreams = 2;
// Streams a basis of `format_version` has (a reader's argument below).
inline constexpr int basis_streams(std::int64_t format_version) { return format_version >= 7 ? kBasisStreams : 1; }

// The cluster's basis_q (component after component) with its basis_shift, in `streams`
// streams; ContractViolation when an entry is not a multiple of its component's 2^shift.
std::vector<std::uint8_t> write_basis_stream(const ClusterModel& model, int dimension, int rows_per_clip,
                                             int streams = kBasisStreams);

// The entries back (basis_q's layout, in units of 2^-(basis_bits-1)), each checked to lie
// strictly within ±2^(basis_bits-1); CorruptStreamError on a truncated or corrupt stream.
std::vector<std::int16_t> read_basis_stream(const std::uint8_t* bytes, std::size_t size, int components,
                                            int dimension, int rows_per_clip, const std::uint8_t* shifts,
                                            int basis_bits, int streams);
// The same entries straight into the product's panels (the decoder's form: no D × p copy).
BasisPanels read_basis_panels(const std::uint8_t* bytes, std::size_t size, int components, int dimension,
                              int rows_per_clip, const std::uint8_t* shifts, int basis_bits, int streams);

}  // namespace mocapz::codec
