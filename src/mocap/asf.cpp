// Acclaim ASF reader (the writer is asf_writer.cpp). Line oriented: a section starts with a `:keyword` at the
// start of a line; keywords are case-insensitive, bone names are not.
#include "mocap/asf.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <unordered_map>

#include "mocap/error.hpp"
#include "mocap/rotation.hpp"
#include "mocap/text_reader.hpp"
#include "asf_tokens.hpp"

namespace mocapz {
namespace {

using namespace asf_tokens;

struct BoneSource {
  int begin_line = 0;
  int name_line = 0;
};

struct AsfParser {
  TextReader in;
  Skeleton sk;
  std::vector<BoneSource> sources;  // parallel to sk.bones (in :bonedata order)
  std::unordered_map<std::string, int> index;
  bool pending = false;  // the current line has not been consumed yet
  bool seen_version = false, seen_name = false, seen_units = false, seen_doc = false,
       seen_root = false, seen_bonedata = false, seen_hierarchy = false;

  AsfParser(std::string_view text, const std::string& path) : in(path, text) {}

  [[noreturn]] void fail_at(int line, int column, const std::string& message) const {
    throw InputError(in.path(), std::max(1, line), std::max(1, column), message);
  }
  [[noreturn]] void fail_eof(const std::string& expected) const {
    throw_expected(in.path(), std::max(1, in.line_number()), 1, expected, "end of file");
  }

  // Next line that is neither blank nor a comment; false at end of text.
  bool next_content_line() {
    if (pending) {
      pending = false;
      return true;
    }
    while (in.next_line()) {
      std::string_view t = trim(in.line());
      if (t.empty() || t.front() == '#') continue;
      return true;
    }
    return false;
  }
  bool current_is_section() const {
    std::string_view t = trim(in.line());
    return !t.empty() && t.front() == ':';
  }

  // Radians to degrees; a value too large to be finite in degrees is an error here.
  double to_deg(double v) const { return angle_in_degrees(in, sk.asf_angle_radians, v); }

  void parse() {
    sk.format = SkeletonFormat::Asf;
    sk.asf_version = "1.10";
    Bone root;
    root.name = "root";
    root.parent = -1;
    root.asf_id = 0;
    sk.bones.push_back(root);
    sources.push_back({});
    index.emplace("root", 0);

    read_header_comments();
    bool units_before_angles = true;  // :units must precede anything holding angles
    while (next_content_line()) {
      std::string_view keyword;
      in.next_token(keyword);
      if (keyword.empty() || keyword.front() != ':')
        in.fail("a section keyword (:version :name :units :documentation :root :bonedata "
                ":hierarchy)",
                keyword);
      std::string k = ascii_lower(keyword);
      auto once = [&](bool& seen) {
        if (seen) in.fail_message("section " + std::string(keyword) + " appears twice");
        seen = true;
      };
      if (k == ":version") {
        once(seen_version);
        std::string_view v = in.rest_of_line();
        if (v.empty()) in.fail("a version after :version", v);
        sk.asf_version = std::string(v);
      } else if (k == ":name") {
        once(seen_name);
        std::string_view v = in.rest_of_line();
        if (v.empty()) in.fail("a skeleton name after :name", v);
        sk.name = std::string(v);
      } else if (k == ":units") {
        once(seen_units);
        if (!units_before_angles)
          in.fail_message(":units must come before :root and :bonedata (angles depend on it)");
        parse_units();
      } else if (k == ":documentation") {
        once(seen_doc);
        parse_documentation();
      } else if (k == ":root") {
        once(seen_root);
        units_before_angles = false;
        parse_root();
      } else if (k == ":bonedata") {
        once(seen_bonedata);
        units_before_angles = false;
        parse_bonedata();
      } else if (k == ":hierarchy") {
        once(seen_hierarchy);
        if (!seen_bonedata) in.fail(":bonedata before :hierarchy", keyword);
        parse_hierarchy();
      } else {
        in.fail("a section keyword (:version :name :units :documentation :root :bonedata "
                ":hierarchy)",
                keyword);
      }
    }
    if (!seen_units) fail_eof("a :units section (length and angle)");
    if (!seen_root) fail_eof("a :root section");
    if (!seen_bonedata) fail_eof("a :bonedata section");
    if (!seen_hierarchy) fail_eof("a :hierarchy section");
    order_bones();
  }

  // Leading comment lines, up to the first line of the first section (left pending).
  void read_header_comments() {
    bool have_line = false;
    while (in.next_line()) {
      std::string_view t = trim(in.line());
      if (t.empty()) continue;
      if (t.front() == '#') {
        sk.header_comments.emplace_back(in.line());
        continue;
      }
      have_line = true;
      break;
    }
    if (!have_line) fail_eof("an ASF file (:version, :units, :root, :bonedata, :hierarchy)");
    pending = true;
  }

  void parse_units() {
    bool have_length = false, have_angle = false, have_mass = false;
    auto handle_pairs = [&]() {
      std::string_view key;
      while (in.next_token(key)) {
        std::string k = ascii_lower(key);
        auto dup = [&](bool& seen) {
          if (seen) in.fail_message("unit " + describe_token(key) + " given twice in :units");
          seen = true;
        };
        if (k == "mass") {
          dup(have_mass);
          sk.asf_mass = read_single(in, "the mass unit");
        } else if (k == "length") {
          dup(have_length);
          double v = read_single(in, "the length unit");
          if (!(v > 0)) in.fail("a positive length unit", number_text(v));
          sk.asf_length = v;
          sk.cm_per_unit = 2.54 / v;
        } else if (k == "angle") {
          dup(have_angle);
          std::string_view a = in.require_token("an angle unit (deg or rad)");
          if (iequals(a, "deg")) {
            sk.asf_angle_radians = false;
          } else if (iequals(a, "rad")) {
            sk.asf_angle_radians = true;
          } else {
            in.fail("an angle unit (deg or rad)", a);
          }
        } else {
          in.fail("a unit (mass, length or angle) in :units", key);
        }
      }
    };
    int units_line = in.line_number();
    handle_pairs();
    while (next_content_line()) {
      if (current_is_section()) {
        pending = true;
        break;
      }
      handle_pairs();
    }
    if (!have_length) fail_at(units_line, 1, "expected 'length' in :units, found none");
    if (!have_angle) fail_at(units_line, 1, "expected 'angle deg' or 'angle rad' in :units, found none");
  }

  // One finite number token (not necessarily ending the line).
  static double read_single(TextReader& r, const std::string& what) {
    std::string_view t = r.require_token(what);
    double v = 0;
    if (!parse_double(t, v) || !std::isfinite(v)) r.fail(what + " (a finite number)", t);
    return v;
  }

  void parse_documentation() {
    std::string_view rest = in.rest_of_line();
    if (!rest.empty()) sk.asf_documentation.emplace_back(rest);
    // Verbatim, including blank and '#' lines, up to the next section keyword.
    while (in.next_line()) {
      if (current_is_section()) {
        pending = true;
        return;
      }
      sk.asf_documentation.emplace_back(in.line());
    }
    // Trailing blank lines at end of file are not documentation.
    while (!sk.asf_documentation.empty() && trim(sk.asf_documentation.back()).empty())
      sk.asf_documentation.pop_back();
  }

  void parse_root() {
    Bone& root = sk.bones[0];
    int root_line = in.line_number();
    if (!in.at_line_end()) in.fail("end of line after :root", in.rest_of_line());
    bool have_order = false, have_axis = false, have_position = false, have_orientation = false;
    while (next_content_line()) {
      if (current_is_section()) {
        pending = true;
        break;
      }
      std::string_view key;
      in.next_token(key);
      std::string k = ascii_lower(key);
      auto dup = [&](bool& seen) {
        if (seen) in.fail_message(describe_token(key) + " given twice in :root");
        seen = true;
      };
      if (k == "order") {
        dup(have_order);
        root.dofs = read_dofs(in, "the root");
        // The root is a point, not a bone: it has no length for `l` to change.
        for (Channel c : root.dofs)
          if (is_length(c)) in.fail_message("the root's order lists 'l' (a bone's length change): the root has no length");
      } else if (k == "axis") {
        dup(have_axis);
        std::string_view t = in.require_token("the root axis order (e.g. XYZ)");
        root.axis_order = parse_axis_order(in, t, "the root");
        if (!in.at_line_end()) in.fail("end of line after the root axis order", in.rest_of_line());
      } else if (k == "position") {
        dup(have_position);
        auto v = read_values<3>(in, "the root position");
        sk.root_position = Eigen::Vector3d(v[0], v[1], v[2]);
      } else if (k == "orientation") {
        dup(have_orientation);
        auto v = read_values<3>(in, "the root orientation");
        root.axis_deg = Eigen::Vector3d(to_deg(v[0]), to_deg(v[1]), to_deg(v[2]));
      } else {
        in.fail("a :root entry (order, axis, position or orientation)", key);
      }
    }
    if (!have_order) fail_at(root_line, 1, "expected 'order' in :root, found none");
    if (!have_axis) fail_at(root_line, 1, "expected 'axis' in :root, found none");
    if (!have_position) fail_at(root_line, 1, "expected 'position' in :root, found none");
    if (!have_orientation) fail_at(root_line, 1, "expected 'orientation' in :root, found none");
  }

  void parse_bonedata() {
    if (!in.at_line_end()) in.fail("end of line after :bonedata", in.rest_of_line());
    while (next_content_line()) {
      if (current_is_section()) {
        pending = true;
        return;
      }
      std::string_view t;
      in.next_token(t);
      if (!iequals(t, "begin")) in.fail("'begin' of a bone or the next section in :bonedata", t);
      if (!in.at_line_end()) in.fail("end of line after 'begin'", in.rest_of_line());
      parse_bone();
    }
  }

  // A :bonedata bone while it is read: what it has so far, and where it began.
  struct BoneDraft {
    Bone b;
    BoneSource src;
    bool have_id = false, have_name = false, have_direction = false, have_length = false,
         have_axis = false, have_dof = false, have_limits = false;
    int limits_line = 0;
    std::size_t want_limits = 0;

    // How messages name the bone: by name once it has one.
    std::string owner() const {
      return have_name ? "bone " + b.name : "the bone begun at line " + std::to_string(src.begin_line);
    }
  };

  void parse_bone() {
    BoneDraft d;
    d.src.begin_line = in.line_number();
    d.b.asf_id = static_cast<int>(sk.bones.size());
    while (read_bone_line(d)) {
    }
    check_bone_complete(d);
    index.emplace(d.b.name, static_cast<int>(sk.bones.size()));
    sk.bones.push_back(std::move(d.b));
    sources.push_back(d.src);
  }

  // One line of a bone: a keyword and its values, or more limits pairs. False after 'end'.
  bool read_bone_line(BoneDraft& d) {
    if (!next_content_line())
      fail_eof("'end' of " + d.owner() + " (begun at line " + std::to_string(d.src.begin_line) + ")");
    if (current_is_section()) {
      std::string_view t;
      in.next_token(t);
      in.fail("'end' of " + d.owner() + " (begun at line " + std::to_string(d.src.begin_line) + ")", t);
    }
    std::string_view key;
    in.next_token(key);
    if (key.front() == '(') {
      if (!d.have_limits) in.fail("a bone keyword in " + d.owner(), key);
      read_limit_pairs(in, d.b, d.want_limits, d.owner(), key, sk.asf_angle_radians);
      return true;
    }
    check_limits_complete(d);
    return read_bone_keyword(d, key);
  }

  // The limits end at the next keyword: one pair per dof by then.
  void check_limits_complete(const BoneDraft& d) const {
    if (d.have_limits && d.b.limits.size() != d.want_limits)
      fail_at(d.limits_line, 1,
              "expected " + std::to_string(d.want_limits) +
                  (d.want_limits == 1 ? " limit" : " limits") + " (one per dof of " + d.owner() +
                  "), found " + std::to_string(d.b.limits.size()));
  }

  // A keyword line of a bone (each keyword once); false for 'end'.
  bool read_bone_keyword(BoneDraft& d, std::string_view key) {
    Bone& b = d.b;
    std::string k = ascii_lower(key);
    auto dup = [&](bool& seen) {
      if (seen) in.fail_message(describe_token(key) + " given twice in " + d.owner());
      seen = true;
    };
    if (k == "end") {
      if (!in.at_line_end()) in.fail("end of line after 'end'", in.rest_of_line());
      return false;
    } else if (k == "begin") {
      in.fail("'end' of " + d.owner() + " (begun at line " + std::to_string(d.src.begin_line) + ")", key);
    } else if (k == "id") {
      dup(d.have_id);
      long long id = in.read_integer("a bone id (an integer)");
      if (id < 0 || id > 1000000000) in.fail("a bone id between 0 and 1e9", std::to_string(id));
      b.asf_id = static_cast<int>(id);
      if (!in.at_line_end()) in.fail("end of line after the bone id", in.rest_of_line());
    } else if (k == "name") {
      dup(d.have_name);
      read_bone_name(d);
    } else if (k == "direction") {
      dup(d.have_direction);
      auto v = read_values<3>(in, "direction of " + d.owner());
      b.direction = Eigen::Vector3d(v[0], v[1], v[2]);
    } else if (k == "length") {
      dup(d.have_length);
      b.length = read_one_value(in, "length of " + d.owner());
      if (b.length < 0) in.fail("a length >= 0 for " + d.owner(), number_text(b.length));
    } else if (k == "axis") {
      dup(d.have_axis);
      read_bone_axis(d);
    } else if (k == "dof") {
      dup(d.have_dof);
      b.dofs = read_dofs(in, d.owner());
    } else if (k == "limits") {
      dup(d.have_limits);
      if (!d.have_dof) in.fail("'dof' before 'limits' in " + d.owner(), key);
      d.want_limits = b.dofs.size();
      d.limits_line = in.line_number();
      read_limit_pairs(in, b, d.want_limits, d.owner(), {}, sk.asf_angle_radians);
    } else {
      // Unknown per-bone keyword (bodymass, cofmass, ...): kept verbatim.
      std::string line(key);
      std::string_view rest = in.rest_of_line();
      if (!rest.empty()) line += " " + std::string(rest);
      b.extra_lines.push_back(line);
    }
    return true;
  }

  // The rest of a 'name' line: a new name, not the reserved 'root'.
  void read_bone_name(BoneDraft& d) {
    std::string_view name = in.require_token("a bone name");
    int col = in.token_column();
    if (!in.at_line_end()) in.fail("end of line after the bone name", in.rest_of_line());
    if (name == "root")
      fail_at(in.line_number(), col, "bone name 'root' is reserved for the :root section");
    auto it = index.find(std::string(name));
    if (it != index.end())
      fail_at(in.line_number(), col,
              "duplicate bone name " + describe_token(name) + " (first defined at line " +
                  std::to_string(sources[it->second].name_line) + ")");
    d.b.name = std::string(name);
    d.src.name_line = in.line_number();
  }

  // The rest of an 'axis' line: 3 finite angles and an axis order (e.g. 0 0 20 XYZ).
  void read_bone_axis(BoneDraft& d) {
    std::vector<std::string_view> toks;
    std::vector<int> cols;
    std::string_view t;
    while (in.next_token(t)) {
      toks.push_back(t);
      cols.push_back(in.token_column());
    }
    if (toks.size() != 4)
      fail_at(in.line_number(), in.token_column(),
              "expected 3 axis angles and an axis order (e.g. 0 0 20 XYZ) for " + d.owner() +
                  ", found " + std::to_string(toks.size()) + " values");
    for (int i = 0; i < 3; ++i) {
      double v = 0;
      if (!parse_double(toks[i], v) || !std::isfinite(v))
        throw_expected(in.path(), in.line_number(), cols[i],
                       "axis angle " + std::to_string(i + 1) + " of " + d.owner() +
                           " (a finite number)",
                       describe_token(toks[i]));
      d.b.axis_deg[i] = to_deg(v);
    }
    const std::string order = axis_order(toks[3]);
    if (order.empty())
      throw_expected(in.path(), in.line_number(), cols[3],
                     "an axis order (a permutation of XYZ) for " + d.owner(),
                     describe_token(toks[3]));
    d.b.axis_order = order;
  }

  // After 'end': a name, a direction, a length and an axis, and a direction for any length.
  void check_bone_complete(const BoneDraft& d) {
    const Bone& b = d.b;
    if (!d.have_name)
      in.fail("a 'name' in the bone begun at line " + std::to_string(d.src.begin_line), "end");
    auto missing = [&](bool have, const char* what) {
      if (!have)
        in.fail("'" + std::string(what) + "' in " + d.owner() + " (begun at line " +
                    std::to_string(d.src.begin_line) + ")",
                "end");
    };
    missing(d.have_direction, "direction");
    missing(d.have_length, "length");
    missing(d.have_axis, "axis");
    if (b.length != 0 && b.direction.isZero(0))
      fail_at(d.src.name_line, 1,
              "bone " + b.name + " has a zero direction but a nonzero length " +
                  number_text(b.length));
  }

  void parse_hierarchy() {
    if (!in.at_line_end()) in.fail("end of line after :hierarchy", in.rest_of_line());
    int hierarchy_line = in.line_number();
    const std::size_t n = sk.bones.size();
    std::vector<int> attach_line(n, 0);
    for (std::size_t i = 1; i < n; ++i) sk.bones[i].parent = -2;  // not attached yet
    if (!next_content_line()) fail_eof("'begin' of :hierarchy");
    {
      std::string_view t;
      in.next_token(t);
      if (!iequals(t, "begin")) in.fail("'begin' after :hierarchy", t);
      if (!in.at_line_end()) in.fail("end of line after 'begin'", in.rest_of_line());
    }
    auto lookup = [&](std::string_view name) {
      auto it = index.find(std::string(name));
      if (it == index.end())
        in.fail_message("unknown bone " + describe_token(name) +
                        " in :hierarchy (not defined in :bonedata)");
      return it->second;
    };
    for (;;) {
      if (!next_content_line())
        fail_eof("'end' of :hierarchy (begun at line " + std::to_string(hierarchy_line) + ")");
      std::string_view first;
      in.next_token(first);
      if (first.front() == ':')
        in.fail("'end' of :hierarchy (begun at line " + std::to_string(hierarchy_line) + ")",
                first);
      if (iequals(first, "end")) {
        if (!in.at_line_end()) in.fail("end of line after 'end'", in.rest_of_line());
        break;
      }
      int parent = lookup(first);
      std::string_view child_name;
      int children = 0;
      while (in.next_token(child_name)) {
        int child = lookup(child_name);
        ++children;
        if (child == 0) in.fail_message("bone 'root' cannot be a child (of " + describe_token(first) + ")");
        Bone& c = sk.bones[static_cast<std::size_t>(child)];
        if (c.parent != -2)
          in.fail_message("bone " + describe_token(child_name) + " has two parents: " +
                          describe_token(sk.bones[static_cast<std::size_t>(c.parent)].name) +
                          " (line " + std::to_string(attach_line[static_cast<std::size_t>(child)]) +
                          ") and " + describe_token(first));
        // A cycle: the child is the parent itself or one of its ancestors.
        // (the message is built only for a real cycle: building it on every walk was cubic)
        for (int a = parent; a >= 0; a = sk.bones[static_cast<std::size_t>(a)].parent) {
          if (a == child) {
            std::string chain = std::string(child_name);
            for (int b = parent; b != child; b = sk.bones[static_cast<std::size_t>(b)].parent)
              chain = sk.bones[static_cast<std::size_t>(b)].name + " -> " + chain;
            in.fail_message("hierarchy cycle: " + sk.bones[static_cast<std::size_t>(child)].name + " -> " + chain);
          }
          if (sk.bones[static_cast<std::size_t>(a)].parent == -2) break;
        }
        c.parent = parent;
        attach_line[static_cast<std::size_t>(child)] = in.line_number();
      }
      if (children == 0) in.fail("at least one child of " + describe_token(first), child_name);
    }
    // Every bone must hang from the root (cycles are caught above, so following parents ends
    // either at the root or at a bone that was never attached).
    for (std::size_t i = 1; i < n; ++i) {
      if (sk.bones[i].parent == -2)
        fail_at(in.line_number(), 1,
                "bone " + describe_token(sk.bones[i].name) + " (defined at line " +
                    std::to_string(sources[i].name_line) + ") is never attached to the hierarchy");
    }
  }

  // Parents before children: keep the :bonedata order when it already is one, otherwise
  // the stable topological order (always the smallest-index ready bone next).
  void order_bones() {
    const std::size_t n = sk.bones.size();
    bool ok = true;
    for (std::size_t i = 1; i < n; ++i)
      if (sk.bones[i].parent >= static_cast<int>(i)) ok = false;
    if (ok) return;
    std::vector<int> new_index(n, -1);
    std::vector<int> order;
    order.reserve(n);
    std::vector<bool> placed(n, false);
    while (order.size() < n) {
      for (std::size_t i = 0; i < n; ++i) {
        if (placed[i]) continue;
        int p = sk.bones[i].parent;
        if (p < 0 || placed[static_cast<std::size_t>(p)]) {
          placed[i] = true;
          new_index[i] = static_cast<int>(order.size());
          order.push_back(static_cast<int>(i));
          break;
        }
      }
    }
    std::vector<Bone> bones;
    bones.reserve(n);
    for (int old : order) {
      Bone b = std::move(sk.bones[static_cast<std::size_t>(old)]);
      if (b.parent >= 0) b.parent = new_index[static_cast<std::size_t>(b.parent)];
      bones.push_back(std::move(b));
    }
    sk.bones = std::move(bones);
  }
};

}  // namespace

Skeleton parse_asf(std::string_view text, const std::string& path) {
  AsfParser parser(text, path);
  parser.parse();
  return std::move(parser.sk);
}

Skeleton read_asf(const std::string& path) { return parse_asf(read_file(path), path); }

}  // namespace mocapz
