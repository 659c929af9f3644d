// BVH writer: a motion back to text that parse_bvh reads to the same values, bit for bit
// (numbers in their shortest round-trip form, the Frame Time that gives the same fps).
#include <algorithm>
#include <charconv>
#include <cmath>
#include <stdexcept>
#include <string>
#include <unordered_set>

#include "mocap/bvh.hpp"
#include "mocap/error.hpp"
#include "mocap/side_threads.hpp"
#include "mocap/text_reader.hpp"

namespace mocapz {
namespace {

std::string shortest(double v) {
  std::string s;
  append_number(s, v);
  return s;
}

// The Frame Time text: the one read from the file when it still gives this fps, otherwise
// the shortest decimal whose bvh_fps is exactly `fps` (1/fps, nudged by an ulp if needed).
std::string frame_time_text(const Motion& motion) {
  const double fps = motion.fps;
  if (motion.skeleton->format == SkeletonFormat::Bvh && !motion.header_lines.empty()) {
    double t = 0;
    const std::string& kept = motion.header_lines[0];
    if (parse_double(kept, t) && t > 0 && std::isfinite(1.0 / t) && bvh_fps(t) == fps)
      return kept;
  }
  // Not every double is 1/t of a double t (e.g. 29.97): then the nearest one.
  const double t0 = 1.0 / fps;
  double best = t0, best_error = std::fabs(bvh_fps(t0) - fps);
  double down = t0, up = t0;
  for (int i = 0; i < 8 && best_error > 0; ++i) {
    down = std::nextafter(down, 0.0);
    up = std::nextafter(up, HUGE_VAL);
    for (double t : {down, up}) {
      double error = std::fabs(bvh_fps(t) - fps);
      if (t > 0 && error < best_error) best = t, best_error = error;
    }
  }
  return shortest(best);
}

void check_name(const Bone& b) {
  if (b.name.empty() || trim(b.name).empty() || b.name.front() == ' ' || b.name.back() == ' ' ||
      b.name.find("  ") != std::string::npos)
    throw FormatLimitError("write_bvh: joint name " + describe_token(b.name) +
                           " cannot be written to BVH (empty or with leading, trailing or "
                           "repeated spaces)");
  for (char c : b.name)
    if (static_cast<unsigned char>(c) < 0x20 || c == '{' || c == '}')
      throw FormatLimitError("write_bvh: joint name " + describe_token(b.name) +
                             " contains a control character or a brace");
}

// The bones as a BVH tree, checked: one root, bones[0]; End Sites as leaves without
// channels; joints with names BVH can hold, each name once; finite offsets.
struct JointTree {
  std::vector<std::vector<int>> children;  // per bone, in index order
  std::size_t joints = 0;                  // the bones that are not End Sites
};

JointTree checked_tree(const Skeleton& sk) {
  const int n = static_cast<int>(sk.bones.size());
  std::vector<std::vector<int>> children(n);
  std::unordered_set<std::string> names;
  for (int i = 0; i < n; ++i) {
    const Bone& b = sk.bones[i];
    if ((i == 0) != (b.parent < 0))
      contract_violated("write_bvh", "bones[0] must be the only root");
    if (i > 0) {
      if (b.parent >= n) contract_violated("write_bvh", "bad parent index");
      if (sk.bones[b.parent].end_site)
        contract_violated("write_bvh", "an End Site cannot have children");
      children[b.parent].push_back(i);
    }
    if (b.end_site) {
      if (i == 0) contract_violated("write_bvh", "the root cannot be an End Site");
      if (!b.dofs.empty()) contract_violated("write_bvh", "an End Site has no channels");
      continue;
    }
    check_name(b);
    if (!names.insert(b.name).second)
      throw FormatLimitError("write_bvh: duplicate joint name " + describe_token(b.name));
    if (b.dofs.size() > 6) throw FormatLimitError("write_bvh: more than 6 channels");
  }
  for (int i = 0; i < n; ++i)
    for (int k = 0; k < 3; ++k)
      if (!std::isfinite(sk.bones[i].offset[k]))
        contract_violated("write_bvh", "non-finite offset");
  return {std::move(children), names.size()};
}

// One tab per level, as every BVH file has, up to kMaxIndent levels: deeper lines keep that
// indentation (whitespace means nothing to a BVH reader). Without the cap the output grew
// as depth squared: a 20,000-deep chain (1 MB of BVH) wrote 1 GB.
constexpr std::size_t kMaxIndent = 32;

void indent(std::string& out, std::size_t depth) { out.append(std::min(depth, kMaxIndent), '\t'); }

// The opening lines of bone i at `depth`: ROOT, JOINT or End Site, '{', OFFSET and (a joint)
// CHANNELS; a joint is appended to `order`.
void open_joint(std::string& out, const Skeleton& sk, int i, std::size_t depth,
                std::vector<int>& order) {
  const Bone& b = sk.bones[i];
  indent(out, depth);
  if (b.end_site) {
    out += "End Site\n";
  } else {
    out += i == 0 ? "ROOT " : "JOINT ";
    out += b.name;
    out += '\n';
  }
  indent(out, depth);
  out += "{\n";
  indent(out, depth + 1);
  out += "OFFSET";
  for (int k = 0; k < 3; ++k) {
    out += ' ';
    append_number(out, b.offset[k]);
  }
  out += '\n';
  if (!b.end_site) {
    indent(out, depth + 1);
    out += "CHANNELS ";
    out += std::to_string(b.dofs.size());
    for (Channel c : b.dofs) {
      out += ' ';
      out += channel_name_bvh(c);
    }
    out += '\n';
    order.push_back(i);
  }
}

// The joints of the HIERARCHY section, depth-first, children in index order (iterative: any
// depth). Returns the joints in that order: the values are written in it, which is the order
// a reader sees them, whatever the model's bone order.
std::vector<int> write_joints(std::string& out, const Skeleton& sk,
                              const std::vector<std::vector<int>>& children) {
  std::vector<int> order;
  order.reserve(sk.bones.size());
  struct Item {
    int bone;
    std::size_t next_child;
  };
  std::vector<Item> stack{{0, 0}};
  open_joint(out, sk, 0, 0, order);
  while (!stack.empty()) {
    Item& top = stack.back();
    if (top.next_child < children[top.bone].size()) {
      int child = children[top.bone][top.next_child++];
      open_joint(out, sk, child, stack.size(), order);
      stack.push_back({child, 0});
    } else {
      stack.pop_back();
      indent(out, stack.size());
      out += "}\n";
    }
  }
  return order;
}

// The MOTION section: the frame count, the Frame Time and one line of values per frame, the
// joints in `order`.
void write_motion(std::string& out, const Motion& motion, const std::vector<int>& order, int threads) {
  const Skeleton& sk = *motion.skeleton;
  const std::size_t channels = static_cast<std::size_t>(sk.channel_count());
  out += "MOTION\nFrames: ";
  out += std::to_string(motion.frame_count);
  out += "\nFrame Time: ";
  out += frame_time_text(motion);
  out += '\n';

  const std::vector<int> offsets = sk.channel_offsets();
  bool identity = true;  // model order == write order: copy rows straight
  std::size_t next = 0;
  for (int i : order) {
    if (static_cast<std::size_t>(offsets[i]) != next) identity = false;
    next += sk.bones[i].dofs.size();
  }
  const std::size_t written = identity ? channels : next;  // numbers a frame
  const int digits = motion.significant_digits;
  const std::size_t longest_frame = channels * (number_chars(digits) + 1) + 1 + kNumberChars;  // + write_number's slack
  // Frames [from, to) appended to `lines`.
  auto frames = [&](std::string& lines, int from, int to) {
    reserve_lines(lines, static_cast<std::size_t>(to - from), longest_frame);
    std::vector<double> ordered(identity ? 0 : written);  // a frame's values in write order
    for (int f = from; f < to; ++f) {
      const double* row = motion.frame(f);
      if (!identity) {
        double* o = ordered.data();
        for (int i : order)
          for (std::size_t d = 0; d < sk.bones[i].dofs.size(); ++d) *o++ = row[offsets[i] + d];
        row = ordered.data();
      }
      const std::size_t at = lines.size();
      lines.resize(at + longest_frame);
      char* const begin = lines.data() + at;
      char* p = write_numbers(begin, row, written, digits, ' ') - (written > 0);  // (over the last ' ')
      *p++ = '\n';
      lines.resize(at + static_cast<std::size_t>(p - begin));
    }
  };
  append_in_parts(out, motion.frame_count, threads, frames);
}

}  // namespace

std::string write_bvh(const Motion& motion, int threads) {
  if (!motion.skeleton || motion.skeleton->bones.empty())
    contract_violated("write_bvh", "the motion has no skeleton");
  const Skeleton& sk = *motion.skeleton;
  const std::size_t channels = static_cast<std::size_t>(sk.channel_count());
  if (channels == 0) contract_violated("write_bvh", "the skeleton has no channels");
  if (motion.frame_count < 0 ||
      motion.values.size() != static_cast<std::size_t>(motion.frame_count) * channels)
    contract_violated("write_bvh", "values size is not frame_count x channel_count");
  if (!(motion.fps > 0) || !std::isfinite(motion.fps) || !std::isfinite(1.0 / motion.fps))
    contract_violated("write_bvh", "fps must be positive and finite");
  const JointTree tree = checked_tree(sk);

  std::string out = "HIERARCHY\n";
  const std::vector<int> order = write_joints(out, sk, tree.children);
  if (static_cast<int>(order.size()) != static_cast<int>(tree.joints))
    contract_violated("write_bvh", "bones are not one tree");
  write_motion(out, motion, order, threads);
  return out;
}

}  // namespace mocapz
