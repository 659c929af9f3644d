// Decoding one motion (docs/METHOD.md §5): coefficients → clip vector → control points → marker
// trajectories → each bone's rotation from its three markers (Kabsch) → channels on the
// subject's own skeleton (ChannelSolver: local rotations, Euler angles in each bone's dof
// order, fewer dofs projected) → fix-ups. Needs only its codebook and its own record.
#pragma once
#include <cstddef>
#include <cstdint>
#include <vector>

#include "codec/clips.hpp"
#include "codec/model.hpp"

namespace mocapz::codec {

// Markers are turned into channels in runs of this many frames, each run on its own (in
// parallel). Format 3: each run then takes its stored branch (EncodedMotion::run_branches), so
// any run decodes without the others; formats 1–2: each run is made continuous with the one
// before (ChannelSolver::continue_angles). Part of what defines the decoded numbers: the
// encoder's fix-ups are computed against them.
inline constexpr int kDecodeRunFrames = 64;
// The most whole turns a run branch adds to an angle (streams check it on reading).
inline constexpr double kMaxRunTurns = 1e9;

// Frames [first, first + count) of a motion.
struct FrameWindow {
  int first = 0;
  int count = 0;
};

// How many threads `units` of work outside TBB's should run on (at least `per_part` units
// each: mocap/side_threads.hpp side_parts): 1 inside TBB's work (a TBB task, or a thread that
// has run TBB work: there the parallelism comes from TBB) or when `--threads 1` allows one.
int parts_outside_tbb(long long units, long long per_part);

// How many of `values` are NaN or ±infinity (damage the stream checks cannot see, e.g. a
// skeleton scaled to nothing, can decode to them).
std::size_t count_non_finite(const std::vector<double>& values);

// Channel values (frame_count × channels) before fix-ups: what the encoder corrects.
std::vector<double> decode_channels(const CodecSettings& settings, const Codebook& codebook,
                                    const EncodedMotion& motion);
// The same numbers for a window only (window.count × channels): format 3 decodes only the
// runs that hold it, formats 1–2 the whole motion.
std::vector<double> decode_channels(const CodecSettings& settings, const Codebook& codebook, const EncodedMotion& motion,
                                    FrameWindow window);
// The encoder's decode (stream version 3 on): chooses motion.run_branches — the first run's
// branch nearest to `original`'s first frame, every other run's continuing the run before, so
// the decoded angles are continuous as if decoded in one piece — and returns what
// decode_channels will then return.
std::vector<double> decode_channels_choosing_branches(const CodecSettings& settings, const Codebook& codebook,
                                                      EncodedMotion& motion, const Motion& original);

// The whole decode, fix-ups included, as a Motion on the subject's skeleton; or a window of it
// (frame numbers continue from the motion's).
Motion decode_motion(const CodecSettings& settings, const Codebook& codebook, const EncodedMotion& motion);
Motion decode_motion(const CodecSettings& settings, const Codebook& codebook, const EncodedMotion& motion,
                     FrameWindow window);

// A window's coded fix-ups (formats 6 on: motion read with FixupReading::Coded) as terms to
// add, window.count × channels: values[i] + terms[i] is the value decode_motion's fix-ups make
// of values[i], bit for bit (its reader adds each channel's term — its delta × step, or −0 —
// once a frame, and −0 + term is that term exactly). For reading them beside other work.
std::vector<double> coded_fixup_terms(const CodecSettings& settings, const Codebook& codebook, const EncodedMotion& motion,
                                      FrameWindow window);
// decode_motion with the fix-ups given as those terms.
Motion decode_motion(const CodecSettings& settings, const Codebook& codebook, const EncodedMotion& motion,
                     FrameWindow window, const std::vector<double>& fixup_terms);

// The dequantised anchor of clip c.
ClipAnchor clip_anchor(const CodecSettings& settings, const EncodedMotion& motion, int clip);

}  // namespace mocapz::codec
