// Acclaim AMC reader and writer. The reader is the hot path of a whole-database job: it
// predicts each line's bone from the first frame's line order (one string compare), falls
// back to a hash lookup, and parses numbers with std::from_chars straight into the frame row.
#include "mocap/amc.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <stdexcept>
#include <unordered_map>

#include "mocap/error.hpp"
#include "mocap/rotation.hpp"
#include "mocap/text_reader.hpp"

namespace mocapz {
namespace {


std::string quoted(std::string_view s) { return describe_token(s); }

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

}  // namespace

Motion parse_amc(std::string_view text, const std::string& path,
                 std::shared_ptr<const Skeleton> skeleton, double fps) {
  MOCAPZ_EXPECTS(skeleton != nullptr, "a skeleton for " + path);
  const Skeleton& sk = *skeleton;
  Motion m;
  m.skeleton = skeleton;
  m.fps = fps;

  const std::size_t bone_count = sk.bones.size();
  const std::vector<int> offsets = sk.channel_offsets();
  const std::size_t channels = static_cast<std::size_t>(sk.channel_count());
  std::size_t dof_bones = 0;
  std::unordered_map<std::string_view, int> by_name;
  by_name.reserve(bone_count * 2);
  for (std::size_t i = 0; i < bone_count; ++i) {
    by_name.emplace(sk.bones[i].name, static_cast<int>(i));
    if (!sk.bones[i].dofs.empty()) ++dof_bones;
  }

  TextReader in(path, text);
  std::string_view token;

  // Header: comments and keywords up to the first frame number.
  bool saw_degrees = false, saw_radians = false;
  long long number = 0;
  bool have_frame = false;
  while (in.next_line()) {
    if (!in.next_token(token)) continue;  // blank line
    if (token.front() == '#') {
      m.header_lines.emplace_back(in.line());
      continue;
    }
    if (token.front() == ':') {
      if (iequals(token, ":DEGREES")) {
        if (saw_radians) in.fail_message("the AMC header has both :RADIANS and :DEGREES");
        saw_degrees = true;
      } else if (iequals(token, ":RADIANS")) {
        if (saw_degrees) in.fail_message("the AMC header has both :DEGREES and :RADIANS");
        saw_radians = true;
      } else if (!iequals(token, ":FULLY-SPECIFIED")) {
        in.fail("an AMC header keyword (:FULLY-SPECIFIED, :DEGREES or :RADIANS)", token);
      }
      if (!in.at_line_end()) in.fail("end of line after " + std::string(token), in.rest_of_line());
      m.header_lines.emplace_back(in.line());
      continue;
    }
    if (parse_frame_number(token, number) && in.at_line_end()) {
      have_frame = true;
      break;
    }
    if (by_name.count(token))
      in.fail("a header keyword (:FULLY-SPECIFIED, :DEGREES) and a frame number before the "
              "first bone line",
              token);
    in.fail("a header line ('#' comment or :KEYWORD) or the first frame number", token);
  }
  if (!have_frame)
    throw_expected(path, std::max(1, in.line_number()), 1,
                   "at least one frame (a frame number line)", "end of file");

  const bool radians = saw_radians || (!saw_degrees && sk.asf_angle_radians);
  std::vector<double> scale;
  if (radians) {
    scale.assign(channels, 1.0);
    for (std::size_t b = 0; b < bone_count; ++b)
      for (std::size_t i = 0; i < sk.bones[b].dofs.size(); ++i)
        if (is_rotation(sk.bones[b].dofs[i]))
          scale[static_cast<std::size_t>(offsets[b]) + i] = kDegPerRad;
  }

  m.first_frame_number = static_cast<int>(number);
  if (number > 1000000000LL) in.fail("a frame number below 1e9", token);
  long long current = number;  // number of the frame being read
  int frame = 0;               // its index
  std::vector<int> seen_frame(bone_count, -1);
  std::vector<int> seen_line(bone_count, 0);
  std::vector<int>& order = m.amc_line_order;
  order.reserve(dof_bones);
  std::size_t lines_in_frame = 0;
  {
    // Every frame takes at least 1 + dof_bones lines: an upper bound with no reallocation.
    const std::size_t lines =
        static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n')) + 1;
    m.values.reserve((lines / (dof_bones + 1) + 1) * channels);
  }
  m.values.resize(channels);
  double* row = m.values.data();

  auto missing_bones = [&]() {
    std::vector<int> missing;
    const std::vector<int> all = frame == 0 ? default_line_order(sk) : order;
    for (int b : all)
      if (seen_frame[static_cast<std::size_t>(b)] != frame) missing.push_back(b);
    return missing;
  };

  for (;;) {
    if (!in.next_line()) break;
    if (!in.next_token(token)) continue;  // blank line

    int bone = -1;
    if (lines_in_frame < order.size()) {
      int predicted = order[lines_in_frame];
      if (token == sk.bones[static_cast<std::size_t>(predicted)].name) bone = predicted;
    }
    if (bone < 0) {
      long long next_number = 0;
      if (parse_frame_number(token, next_number)) {
        if (!in.at_line_end())
          in.fail("only the frame number on its line", in.rest_of_line());
        if (lines_in_frame != dof_bones) {
          std::vector<int> missing = missing_bones();
          in.fail_message("frame " + std::to_string(current) + " is missing bone '" +
                          sk.bones[static_cast<std::size_t>(missing.front())].name +
                          "' (every bone with dofs must appear once per frame), found frame "
                          "number " + std::to_string(next_number));
        }
        if (next_number != current + 1)
          in.fail("frame number " + std::to_string(current + 1), token);
        current = next_number;
        ++frame;
        lines_in_frame = 0;
        m.values.resize(m.values.size() + channels);
        row = m.values.data() + static_cast<std::size_t>(frame) * channels;
        continue;
      }
      if (token.front() == '#') continue;  // a comment between frames
      auto it = by_name.find(token);
      if (it == by_name.end()) {
        if (in.at_line_end())
          in.fail("frame number " + std::to_string(current + 1) + " or a bone line", token);
        in.fail_message("unknown bone " + quoted(token) + " (not in skeleton " +
                        (sk.name.empty() ? std::string("of the ASF") : quoted(sk.name)) + ")");
      }
      bone = it->second;
      if (sk.bones[static_cast<std::size_t>(bone)].dofs.empty())
        in.fail_message("bone " + quoted(token) +
                        " has no dofs in the ASF, so it must not have an AMC line");
    }

    const std::size_t b = static_cast<std::size_t>(bone);
    if (seen_frame[b] == frame)
      in.fail_message("bone " + quoted(token) + " listed twice in frame " +
                      std::to_string(current) + " (first at line " + std::to_string(seen_line[b]) +
                      ")");
    seen_frame[b] = frame;
    seen_line[b] = in.line_number();
    if (frame == 0) order.push_back(bone);
    ++lines_in_frame;

    const Bone& bd = sk.bones[b];
    const std::size_t n = bd.dofs.size();
    double* dst = row + offsets[b];
    for (std::size_t i = 0; i < n; ++i) {
      if (!in.next_token(token))
        throw_expected(path, in.line_number(), in.token_column(),
                       std::to_string(n) + (n == 1 ? " value for " : " values for ") + bd.name,
                       std::to_string(i));
      double v;
      if (!parse_double(token, v) || !std::isfinite(v))
        in.fail("a finite number (value " + std::to_string(i + 1) + " of " + bd.name + ")", token);
      dst[i] = v;
    }
    if (!in.at_line_end()) {
      std::size_t count = n;
      std::string_view extra;
      while (in.next_token(extra)) ++count;
      throw_expected(path, in.line_number(), in.token_column(),
                     std::to_string(n) + (n == 1 ? " value for " : " values for ") + bd.name,
                     std::to_string(count));
    }
    if (radians)
      for (std::size_t i = 0; i < n; ++i) {
        dst[i] *= scale[static_cast<std::size_t>(offsets[b]) + i];
        if (!std::isfinite(dst[i]))  // a huge radian value overflows in degrees
          in.fail_message("value " + std::to_string(i + 1) + " of " + bd.name +
                          " is out of range (a finite angle in degrees)");
      }
  }

  if (lines_in_frame != dof_bones) {
    std::vector<int> missing = missing_bones();
    throw_expected(path, std::max(1, in.line_number()), 1,
                   "the remaining bones of the last frame " + std::to_string(current) + " (" +
                       bone_list(sk, missing, 8) + ")",
                   "end of file (truncated last frame)");
  }
  m.frame_count = frame + 1;
  m.values.resize(static_cast<std::size_t>(m.frame_count) * channels);
  return m;
}

Motion read_amc(const std::string& path, std::shared_ptr<const Skeleton> skeleton, double fps) {
  return parse_amc(read_file(path), path, std::move(skeleton), fps);
}

std::string write_amc(const Motion& motion) {
  MOCAPZ_EXPECTS(motion.skeleton != nullptr, "a motion with a skeleton");
  const Skeleton& sk = *motion.skeleton;
  std::string out;
  const std::size_t channels = static_cast<std::size_t>(sk.channel_count());
  out.reserve(64 + motion.values.size() * 11 + std::size_t(motion.frame_count) * 16 * sk.bones.size());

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

  char buf[32];
  for (int f = 0; f < motion.frame_count; ++f) {
    auto [p, ec] = std::to_chars(buf, buf + sizeof buf, motion.first_frame_number + f);
    out.append(buf, p);
    out += '\n';
    const double* row = motion.frame(f);
    for (int bone : order) {
      const Bone& b = sk.bones[static_cast<std::size_t>(bone)];
      out += b.name;
      const std::size_t off = static_cast<std::size_t>(offsets[static_cast<std::size_t>(bone)]);
      for (std::size_t i = 0; i < b.dofs.size(); ++i) {
        out += ' ';
        double v = row[off + i];
        append_number(out, radians && rotation[off + i] ? deg_to_rad_exact(v) : v);
      }
      out += '\n';
    }
  }
  return out;
}

}  // namespace mocapz
