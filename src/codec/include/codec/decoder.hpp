// Decoding one motion (docs/METHOD.md §5): coefficients → clip vector → control points → marker
// trajectories → each bone's rotation from its three markers (Kabsch) → channels on the
// subject's own skeleton (ChannelSolver: local rotations, Euler angles in each bone's dof
// order, fewer dofs projected) → fix-ups. Needs only its codebook and its own record.
#pragma once
#include <vector>

#include "codec/clips.hpp"
#include "codec/model.hpp"

namespace mocapz::codec {

// Markers are turned into channels in runs of this many frames, each run on its own (in
// parallel) and then made continuous with the one before (ChannelSolver::continue_angles).
// Part of what defines the decoded numbers: the encoder's fix-ups are computed against them.
inline constexpr int kDecodeRunFrames = 64;

// Channel values (frame_count × channels) before fix-ups: what the encoder corrects.
std::vector<double> decode_channels(const CodecSettings& settings, const Codebook& codebook,
                                    const EncodedMotion& motion);

// The whole decode, fix-ups included, as a Motion on the subject's skeleton.
Motion decode_motion(const CodecSettings& settings, const Codebook& codebook, const EncodedMotion& motion);

// The dequantised anchor of clip c.
ClipAnchor clip_anchor(const CodecSettings& settings, const EncodedMotion& motion, int clip);

}  // namespace mocapz::codec
