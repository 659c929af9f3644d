// The skeleton and motion model shared by every stage. Lossless for what ASF and BVH
// carry: names, dof order, axes, limits, units, header text. All angles in the model are
// in degrees (ASF `angle rad` is converted on read and back on write); lengths stay in the
// file's units, with `cm_per_unit` giving centimetres.
#pragma once
#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace mocapz {

enum class SkeletonFormat : std::uint8_t { Asf = 0, Bvh = 1 };

// A degree of freedom. The numeric values are stable (they are stored in archives). `L` is
// ASF's `l`: a change of the bone's length along its direction (file units); BVH has none.
enum class Channel : std::uint8_t { Tx = 0, Ty = 1, Tz = 2, Rx = 3, Ry = 4, Rz = 5, L = 6 };

inline bool is_rotation(Channel c) { return c >= Channel::Rx && c <= Channel::Rz; }
inline bool is_translation(Channel c) { return c <= Channel::Tz; }
inline bool is_length(Channel c) { return c == Channel::L; }
inline int channel_axis(Channel c) { return static_cast<int>(c) % 3; }  // 0=x 1=y 2=z (not L)
const char* channel_name_asf(Channel c);  // "rx", "tx", ..., "l"
const char* channel_name_bvh(Channel c);  // "Xrotation", "Xposition", ... (L: "length", not BVH)

struct DofLimit {
  double min = 0;  // degrees for rotations, file units for translations; may be +-inf
  double max = 0;
};

struct Bone {
  std::string name;
  int parent = -1;  // index into Skeleton::bones, -1 only for the root (index 0)
  std::vector<Channel> dofs;  // in the file's order; the order values appear in a frame

  // ASF: the bone vector at rest, in world axes: direction (unit) × length (file units).
  int asf_id = 0;
  Eigen::Vector3d direction = Eigen::Vector3d::Zero();
  double length = 0;
  // ASF `axis ax ay az ORDER`: the bone's local frame C, angles in degrees.
  Eigen::Vector3d axis_deg = Eigen::Vector3d::Zero();
  std::string axis_order = "XYZ";
  std::vector<DofLimit> limits;  // empty or one per dof
  // ASF: extra per-bone lines we do not interpret (e.g. bodymass, cofmass), kept verbatim.
  std::vector<std::string> extra_lines;

  // BVH: the joint's offset from its parent joint, in the parent's frame (file units).
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();
  bool end_site = false;  // BVH "End Site": no channels, only an offset
};

struct Skeleton {
  SkeletonFormat format = SkeletonFormat::Asf;
  std::string name;  // ASF `:name`, or the BVH file stem
  // Parents always come before their children (index order is a valid FK order).
  std::vector<Bone> bones;
  double cm_per_unit = 1.0;  // ASF: 2.54 / `length` (inches scaled); BVH: a setting, cm default

  // ASF header values, kept so the writer reproduces them.
  std::string asf_version = "1.10";
  double asf_mass = 1.0;
  double asf_length = 1.0;         // `:units length` value
  bool asf_angle_radians = false;  // `:units angle rad`
  std::vector<std::string> asf_documentation;  // `:documentation` lines verbatim
  std::vector<std::string> header_comments;    // leading '#' lines, verbatim
  // ASF `:root`: `order` is bones[0].dofs, `axis` is bones[0].axis_order and `orientation`
  // is bones[0].axis_deg; `position` (file units) is added to the root translation.
  Eigen::Vector3d root_position = Eigen::Vector3d::Zero();

  int find_bone(std::string_view name) const;  // -1 when absent
  // Number of values per frame and the first value index of each bone.
  int channel_count() const;
  std::vector<int> channel_offsets() const;
};

struct Motion {
  std::shared_ptr<const Skeleton> skeleton;
  double fps = 120.0;
  int frame_count = 0;
  // frame_count × skeleton->channel_count() values, row-major, bones in skeleton order and
  // each bone's dofs in its dof order. Degrees and file length units, as in the files.
  std::vector<double> values;

  // Details kept for a lossless rewrite. header_lines: for AMC the lines before the first
  // frame (comments, keywords); for BVH one line, the `Frame Time:` value as written.
  std::vector<std::string> header_lines;
  std::vector<int> amc_line_order;  // AMC: bone indices in the order lines appear per frame
  int first_frame_number = 1;
  // The most significant digits a number of the source file had (0: unknown). The AMC and
  // BVH writers write that many, so a decoded file is about the size of its original.
  int significant_digits = 0;

  int channel_count() const { return skeleton ? skeleton->channel_count() : 0; }
  const double* frame(int f) const { return values.data() + std::size_t(f) * channel_count(); }
  double* frame(int f) { return values.data() + std::size_t(f) * channel_count(); }
  double seconds() const { return fps > 0 ? frame_count / fps : 0.0; }
};

}  // namespace mocapz
