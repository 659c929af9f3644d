// What both decoders (decoder.cpp: format 3; decoder_tracked.cpp: formats 1–2) need of a
// motion before decoding it, checked once: its marker layout and where each clip's
// coefficients start. A corrupt record throws CorruptStreamError here, not mid-decode.
#pragma once
#include <cstddef>
#include <vector>

#include "codec/markers.hpp"
#include "codec/model.hpp"
#include "codec/settings.hpp"

namespace mocapz::codec {

struct DecodeShape {
  MarkerLayout layout;
  int markers = 0, frames = 0, clips = 0, channels = 0;
  std::vector<std::size_t> first_coefficient;  // per clip, and one past the last
  std::vector<char> mean_only;                 // per clip: every coefficient 0 (its cluster's mean clip)
  // Format 5 (decoder.cpp, docs/FORMAT.md): the frame two mean-only clips share is the later
  // clip's alone (not their average), and, when a bone can take a rigid move alone, a
  // frame only a mean-only clip covers takes its cluster's mean clip, solved once, with the
  // rigid bone (the root, or the hips under a dummy root) solved again under the clip's anchor.
  bool later_clip_at_mean_joins = false;
  int rigid_bone = -1;  // format 5's MarkerLayout::rigid_bone (−1: no reuse)
  bool reuses_mean_clips() const { return rigid_bone >= 0; }
};
DecodeShape decode_shape(const Codebook& codebook, const EncodedMotion& motion, SolveRules rules);

// Formats 1–2 (SolveRules::Tracked): the whole motion, exactly as those versions decoded it.
std::vector<double> decode_tracked_channels(const CodecSettings& settings, const Codebook& codebook,
                                            const EncodedMotion& motion, const DecodeShape& shape);

}  // namespace mocapz::codec
