// The codec's byte streams: a codebook and each motion's clips and fix-ups, entropy coded
// (entropy.hpp). One stream per motion, so extracting a motion reads only its own bytes
// and its codebook. These bytes are what the archive stores and what sizes report.
#pragma once
#include <cstdint>
#include <vector>

#include "codec/model.hpp"

namespace mocapz::codec {

std::vector<std::uint8_t> write_codebook_stream(const Codebook& codebook);
// Fills codebook.clusters (the other fields must already be set: they come from the
// archive's attributes). Throws std::runtime_error on a corrupt stream.
void read_codebook_stream(const std::vector<std::uint8_t>& bytes, int cluster_count, Codebook& codebook);

std::vector<std::uint8_t> write_motion_stream(const EncodedMotion& motion, const Codebook& codebook);
// Fills cluster, anchor_q, coefficients and fixups; frame_count, skeleton and codebook
// must already be set. Throws std::runtime_error on a corrupt stream.
void read_motion_stream(const std::vector<std::uint8_t>& bytes, const Codebook& codebook, EncodedMotion& motion);

// The fix-ups alone coded the same way (to report how many bytes they take).
std::size_t fixup_stream_bytes(const EncodedMotion& motion);

}  // namespace mocapz::codec
