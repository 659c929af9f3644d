// Acclaim ASF writer: the skeleton model back to text that parse_asf reads to the same
// values, bit for bit (numbers in their shortest round-trip form).
#include <string>

#include "mocap/asf.hpp"
#include "mocap/rotation.hpp"
#include "mocap/text_reader.hpp"

namespace mocapz {
namespace {

// An angle of the model (degrees) in the file's unit.
void append_angle(std::string& out, bool rad, double deg) {
  append_number(out, rad ? deg_to_rad_exact(deg) : deg);
}

// " x y z": a position or direction as written.
void append_vector(std::string& out, const Eigen::Vector3d& v) {
  for (int i = 0; i < 3; ++i) {
    out += ' ';
    append_number(out, v[i]);
  }
}

// " ax ay az": axis angles in the file's unit.
void append_angles(std::string& out, bool rad, const Eigen::Vector3d& deg) {
  for (int i = 0; i < 3; ++i) {
    out += ' ';
    append_angle(out, rad, deg[i]);
  }
}

// The header comments and the :version, :name, :units and :documentation sections.
void write_preamble(std::string& out, const Skeleton& sk) {
  const bool rad = sk.asf_angle_radians;
  for (const std::string& c : sk.header_comments) {
    out += c;
    out += '\n';
  }
  out += ":version ";
  out += sk.asf_version.empty() ? std::string("1.10") : sk.asf_version;
  out += '\n';
  if (!sk.name.empty()) {
    out += ":name ";
    out += sk.name;
    out += '\n';
  }
  out += ":units\n  mass ";
  append_number(out, sk.asf_mass);
  out += "\n  length ";
  append_number(out, sk.asf_length);
  out += rad ? "\n  angle rad\n" : "\n  angle deg\n";
  if (!sk.asf_documentation.empty()) {
    out += ":documentation\n";
    for (const std::string& d : sk.asf_documentation) {
      out += d;
      out += '\n';
    }
  }
}

void write_root(std::string& out, const Skeleton& sk) {
  const Bone& root = sk.bones.at(0);
  out += ":root\n   order";
  for (Channel c : root.dofs) {
    out += ' ';
    out += ascii_upper(channel_name_asf(c));
  }
  out += "\n   axis ";
  out += root.axis_order;
  out += "\n   position";
  append_vector(out, sk.root_position);
  out += "\n   orientation";
  append_angles(out, sk.asf_angle_radians, root.axis_deg);
}

// A bone's limits, one pair per line; the pairs of rotation dofs are angles.
void write_limits(std::string& out, const Bone& b, bool rad) {
  for (std::size_t k = 0; k < b.limits.size(); ++k) {
    out += k == 0 ? "     limits (" : "            (";
    bool r = k < b.dofs.size() && is_rotation(b.dofs[k]);
    auto lim = [&](double v) {
      if (r)
        append_angle(out, rad, v);
      else
        append_number(out, v);
    };
    lim(b.limits[k].min);
    out += ' ';
    lim(b.limits[k].max);
    out += ")\n";
  }
}

// One bone of :bonedata, from 'begin' to 'end'.
void write_bone(std::string& out, const Bone& b, bool rad) {
  out += "  begin\n     id ";
  out += std::to_string(b.asf_id);
  out += "\n     name ";
  out += b.name;
  out += "\n     direction";
  append_vector(out, b.direction);
  out += "\n     length ";
  append_number(out, b.length);
  out += "\n     axis";
  append_angles(out, rad, b.axis_deg);
  out += ' ';
  out += b.axis_order;
  out += '\n';
  if (!b.dofs.empty()) {
    out += "     dof";
    for (Channel c : b.dofs) {
      out += ' ';
      out += channel_name_asf(c);
    }
    out += '\n';
  }
  write_limits(out, b, rad);
  for (const std::string& e : b.extra_lines) {
    out += "     ";
    out += e;
    out += '\n';
  }
  out += "  end\n";
}

void write_hierarchy(std::string& out, const Skeleton& sk) {
  out += ":hierarchy\n  begin\n";
  // Each parent's children in bone order, listed once: linear in the bones (a loop over the
  // bones for every parent was quadratic: 20,000 bones took seconds).
  const std::size_t n = sk.bones.size();
  std::vector<std::vector<std::size_t>> children(n);
  for (std::size_t c = 0; c < n; ++c) {
    const int parent = sk.bones[c].parent;
    if (parent >= 0 && static_cast<std::size_t>(parent) < n) children[static_cast<std::size_t>(parent)].push_back(c);
  }
  for (std::size_t p = 0; p < n; ++p) {
    if (children[p].empty()) continue;
    out += "    ";
    out += p == 0 ? std::string("root") : sk.bones[p].name;  // bones[0] is the :root section
    for (std::size_t c : children[p]) {
      out += ' ';
      out += sk.bones[c].name;
    }
    out += '\n';
  }
  out += "  end\n";
}

}  // namespace

std::string write_asf(const Skeleton& sk) {
  std::string out;
  out.reserve(8192);
  write_preamble(out, sk);
  write_root(out, sk);
  out += "\n:bonedata\n";
  for (std::size_t i = 1; i < sk.bones.size(); ++i) write_bone(out, sk.bones[i], sk.asf_angle_radians);
  write_hierarchy(out, sk);
  return out;
}

}  // namespace mocapz
