// Each motion's clips and fix-ups as one entropy-coded byte stream (entropy.hpp), so
// extracting a motion reads only its own bytes (and its codebook, which the archive keeps as
// plain quantised arrays). These bytes are what the archive stores and what sizes report.
#pragma once
#include <cstdint>
#include <vector>

#include "codec/model.hpp"

namespace mocapz::codec {

// Stream layouts: model.hpp's kLatestStreamVersion. A reader takes the one its archive's
// format_version names.

std::vector<std::uint8_t> write_motion_stream(const EncodedMotion& motion, const Codebook& codebook);
// Fills constants, cluster, anchor_q, coefficients, run_branches, fixups and stream_version; frame_count, skeleton and
// codebook must already be set. Throws std::runtime_error on a corrupt stream.
void read_motion_stream(const std::vector<std::uint8_t>& bytes, const Codebook& codebook, EncodedMotion& motion,
                        int stream_version = kLatestStreamVersion);

// The fix-ups alone coded the same way (to report how many bytes they take).
std::size_t fixup_stream_bytes(const EncodedMotion& motion);

}  // namespace mocapz::codec
