// Each motion's clips and fix-ups as one entropy-coded byte stream (entropy.hpp), so
// extracting a motion reads only its own bytes (and its codebook, which the archive keeps as
// plain quantised arrays). These bytes are what the archive stores and what sizes report.
#pragma once
#include <cstdint>
#include <vector>

#include "codec/decoder.hpp"
#include "codec/model.hpp"

namespace mocapz::codec {

// Stream layouts: model.hpp's kLatestStreamVersion. A reader takes the one its archive's
// format_version names.

std::vector<std::uint8_t> write_motion_stream(const EncodedMotion& motion, const Codebook& codebook);
// How read_motion_stream leaves the fix-ups: as records (`fixups`), or (Coded, stream 6; other
// streams read records) their segments checked and kept as coded bytes
// (EncodedMotion::coded_fixups) for decode_motion to apply one at a time.
enum class FixupReading { Records, Coded };
// Fills constants, cluster, anchor_q, coefficients, run_branches, fixups and stream_version; frame_count, skeleton and
// codebook must already be set. Throws std::runtime_error on a corrupt stream. With `window`
// (streams 5–6), only the fix-up segments that hold frames of it are read: `fixups` then holds
// theirs alone (a superset of the window's).
void read_motion_stream(const std::vector<std::uint8_t>& bytes, const Codebook& codebook, EncodedMotion& motion,
                        int stream_version = kLatestStreamVersion, const FrameWindow* window = nullptr,
                        FixupReading fixups = FixupReading::Records);
// A motion's coded fix-ups (read with FixupReading::Coded) added to its decoded channels:
// frames [first_frame, first_frame + frame_count) in `values`, `steps` per channel; only the
// segments that hold them are read. CorruptStreamError on corrupt bytes.
void apply_coded_fixups(const Codebook& codebook, const EncodedMotion& motion, const std::vector<double>& steps,
                        double* values, int first_frame, int frame_count);

// Streams 5 and 6: the fix-ups are coded in segments of kFixupSegmentFrames frames, each on
// its own (its own range coder, probabilities starting from the codebook's priors, no
// prediction from the segment before), so a frame window reads only its segments
// (docs/FORMAT.md). Stream 6 codes them as symbols of adaptive distributions (fixup_coding.hpp).
inline constexpr int kFixupSegmentFrames = 1024;
// The priors of a topology's stream-6 fix-up distributions, learnt by an encoder that counts
// each motion as it finishes: per symbol of every distribution how often it was coded,
// summed over the topology's motions; the priors are each distribution's cumulative shares
// (docs/FORMAT.md). Deterministic: integer counts, added in any order.
struct FixupSymbolCounts {
  std::vector<std::uint64_t> counts;
  void add(const FixupSymbolCounts& other);  // integer sums: any order, the same counts
};
FixupSymbolCounts count_fixup_symbols(const EncodedMotion& motion);  // packed or not
std::vector<std::uint16_t> fixup_priors_from(const Skeleton& skeleton, const FixupSymbolCounts& counts);
// Whether `priors` are a codebook's fix-up priors for `skeleton` in that stream version (5:
// one P(0) per binary decision in steps of 16; 6: fixup_coding.hpp's).
bool valid_fixup_priors(const Skeleton& skeleton, const std::vector<std::uint16_t>& priors, int stream_version);
// Stream 6's priors as an archive stores them (each one's step up from the one before in its
// distribution: docs/FORMAT.md) and back; false for values no encoder stores.
std::vector<std::int16_t> stored_fixup_priors(const Skeleton& skeleton, const std::vector<std::uint16_t>& priors);
bool fixup_priors_from_stored(const Skeleton& skeleton, const std::vector<std::int16_t>& stored,
                              std::vector<std::uint16_t>& priors);

// A finished motion's fix-ups packed in place: coded as the stream's segments are (format
// 6's walk, even odds, one coder for all), so an encoder holds a few bytes a frame instead
// of a record per fixed bone until the priors are known and the stream is written
// (docs/PIPELINE.md). Every reader of an EncodedMotion takes either form through fixups_of:
// the motion's own records, or the packed ones read into `storage`.
void pack_fixups(EncodedMotion& motion);
const std::vector<FixUp>& fixups_of(const EncodedMotion& motion, std::vector<FixUp>& storage);
// The fix-ups alone coded the same way (to report how many bytes they take).
std::size_t fixup_stream_bytes(const EncodedMotion& motion, const Codebook& codebook);

}  // namespace mocapz::codec
