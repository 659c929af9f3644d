#include "mocap/bvh.hpp"

#include <algorithm>
#include <charconv>
#include <climits>
#include <cmath>
#include <filesystem>
#include <stdexcept>
#include <unordered_map>
#include <unordered_set>

#include "mocap/error.hpp"
#include "mocap/fk.hpp"
#include "mocap/text_reader.hpp"

namespace mocapz {
namespace {

bool parse_channel(std::string_view token, Channel& channel) {
  static constexpr Channel kAll[] = {Channel::Tx, Channel::Ty, Channel::Tz,
                                     Channel::Rx, Channel::Ry, Channel::Rz};
  for (Channel c : kAll) {
    if (iequals(token, channel_name_bvh(c))) {
      channel = c;
      return true;
    }
  }
  return false;
}

bool is_blank(std::string_view s) {
  for (char c : s)
    if (c != ' ' && c != '\t' && c != '\r' && c != '\v' && c != '\f') return false;
  return true;
}


// A token with where it was found. Empty text = end of the line, or of the file when `eof`.
struct Token {
  std::string_view text;
  int line = 1;
  int column = 1;
  bool eof = false;
};

std::string found(const Token& t) {
  if (t.text.empty()) return t.eof ? "end of file" : "end of line";
  return describe_token(t.text);
}

// Statement tokens across lines on top of TextReader, with one token of push-back taken from
// the current line only (so arguments of OFFSET / CHANNELS are checked without crossing
// lines). Every error names path:line:column.
class Lexer {
 public:
  explicit Lexer(TextReader& reader) : r_(reader) {}

  // Next token, moving over line ends. Empty text (eof) at the end of the file.
  Token next() {
    if (has_pending_) {
      has_pending_ = false;
      return pending_;
    }
    std::string_view t;
    for (;;) {
      if (have_line_ && r_.next_token(t)) return {t, r_.line_number(), r_.token_column(), false};
      if (!r_.next_line()) {
        have_line_ = false;
        return {{}, std::max(1, last_line_), last_length_ + 1, true};
      }
      have_line_ = true;
      last_line_ = r_.line_number();
      last_length_ = static_cast<int>(r_.line().size());
    }
  }

  // Next token on the current line; empty text (column = end of line) when the line is done.
  Token next_on_line() {
    if (has_pending_) {
      has_pending_ = false;
      return pending_;
    }
    std::string_view t;
    if (have_line_ && r_.next_token(t)) return {t, r_.line_number(), r_.token_column(), false};
    return {{}, std::max(1, last_line_), last_length_ + 1, false};
  }

  // Gives a token of the current line back (ignored when empty).
  void push_back(const Token& token) {
    pending_ = token;
    has_pending_ = !token.text.empty();
  }

  [[noreturn]] void fail(const Token& at, const std::string& expected,
                         const std::string& what_was_found) const {
    throw_expected(r_.path(), at.line, at.column, expected, what_was_found);
  }
  [[noreturn]] void expected(const Token& at, const std::string& what) const {
    fail(at, what, found(at));
  }
  [[noreturn]] void fail_message(const Token& at, const std::string& message) const {
    throw InputError(r_.path(), at.line, at.column, message);
  }

 private:
  TextReader& r_;
  bool have_line_ = false;
  int last_line_ = 0;
  int last_length_ = 0;
  Token pending_;
  bool has_pending_ = false;
};

struct Block {
  int bone;
  bool end_site;
  int open_line;
  enum Phase { NeedOffset, NeedChannels, Children } phase;
};

// What the two lines after MOTION say.
struct MotionHeader {
  long long frames = -1;
  int frames_line = 0;  // the line of "Frames:"
  Token frame_word;     // the 'Frame' of "Frame Time:"
  Token time_token;     // the Frame Time as written
  double frame_time = 0;
};

class BvhParser {
 public:
  BvhParser(std::string_view text, const std::string& path)
      : text_(text), reader_(path, text), lex_(reader_) {}

  Motion parse(const BvhOptions& options);

 private:
  Token statement() { return lex_.next(); }
  [[noreturn]] void expected(const Token& t, const std::string& what) { lex_.expected(t, what); }

  void parse_hierarchy();
  // Reads the name after ROOT / JOINT and the opening brace; returns the new bone index.
  int open_joint(const Token& keyword, int parent);
  void open_end_site(const Token& keyword, int parent);
  void read_open_brace(const std::string& what);
  void read_offset(Bone& bone);
  void read_channels(Bone& bone);
  void name_end_sites();
  void parse_motion(Motion& motion);
  void read_frame_count(MotionHeader& header);
  void read_frame_time(MotionHeader& header);
  void read_frame_lines(Motion& motion, const MotionHeader& header, std::size_t channels);
  void reject_lines_after_frames(const MotionHeader& header);
  [[noreturn]] void fail_value(int line, int column, std::size_t index, std::string_view token);

  std::string_view text_;
  TextReader reader_;
  Lexer lex_;
  Skeleton skeleton_;
  std::unordered_map<std::string, int> joint_lines_;  // name -> line of its ROOT/JOINT
  std::vector<Block> stack_;
};

void BvhParser::read_open_brace(const std::string& what) {
  Token t = statement();
  if (t.text != "{") expected(t, "'{' opening " + what);
}

int BvhParser::open_joint(const Token& keyword, int parent) {
  // The name is the rest of the line up to an optional '{' (names with spaces are kept).
  // Names may not contain braces or control characters (the writer could not keep them).
  auto check = [&](const Token& t) {
    for (char c : t.text)
      if (c == '{' || c == '}' || static_cast<unsigned char>(c) < 0x20 || c == 0x7f)
        lex_.fail(t, "a joint name after " + std::string(keyword.text) +
                         " (no braces or control characters)",
                  found(t));
  };
  std::string name;
  Token first = lex_.next_on_line();
  if (first.text.empty() || first.text == "{")
    lex_.fail(first, "a joint name after " + std::string(keyword.text), found(first));
  check(first);
  name = first.text;
  bool brace = false;
  for (;;) {
    Token t = lex_.next_on_line();
    if (t.text.empty()) break;
    if (t.text == "{") {
      brace = true;
      break;
    }
    check(t);
    name += ' ';
    name += t.text;
  }
  std::string what = std::string(keyword.text) + " " + describe_token(name);
  auto [it, inserted] = joint_lines_.emplace(name, keyword.line);
  if (!inserted)
    lex_.fail_message(first, "duplicate joint name " + describe_token(name) + " (first at line " +
                                 std::to_string(it->second) + "): joint names must be unique");
  if (!brace) read_open_brace(what);
  Bone bone;
  bone.name = std::move(name);
  bone.parent = parent;
  skeleton_.bones.push_back(std::move(bone));
  int index = static_cast<int>(skeleton_.bones.size()) - 1;
  stack_.push_back({index, false, keyword.line, Block::NeedOffset});
  return index;
}

void BvhParser::open_end_site(const Token& keyword, int parent) {
  Token site = lex_.next_on_line();
  if (!iequals(site.text, "Site")) lex_.fail(site, "'Site' after 'End'", found(site));
  Token t = lex_.next_on_line();
  if (t.text.empty()) {
    read_open_brace("End Site");
  } else if (t.text != "{") {
    lex_.fail(t, "'{' opening End Site", found(t));
  }
  Bone bone;
  bone.parent = parent;
  bone.end_site = true;
  skeleton_.bones.push_back(std::move(bone));
  stack_.push_back({static_cast<int>(skeleton_.bones.size()) - 1, true, keyword.line,
                    Block::NeedOffset});
}

void BvhParser::read_offset(Bone& bone) {
  static const char* const kAxis[] = {"x", "y", "z"};
  for (int i = 0; i < 3; ++i) {
    Token t = lex_.next_on_line();
    double v = 0;
    if (t.text.empty())
      lex_.fail(t, "OFFSET x y z (3 numbers)",
                "only " + std::to_string(i) + (i == 1 ? " number" : " numbers") + ", then end of line");
    if (!parse_double(t.text, v) || !std::isfinite(v)) {
      // A brace or keyword right after fewer than 3 numbers, or a bad number.
      lex_.fail(t, std::string("OFFSET ") + kAxis[i] + " (a finite number; OFFSET takes 3 numbers)",
                describe_token(t.text));
    }
    bone.offset[i] = v;
  }
  Token t = lex_.next_on_line();
  double v = 0;
  if (!t.text.empty() && parse_double(t.text, v))
    lex_.fail(t, "end of OFFSET after 3 numbers", describe_token(t.text) + " (a 4th number)");
  lex_.push_back(t);
}

void BvhParser::read_channels(Bone& bone) {
  Token count_token = lex_.next_on_line();
  long long count = -1;
  {
    std::string_view s = count_token.text;
    auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), count);
    if (s.empty() || ec != std::errc() || ptr != s.data() + s.size() || count < 0 || count > 6)
      lex_.fail(count_token, "a channel count from 0 to 6 after CHANNELS", found(count_token));
  }
  for (long long i = 0; i < count; ++i) {
    Token t = lex_.next_on_line();
    if (t.text.empty())
      lex_.fail(t, "CHANNELS " + std::to_string(count) + " to list " + std::to_string(count) +
                       " channel names",
                "only " + std::to_string(i) + ", then end of line");
    Channel c = Channel::Tx;
    if (!parse_channel(t.text, c))
      lex_.fail(t,
                "a channel name (Xposition, Yposition, Zposition, Xrotation, Yrotation or "
                "Zrotation)",
                "unknown channel " + describe_token(t.text));
    for (Channel d : bone.dofs)
      if (d == c) lex_.fail_message(t, "channel " + describe_token(t.text) + " listed twice in CHANNELS");
    bone.dofs.push_back(c);
  }
  Token t = lex_.next_on_line();
  Channel extra = Channel::Tx;
  if (!t.text.empty() && parse_channel(t.text, extra))
    lex_.fail(t, "CHANNELS " + std::to_string(count) + " to list " + std::to_string(count) +
                     " channel names",
              "more: " + describe_token(t.text));
  lex_.push_back(t);
}

void BvhParser::parse_hierarchy() {
  Token t = statement();
  if (!iequals(t.text, "HIERARCHY")) expected(t, "HIERARCHY");
  t = statement();
  if (!iequals(t.text, "ROOT")) expected(t, "ROOT");
  open_joint(t, -1);

  while (!stack_.empty()) {
    Block& top = stack_.back();
    Bone& bone = skeleton_.bones[top.bone];
    std::string what = top.end_site ? std::string("End Site (line ") + std::to_string(top.open_line) + ")"
                                    : describe_token(bone.name);
    t = statement();
    if (top.phase == Block::NeedOffset) {
      if (!iequals(t.text, "OFFSET")) expected(t, "OFFSET of " + what);
      read_offset(bone);
      top.phase = top.end_site ? Block::Children : Block::NeedChannels;
      continue;
    }
    if (top.phase == Block::NeedChannels) {
      if (!iequals(t.text, "CHANNELS")) expected(t, "CHANNELS of " + what);
      read_channels(bone);
      top.phase = Block::Children;
      continue;
    }
    if (t.text == "}") {
      stack_.pop_back();
      continue;
    }
    if (top.end_site) {
      if (iequals(t.text, "CHANNELS"))
        lex_.fail(t, "'}' closing " + what, "'CHANNELS' (an End Site has no channels)");
      if (iequals(t.text, "JOINT") || iequals(t.text, "End"))
        lex_.fail(t, "'}' closing " + what, found(t) + " (an End Site has no children)");
      if (t.text.empty() || iequals(t.text, "MOTION"))
        lex_.fail(t, "'}' closing " + what, found(t) + " (unbalanced braces)");
      expected(t, "'}' closing " + what);
    }
    if (iequals(t.text, "JOINT")) {
      open_joint(t, top.bone);
    } else if (iequals(t.text, "End")) {
      open_end_site(t, top.bone);
    } else if (t.text.empty() || iequals(t.text, "MOTION")) {
      lex_.fail(t, "'}' closing " + what + " opened at line " + std::to_string(top.open_line),
                found(t) + " (unbalanced braces)");
    } else if (iequals(t.text, "OFFSET") || iequals(t.text, "CHANNELS")) {
      lex_.fail(t, "JOINT, End Site or '}' in " + what, found(t) + " (a second " +
                                                           std::string(t.text) + ")");
    } else {
      expected(t, "JOINT, End Site or '}' in " + what);
    }
  }

  t = statement();
  if (iequals(t.text, "ROOT"))
    lex_.fail(t, "MOTION", "a second ROOT (more than one ROOT is not supported)");
  if (t.text == "}") lex_.fail(t, "MOTION", "'}' (unbalanced braces: nothing left to close)");
  if (!iequals(t.text, "MOTION")) expected(t, "MOTION");
  name_end_sites();
}

// End Sites are named "<parent>_End", then "_End2", ... so that no name repeats (also not a
// joint name that happens to end in "_End"). Named after the whole hierarchy is known.
void BvhParser::name_end_sites() {
  std::unordered_set<std::string> used;
  for (const Bone& b : skeleton_.bones)
    if (!b.end_site) used.insert(b.name);
  std::unordered_map<std::string, int> next_suffix;  // per base: where the search resumes (linear, not quadratic)
  for (Bone& b : skeleton_.bones) {
    if (!b.end_site) continue;
    std::string base = skeleton_.bones[b.parent].name + "_End";
    std::string name = base;
    int& k = next_suffix.try_emplace(base, 2).first->second;
    while (used.count(name)) name = base + std::to_string(k++);
    used.insert(name);
    b.name = std::move(name);
  }
}

void BvhParser::fail_value(int line, int column, std::size_t index, std::string_view token) {
  // Which joint channel the bad value belongs to, for the message.
  std::size_t n = 0;
  std::string channel;
  for (const Bone& b : skeleton_.bones) {
    if (index < n + b.dofs.size()) {
      channel = b.name + " " + channel_name_bvh(b.dofs[index - n]);
      break;
    }
    n += b.dofs.size();
  }
  throw_expected(reader_.path(), line, column,
                 "a finite number for value " + std::to_string(index + 1) + " of " +
                     std::to_string(skeleton_.channel_count()) + " (" + channel + ")",
                 describe_token(token));
}

void BvhParser::parse_motion(Motion& motion) {
  MotionHeader header;
  read_frame_count(header);
  read_frame_time(header);
  motion.fps = bvh_fps(header.frame_time);
  motion.header_lines.assign(1, std::string(header.time_token.text));
  motion.frame_count = static_cast<int>(header.frames);

  const std::size_t channels = static_cast<std::size_t>(skeleton_.channel_count());
  if (channels == 0)
    lex_.fail_message(header.frame_word,
                      "the hierarchy declares no channels, so the motion has no values");

  // Reserve what the claim needs, but never more than the remaining text could hold
  // (each value takes at least 2 bytes), so a corrupt Frames cannot exhaust memory.
  const std::size_t claimed = static_cast<std::size_t>(header.frames) * channels;
  motion.values.clear();
  motion.values.reserve(std::min(claimed, text_.size() / 2 + channels));
  read_frame_lines(motion, header, channels);
  reject_lines_after_frames(header);
}

// "Frames: N".
void BvhParser::read_frame_count(MotionHeader& header) {
  Token t = statement();
  if (!iequals(t.text, "Frames:")) {
    if (iequals(t.text, "Frames"))
      lex_.fail(t, "'Frames:' (with the colon)", found(t));
    expected(t, "'Frames:' (the frame count)");
  }
  Token frames_token = lex_.next_on_line();
  long long frames = -1;
  {
    std::string_view s = frames_token.text;
    auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), frames);
    bool ok = !s.empty() && ec == std::errc() && ptr == s.data() + s.size();
    if (!ok && ec == std::errc::result_out_of_range) frames = LLONG_MAX, ok = true;
    if (!ok || frames < 0)
      lex_.fail(frames_token, "Frames (a non-negative integer)", found(frames_token));
    if (frames > INT_MAX)
      lex_.fail(frames_token, "Frames (at most " + std::to_string(INT_MAX) + ")",
                describe_token(frames_token.text));
  }
  header.frames = frames;
  header.frames_line = t.line;
  Token tail = lex_.next_on_line();
  if (!tail.text.empty()) lex_.fail(tail, "end of line after the frame count", describe_token(tail.text));
}

// "Frame Time: T", seconds per frame.
void BvhParser::read_frame_time(MotionHeader& header) {
  Token t = statement();
  if (!iequals(t.text, "Frame")) expected(t, "'Frame Time:' (seconds per frame)");
  Token time_word = lex_.next_on_line();
  if (!iequals(time_word.text, "Time:")) lex_.fail(time_word, "'Time:' after 'Frame'", found(time_word));
  Token time_token = lex_.next_on_line();
  double frame_time = 0;
  if (time_token.text.empty() || !parse_double(time_token.text, frame_time) ||
      !std::isfinite(frame_time) || frame_time <= 0 || !std::isfinite(1.0 / frame_time))
    lex_.fail(time_token, "Frame Time (a positive finite number of seconds)", found(time_token));
  Token tail = lex_.next_on_line();
  if (!tail.text.empty()) lex_.fail(tail, "end of line after Frame Time", describe_token(tail.text));
  header.frame_word = t;
  header.time_token = time_token;
  header.frame_time = frame_time;
}

// One line of `channels` finite values per frame, into motion.values.
void BvhParser::read_frame_lines(Motion& motion, const MotionHeader& header, std::size_t channels) {
  const long long frames = header.frames;
  const int frames_line = header.frames_line;
  const int first_motion_line = header.time_token.line + 1;
  const std::string expected_count = "expected " + std::to_string(channels) + " values";
  std::string_view token;
  for (long long f = 0; f < frames; ++f) {
    if (!reader_.next_line() || (is_blank(reader_.line()) && [&] {
          // A blank line: fine only when nothing but blank lines follows (then truncated).
          TextReader probe = reader_;
          while (probe.next_line())
            if (!is_blank(probe.line())) return false;
          return true;
        }())) {
      // Reported at the line where the missing frame should be.
      throw InputError(reader_.path(), first_motion_line + static_cast<int>(f), 1,
                       "truncated: expected " + std::to_string(frames) + " frames (Frames: at line " +
                           std::to_string(frames_line) + "), found " + std::to_string(f));
    }
    std::size_t n = 0;
    while (reader_.next_token(token)) {
      if (n == channels) {
        int column = reader_.token_column();
        std::size_t total = n + 1;
        while (reader_.next_token(token)) ++total;
        throw InputError(reader_.path(), reader_.line_number(), column,
                         expected_count + ", found " + std::to_string(total) + " (frame " +
                             std::to_string(f + 1) + "; one line per frame)");
      }
      double v;
      if (!parse_double(token, v) || !std::isfinite(v))
        fail_value(reader_.line_number(), reader_.token_column(), n, token);
      motion.values.push_back(v);
      ++n;
    }
    if (n != channels)
      throw InputError(reader_.path(), reader_.line_number(),
                       static_cast<int>(reader_.line().size()) + 1,
                       expected_count + ", found " + std::to_string(n) + " (frame " +
                           std::to_string(f + 1) + "; one line per frame)");
  }
}

// After the last frame: blank lines only.
void BvhParser::reject_lines_after_frames(const MotionHeader& header) {
  const long long frames = header.frames;
  const int frames_line = header.frames_line;
  std::string_view token;
  while (reader_.next_line()) {
    if (is_blank(reader_.line())) continue;
    reader_.next_token(token);
    throw InputError(reader_.path(), reader_.line_number(), reader_.token_column(),
                     "more motion lines than Frames: expected " + std::to_string(frames) +
                         " frames (Frames: at line " + std::to_string(frames_line) +
                         "), found another motion line");
  }
}

Motion BvhParser::parse(const BvhOptions& options) {
  if (!options.guess_unit && !BvhOptions::valid_cm_per_unit(options.cm_per_unit))
    contract_violated("parse_bvh", "BvhOptions::cm_per_unit in [1e-4, 1e4]");
  skeleton_.format = SkeletonFormat::Bvh;
  skeleton_.name = std::filesystem::path(reader_.path()).stem().string();
  skeleton_.cm_per_unit = options.cm_per_unit;
  parse_hierarchy();
  Motion motion;
  parse_motion(motion);
  if (options.guess_unit)
    skeleton_.cm_per_unit = guess_bvh_unit(skeleton_, motion.frame_count > 0 ? motion.values.data() : nullptr).cm_per_unit;
  motion.skeleton = std::make_shared<const Skeleton>(std::move(skeleton_));
  return motion;
}

}  // namespace

BvhUnitGuess guess_bvh_unit(const Skeleton& skeleton, const double* first_frame) {
  Skeleton units = skeleton;  // measured in file units
  units.cm_per_unit = 1.0;
  const ForwardKinematics fk(units);
  auto extent = [&](const std::vector<double>& frame) {
    Pose pose;
    fk.compute(frame.data(), pose);
    Eigen::Vector3d lo = pose.position[0], hi = pose.position[0];
    for (const Eigen::Vector3d& p : pose.position) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
    return (hi - lo).maxCoeff();
  };
  BvhUnitGuess g;
  g.extent_units = extent(rest_frame(units));
  if (!(g.extent_units > 1e-9) && first_frame)
    g.extent_units = extent(std::vector<double>(first_frame, first_frame + units.channel_count()));
  if (!(g.extent_units > 1e-9) || !std::isfinite(g.extent_units)) return g;  // nothing to measure: cm, unsure
  struct Unit {
    const char* name;
    double cm;
  };
  static constexpr Unit kUnits[] = {{"mm", 0.1}, {"cm", 1.0}, {"inch", 2.54}, {"m", 100.0}};
  constexpr double kHumanCm = 170;
  double best = HUGE_VAL, second = HUGE_VAL;
  for (const Unit& u : kUnits) {
    const double miss = std::fabs(std::log(g.extent_units * u.cm / kHumanCm));
    if (miss < best) {
      second = best, best = miss;
      g.cm_per_unit = u.cm, g.unit = u.name;
    } else if (miss < second) {
      second = miss;
    }
  }
  // Within 2.2× of a human size, and the next unit at least 1.65× further off.
  g.sure = best < std::log(2.2) && second - best > 0.5;
  return g;
}

double bvh_fps(double frame_time) {
  const double fps = 1.0 / frame_time;
  const double rounded = std::round(fps);
  if (rounded > 0 && std::fabs(fps - rounded) <= 1e-4 * rounded) return rounded;
  return fps;
}

Motion parse_bvh(std::string_view text, const std::string& path, const BvhOptions& options) {
  if (text.size() >= 3 && static_cast<unsigned char>(text[0]) == 0xEF &&
      static_cast<unsigned char>(text[1]) == 0xBB && static_cast<unsigned char>(text[2]) == 0xBF)
    text.remove_prefix(3);  // UTF-8 byte order mark
  BvhParser parser(text, path);
  return parser.parse(options);
}

Motion read_bvh(const std::string& path, const BvhOptions& options) {
  std::string text = read_file(path);
  return parse_bvh(text, path, options);
}

}  // namespace mocapz
