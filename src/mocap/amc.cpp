// Acclaim AMC reader and writer. The reader is the hot path of a whole-database job: it
// predicts each line's bone from the first frame's line order (one string compare), falls
// back to a hash lookup, and parses numbers with std::from_chars straight into the frame row.
#include "mocap/amc.hpp"

#include <algorithm>
#include <charconv>
#include <cstring>
#include <cmath>
#include <stdexcept>
#include <unordered_map>

#include "mocap/error.hpp"
#include "mocap/rotation.hpp"
#include "mocap/side_threads.hpp"
#include "mocap/text_reader.hpp"

namespace mocapz {
namespace {



bool parse_frame_number(std::string_view token, long long& value) {
  if (token.empty() || token.front() < '0' || token.front() > '9') return false;
  auto [ptr, ec] = std::from_chars(token.data(), token.data() + token.size(), value);
  return ec == std::errc() && ptr == token.data() + token.size();
}

// The angle unit of the values: the AMC header keyword when there is one, else the ASF's.
enum class AngleUnit { Unset, Degrees, Radians };

AngleUnit header_unit(const std::vector<std::string>& header_lines) {
  AngleUnit unit = AngleUnit::Unset;
  for (const std::string& line : header_lines) {
    std::string_view t = trim(line);
    if (iequals(t, ":DEGREES")) unit = AngleUnit::Degrees;
    if (iequals(t, ":RADIANS")) unit = AngleUnit::Radians;
  }
  return unit;
}

bool values_in_radians(const std::vector<std::string>& header_lines, const Skeleton& sk) {
  AngleUnit u = header_unit(header_lines);
  if (u == AngleUnit::Unset) return sk.asf_angle_radians;
  return u == AngleUnit::Radians;
}

std::string bone_list(const Skeleton& sk, const std::vector<int>& bones, std::size_t max_shown) {
  std::string s;
  for (std::size_t i = 0; i < bones.size() && i < max_shown; ++i) {
    if (i) s += ", ";
    s += sk.bones[static_cast<std::size_t>(bones[i])].name;
  }
  if (bones.size() > max_shown) s += ", ... (" + std::to_string(bones.size()) + " in all)";
  return s;
}

// Bones that carry dofs, in skeleton order: the AMC line order when none is recorded.
std::vector<int> default_line_order(const Skeleton& sk) {
  std::vector<int> order;
  for (std::size_t i = 0; i < sk.bones.size(); ++i)
    if (!sk.bones[i].dofs.empty()) order.push_back(static_cast<int>(i));
  return order;
}

// The skeleton as the reader looks bones up: each name's index, each bone's first channel.
struct AmcBones {
  explicit AmcBones(const Skeleton& skeleton)
      : sk(skeleton),
        offsets(skeleton.channel_offsets()),
        channels(static_cast<std::size_t>(skeleton.channel_count())) {
    by_name.reserve(sk.bones.size() * 2);
    for (std::size_t i = 0; i < sk.bones.size(); ++i) {
      by_name.emplace(sk.bones[i].name, static_cast<int>(i));
      if (!sk.bones[i].dofs.empty()) ++dof_bones;
    }
  }

  const Skeleton& sk;
  const std::vector<int> offsets;
  const std::size_t channels;
  std::size_t dof_bones = 0;  // bones with dofs: the bone lines of every frame
  std::unordered_map<std::string_view, int> by_name;
};

// What the header (comments and keywords up to the first frame number) says.
struct AmcHeader {
  bool saw_degrees = false, saw_radians = false;
  long long first_number = 0;
  std::string_view first_token;  // the first frame number as written, for its message
};

// One ':' keyword line of the header.
void read_header_keyword(TextReader& in, std::string_view token, AmcHeader& header) {
  if (iequals(token, ":DEGREES")) {
    if (header.saw_radians) in.fail_message("the AMC header has both :RADIANS and :DEGREES");
    header.saw_degrees = true;
  } else if (iequals(token, ":RADIANS")) {
    if (header.saw_degrees) in.fail_message("the AMC header has both :DEGREES and :RADIANS");
    header.saw_radians = true;
  } else if (!iequals(token, ":FULLY-SPECIFIED")) {
    in.fail("an AMC header keyword (:FULLY-SPECIFIED, :DEGREES or :RADIANS)", token);
  }
  if (!in.at_line_end()) in.fail("end of line after " + std::string(token), in.rest_of_line());
}

// Reads the header into m.header_lines and stops on the first frame number's line.
AmcHeader read_header(TextReader& in, const AmcBones& bones, Motion& m) {
  AmcHeader header;
  std::string_view token;
  while (in.next_line()) {
    if (!in.next_token(token)) continue;  // blank line
    if (token.front() == '#') {
      m.header_lines.emplace_back(in.line());
      continue;
    }
    if (token.front() == ':') {
      read_header_keyword(in, token, header);
      m.header_lines.emplace_back(in.line());
      continue;
    }
    if (parse_frame_number(token, header.first_number) && in.at_line_end()) {
      header.first_token = token;
      return header;
    }
    if (bones.by_name.count(token))
      in.fail("a header keyword (:FULLY-SPECIFIED, :DEGREES) and a frame number before the "
              "first bone line",
              token);
    in.fail("a header line ('#' comment or :KEYWORD) or the first frame number", token);
  }
  throw_expected(in.path(), std::max(1, in.line_number()), 1,
                 "at least one frame (a frame number line)", "end of file");
}

// Per channel, what turns a value in radians into degrees: kDegPerRad on rotations, else 1.
std::vector<double> radians_to_degrees_scale(const AmcBones& bones) {
  const Skeleton& sk = bones.sk;
  std::vector<double> scale(bones.channels, 1.0);
  for (std::size_t b = 0; b < sk.bones.size(); ++b)
    for (std::size_t i = 0; i < sk.bones[b].dofs.size(); ++i)
      if (is_rotation(sk.bones[b].dofs[i]))
        scale[static_cast<std::size_t>(bones.offsets[b]) + i] = kDegPerRad;
  return scale;
}

// The frames after the header: a frame number line, then one line per bone with dofs in any
// order. The first frame's order predicts the bone of each line of the others (one string
// compare); a line it misses is looked up by name.
class AmcFrameReader {
 public:
  AmcFrameReader(TextReader& in, const AmcBones& bones, Motion& m, long long first_number,
                 bool radians)
      : in_(in), bones_(bones), sk_(bones.sk), m_(m), radians_(radians), current_(first_number),
        seen_frame_(sk_.bones.size(), -1), seen_line_(sk_.bones.size(), 0),
        order_(m.amc_line_order) {
    if (radians_) scale_ = radians_to_degrees_scale(bones_);
  }

  // Reads every frame into m.values (frame_count is left to the caller).
  void read_frames(std::string_view text) {
    reserve_values(text);
    std::string_view token;
    while (in_.next_line()) {
      if (!in_.next_token(token)) continue;  // blank line
      int bone = predicted_bone(token);
      if (bone < 0) bone = unpredicted_line(token);
      if (bone < 0) continue;  // a frame number or a comment
      const std::size_t b = static_cast<std::size_t>(bone);
      mark_seen(b, token);
      read_values(b);
    }
  }

  void check_last_frame_complete() const {
    if (lines_in_frame_ != bones_.dof_bones) {
      std::vector<int> missing = missing_bones();
      throw_expected(in_.path(), std::max(1, in_.line_number()), 1,
                     "the remaining bones of the last frame " + std::to_string(current_) + " (" +
                         bone_list(sk_, missing, 8) + ")",
                     "end of file (truncated last frame)");
    }
  }

  int frame_count() const { return frame_ + 1; }

 private:
  void reserve_values(std::string_view text) {
    order_.reserve(bones_.dof_bones);
    // Every frame takes at least 1 + dof_bones lines: an upper bound with no reallocation.
    const std::size_t lines =
        static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n')) + 1;
    m_.values.reserve((lines / (bones_.dof_bones + 1) + 1) * bones_.channels);
    m_.values.resize(bones_.channels);
    row_ = m_.values.data();
  }

  // The bone the first frame's order predicts for this line, or -1.
  int predicted_bone(std::string_view token) const {
    if (lines_in_frame_ < order_.size()) {
      int predicted = order_[lines_in_frame_];
      if (token == sk_.bones[static_cast<std::size_t>(predicted)].name) return predicted;
    }
    return -1;
  }

  // A line the prediction missed: the next frame's number or a comment (-1), else a bone
  // found by name.
  int unpredicted_line(std::string_view token) {
    long long next_number = 0;
    if (parse_frame_number(token, next_number)) {
      start_next_frame(next_number, token);
      return -1;
    }
    if (token.front() == '#') return -1;  // a comment between frames
    auto it = bones_.by_name.find(token);
    if (it == bones_.by_name.end()) {
      if (in_.at_line_end())
        in_.fail("frame number " + std::to_string(current_ + 1) + " or a bone line", token);
      in_.fail_message("unknown bone " + describe_token(token) + " (not in skeleton " +
                       (sk_.name.empty() ? std::string("of the ASF") : describe_token(sk_.name)) + ")");
    }
    const int bone = it->second;
    if (sk_.bones[static_cast<std::size_t>(bone)].dofs.empty())
      in_.fail_message("bone " + describe_token(token) +
                       " has no dofs in the ASF, so it must not have an AMC line");
    return bone;
  }

  // A frame number line: the frame before it must be complete, and the numbers consecutive.
  void start_next_frame(long long next_number, std::string_view token) {
    if (!in_.at_line_end())
      in_.fail("only the frame number on its line", in_.rest_of_line());
    if (lines_in_frame_ != bones_.dof_bones) {
      std::vector<int> missing = missing_bones();
      in_.fail_message("frame " + std::to_string(current_) + " is missing bone '" +
                       sk_.bones[static_cast<std::size_t>(missing.front())].name +
                       "' (every bone with dofs must appear once per frame), found frame "
                       "number " + std::to_string(next_number));
    }
    if (next_number != current_ + 1)
      in_.fail("frame number " + std::to_string(current_ + 1), token);
    current_ = next_number;
    ++frame_;
    lines_in_frame_ = 0;
    m_.values.resize(m_.values.size() + bones_.channels);
    row_ = m_.values.data() + static_cast<std::size_t>(frame_) * bones_.channels;
  }

  // Each bone once per frame; the first frame's lines set the predicted order.
  void mark_seen(std::size_t b, std::string_view token) {
    if (seen_frame_[b] == frame_)
      in_.fail_message("bone " + describe_token(token) + " listed twice in frame " +
                       std::to_string(current_) + " (first at line " +
                       std::to_string(seen_line_[b]) + ")");
    seen_frame_[b] = frame_;
    seen_line_[b] = in_.line_number();
    if (frame_ == 0) order_.push_back(static_cast<int>(b));
    ++lines_in_frame_;
  }

  // The rest of a bone line: exactly one finite number per dof, into the frame's row. (The
  // messages are built out of line: this runs for every line and stays inlined.)
  void read_values(std::size_t b) {
    const Bone& bd = sk_.bones[b];
    const std::size_t n = bd.dofs.size();
    double* dst = row_ + bones_.offsets[b];
    std::string_view token;
    for (std::size_t i = 0; i < n; ++i) {
      if (!in_.next_token(token)) fail_value_count(bd, i);
      double v;
      if (!parse_double(token, v) || !std::isfinite(v)) fail_not_a_value(bd, i, token);
      dst[i] = v;
    }
    if (!in_.at_line_end()) {
      std::size_t count = n;
      std::string_view extra;
      while (in_.next_token(extra)) ++count;
      fail_value_count(bd, count);
    }
    if (radians_)
      for (std::size_t i = 0; i < n; ++i) {
        dst[i] *= scale_[static_cast<std::size_t>(bones_.offsets[b]) + i];
        if (!std::isfinite(dst[i]))  // a huge radian value overflows in degrees
          fail_out_of_range(bd, i);
      }
  }

  // A bone line with `count` values instead of one per dof.
  [[noreturn]] void fail_value_count(const Bone& bd, std::size_t count) const {
    const std::size_t n = bd.dofs.size();
    throw_expected(in_.path(), in_.line_number(), in_.token_column(),
                   std::to_string(n) + (n == 1 ? " value for " : " values for ") + bd.name,
                   std::to_string(count));
  }

  [[noreturn]] void fail_not_a_value(const Bone& bd, std::size_t i, std::string_view token) const {
    in_.fail("a finite number (value " + std::to_string(i + 1) + " of " + bd.name + ")", token);
  }

  [[noreturn]] void fail_out_of_range(const Bone& bd, std::size_t i) const {
    in_.fail_message("value " + std::to_string(i + 1) + " of " + bd.name +
                     " is out of range (a finite angle in degrees)");
  }

  // The bones the current frame has not listed, in line order.
  std::vector<int> missing_bones() const {
    std::vector<int> missing;
    const std::vector<int> all = frame_ == 0 ? default_line_order(sk_) : order_;
    for (int b : all)
      if (seen_frame_[static_cast<std::size_t>(b)] != frame_) missing.push_back(b);
    return missing;
  }

  TextReader& in_;
  const AmcBones& bones_;
  const Skeleton& sk_;
  Motion& m_;
  const bool radians_;
  std::vector<double> scale_;  // radians_to_degrees_scale, when the values are in radians
  long long current_;          // number of the frame being read
  int frame_ = 0;              // its index
  std::vector<int> seen_frame_;  // per bone, the last frame that listed it
  std::vector<int> seen_line_;   // and on which line
  std::vector<int>& order_;      // the first frame's bone order: m.amc_line_order
  std::size_t lines_in_frame_ = 0;
  double* row_ = nullptr;        // the current frame's values
};

}  // namespace

Motion parse_amc(std::string_view text, const std::string& path,
                 std::shared_ptr<const Skeleton> skeleton, double fps) {
  MOCAPZ_EXPECTS(skeleton != nullptr, "a skeleton for " + path);
  const Skeleton& sk = *skeleton;
  Motion m;
  m.skeleton = skeleton;
  m.fps = fps;

  const AmcBones bones(sk);
  TextReader in(path, text);
  const AmcHeader header = read_header(in, bones, m);
  const bool radians = header.saw_radians || (!header.saw_degrees && sk.asf_angle_radians);
  m.first_frame_number = static_cast<int>(header.first_number);
  if (header.first_number > 1000000000LL) in.fail("a frame number below 1e9", header.first_token);

  AmcFrameReader frames(in, bones, m, header.first_number, radians);
  frames.read_frames(text);
  frames.check_last_frame_complete();
  m.frame_count = frames.frame_count();
  m.values.resize(static_cast<std::size_t>(m.frame_count) * bones.channels);
  return m;
}

Motion read_amc(const std::string& path, std::shared_ptr<const Skeleton> skeleton, double fps) {
  return parse_amc(read_file(path), path, std::move(skeleton), fps);
}

std::string write_amc(const Motion& motion, int threads) {
  MOCAPZ_EXPECTS(motion.skeleton != nullptr, "a motion with a skeleton");
  const Skeleton& sk = *motion.skeleton;
  std::string out;
  const std::size_t channels = static_cast<std::size_t>(sk.channel_count());

  bool radians = false;
  if (motion.header_lines.empty()) {
    out += ":FULLY-SPECIFIED\n:DEGREES\n";
  } else {
    radians = values_in_radians(motion.header_lines, sk);
    for (const std::string& line : motion.header_lines) {
      out += line;
      out += '\n';
    }
  }

  std::vector<int> order = motion.amc_line_order;
  {
    std::vector<int> def = default_line_order(sk);
    std::vector<int> a = order, d = def;
    std::sort(a.begin(), a.end());
    if (a != d) order = def;  // not a permutation of the bones with dofs
  }
  const std::vector<int> offsets = sk.channel_offsets();
  std::vector<bool> rotation(channels, false);
  for (std::size_t b = 0; b < sk.bones.size(); ++b)
    for (std::size_t i = 0; i < sk.bones[b].dofs.size(); ++i)
      rotation[static_cast<std::size_t>(offsets[b]) + i] = is_rotation(sk.bones[b].dofs[i]);

  std::size_t longest_frame = 32;  // its number and newline (the numbers are copied at their length)
  std::size_t numbers = 0;         // a frame's
  for (int bone : order) {
    const Bone& b = sk.bones[static_cast<std::size_t>(bone)];
    longest_frame += b.name.size() + 1 + b.dofs.size() * (number_chars(motion.significant_digits) + 1);
    numbers += b.dofs.size();
  }
  // Frames [from, to) appended to `lines`.
  auto frames = [&](std::string& lines, int from, int to) {
    reserve_lines(lines, static_cast<std::size_t>(to - from), longest_frame);
    // A frame's numbers in line order are written at once (write_numbers: eight at a time), then
    // copied after each line's bone name.
    std::vector<double> values(numbers);
    std::vector<std::uint32_t> ends(numbers);
    std::string text(numbers * (number_chars(motion.significant_digits) + 1) + kNumberChars, '\0');
    for (int f = from; f < to; ++f) {
      const double* row = motion.frame(f);
      std::size_t k = 0;
      for (int bone : order) {
        const std::size_t off = static_cast<std::size_t>(offsets[static_cast<std::size_t>(bone)]);
        for (std::size_t i = 0; i < sk.bones[static_cast<std::size_t>(bone)].dofs.size(); ++i, ++k)
          values[k] = radians && rotation[off + i] ? deg_to_rad_exact(row[off + i]) : row[off + i];
      }
      write_numbers(text.data(), values.data(), numbers, motion.significant_digits, ' ', ends.data());
      const std::size_t at = lines.size();
      lines.resize(at + longest_frame);
      char* const begin = lines.data() + at;
      char* p = std::to_chars(begin, begin + 32, motion.first_frame_number + f).ptr;
      *p++ = '\n';
      std::size_t first = 0, start = 0;  // the line's first number, where its text starts
      for (int bone : order) {
        const Bone& b = sk.bones[static_cast<std::size_t>(bone)];
        p = std::copy(b.name.begin(), b.name.end(), p);
        if (!b.dofs.empty()) {  // ' ', then its numbers with the spaces between them
          *p++ = ' ';
          const std::size_t end = ends[first + b.dofs.size() - 1];
          std::memcpy(p, text.data() + start, end - start);
          p += end - start;
          first += b.dofs.size();
          start = end + 1;
        }
        *p++ = '\n';
      }
      lines.resize(at + static_cast<std::size_t>(p - begin));
    }
  };
  append_in_parts(out, motion.frame_count, threads, frames);
  return out;
}

}  // namespace mocapz
