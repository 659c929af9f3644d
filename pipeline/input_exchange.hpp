// The parse stage's results, and how an MPI job's processes share them (docs/PIPELINE.md
// "Across machines"): each process parses the inputs it owns (contiguous runs in input order,
// about equal in bytes) and sends each one's result — its manifest entry's facts, its motion
// without values, its clip block — to the others, so every process then holds what one
// process alone would. Private to pipeline/.
#pragma once
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "archive/fingerprint.hpp"
#include "codec/encoder.hpp"
#include "codec/share.hpp"
#include "mocap/motion_io.hpp"

namespace mocapz::pipeline {

// One input file's parse: its motion, or the reason it cannot be used.
struct Parsed {
  std::optional<Motion> motion;
  std::string error;
  std::uint64_t bytes = 0;
  std::string sha256;
  archive::Fingerprint fingerprint{};  // to know the file again (reload_motion)
  std::string skeleton_text;  // ASF file text, or the BVH hierarchy
  std::string skeleton_name;
  std::string unit;           // a BVH's unit when it was guessed ("auto"), for the manifest
  std::string note;           // what the user should know about the guess
};

// Throws InputError in every process unless every process found the same inputs as the
// writer (collective: every process must see the same files, on a file system they share).
void check_same_inputs(const Discovery& found, codec::EncodeShare& share);

// The process that parses each input: contiguous runs, about equal in file bytes.
std::vector<int> parse_owners(const Discovery& found, int processes);

// Collective, input by input in order: its owner's Parsed and clip block to every process.
// With a `scratch` file (a memory bound) the blocks' rows are there, the owner's and each one
// received as soon as it arrives: one block in memory at a time.
void exchange_parsed(std::vector<Parsed>& parsed, std::vector<codec::ClipBlock>& blocks,
                     const std::vector<int>& owner, codec::EncodeShare& share, codec::ScratchFile* scratch);

}  // namespace mocapz::pipeline
