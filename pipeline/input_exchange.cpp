// The parse stage shared between processes. See input_exchange.hpp.
#include "input_exchange.hpp"

#include <filesystem>
#include <map>
#include <memory>

#include "archive/sha256.hpp"
#include "mocap/bytes.hpp"
#include "mocap/error.hpp"
#include "mocap/motion_bytes.hpp"

namespace fs = std::filesystem;

namespace mocapz::pipeline {
namespace {

void put_parsed(std::vector<std::uint8_t>& out, const Parsed& p, const codec::ClipBlock& block,
                const codec::ScratchFile* scratch) {
  bytes::put_string(out, p.error);
  bytes::put_value(out, p.bytes);
  bytes::put_string(out, p.sha256);
  bytes::put_value(out, p.fingerprint);
  bytes::put_string(out, p.skeleton_text);
  bytes::put_string(out, p.skeleton_name);
  bytes::put_string(out, p.unit);
  bytes::put_string(out, p.note);
  bytes::put_value(out, p.motion.has_value());
  if (!p.motion) return;
  put_skeleton(out, *p.motion->skeleton);
  put_motion_details(out, *p.motion);
  codec::pack_clip_block(block, scratch, out);
}

// Skeletons received are made once per distinct skeleton (its bytes), as the parse shares
// one per ASF file.
using Skeletons = std::map<std::string, std::shared_ptr<const Skeleton>>;

void take_parsed(const std::uint8_t* in, const std::uint8_t* end, Parsed& p, codec::ClipBlock& block,
                 Skeletons& skeletons) {
  p.error = bytes::take_string(in, end);
  p.bytes = bytes::take_value<std::uint64_t>(in, end);
  p.sha256 = bytes::take_string(in, end);
  p.fingerprint = bytes::take_value<archive::Fingerprint>(in, end);
  p.skeleton_text = bytes::take_string(in, end);
  p.skeleton_name = bytes::take_string(in, end);
  p.unit = bytes::take_string(in, end);
  p.note = bytes::take_string(in, end);
  if (!bytes::take_value<bool>(in, end)) return;
  const std::uint8_t* skeleton_start = in;
  Skeleton skeleton = take_skeleton(in, end);
  auto [it, fresh] = skeletons.try_emplace(std::string(skeleton_start, in));
  if (fresh) it->second = std::make_shared<const Skeleton>(std::move(skeleton));
  p.motion.emplace();
  p.motion->skeleton = it->second;
  take_motion_details(in, end, *p.motion);
  block = codec::unpack_clip_block(in, end);
  MOCAPZ_EXPECTS(in == end, "a parsed input read whole");
}

}  // namespace

void check_same_inputs(const Discovery& found, codec::EncodeShare& share) {
  std::string list;
  for (const MotionSource& s : found.sources)
    list.append(s.name).append("\n").append(s.motion_path).append("\n").append(s.skeleton_path).append("\n");
  for (const DiscoveryProblem& p : found.problems) list.append(p.path).append("\n").append(p.message).append("\n");
  const std::string mine = archive::sha256_hex(list);
  std::vector<std::uint8_t> writers(mine.begin(), mine.end());
  share.broadcast(writers, 0);
  const bool same = std::string(writers.begin(), writers.end()) == mine;
  std::vector<std::uint64_t> differ{same ? 0u : 1u};
  share.max(differ);
  if (differ[0] != 0)
    throw InputError("the job's inputs", 0, 0,
                     std::string("its processes found different files") +
                         (same ? "" : " (this one " + std::to_string(found.sources.size()) + " motions)") +
                         ": every process must see the same files (run it on a file system they share)");
}

std::vector<int> parse_owners(const Discovery& found, int processes) {
  std::vector<int> weight;
  for (const MotionSource& s : found.sources) {
    std::error_code e;
    const auto size = fs::file_size(s.motion_path, e);  // a file that cannot be read fails when it is parsed
    // In KB (an int per motion), at least 1: an empty file is still an input to parse.
    weight.push_back(static_cast<int>(std::min<std::uintmax_t>(e ? 1 : size / 1024 + 1, 1u << 30)));
  }
  return codec::split_by_weight(weight, processes);
}

void exchange_parsed(std::vector<Parsed>& parsed, std::vector<codec::ClipBlock>& blocks,
                     const std::vector<int>& owner, codec::EncodeShare& share, codec::ScratchFile* scratch) {
  Skeletons skeletons;
  std::vector<std::uint8_t> bytes;
  for (std::size_t i = 0; i < parsed.size(); ++i) {
    bytes.clear();
    const bool mine = owner[i] == share.process();
    if (mine) put_parsed(bytes, parsed[i], blocks[i], scratch);
    share.broadcast(bytes, owner[i]);
    if (mine) continue;
    take_parsed(bytes.data(), bytes.data() + bytes.size(), parsed[i], blocks[i], skeletons);
    if (scratch && parsed[i].motion) blocks[i].store(*scratch);
  }
}

}  // namespace mocapz::pipeline
