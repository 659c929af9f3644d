#include "mocap/text_rounding.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>

#include "mocap/fk.hpp"
#include "mocap/rotation.hpp"
#include "mocap/text_reader.hpp"

namespace mocapz {
namespace {

// 10^k for |k| <= 40 from std::pow once (the same doubles it returns per call), std::pow beyond.
double power_of_ten(int k) {
  static const std::array<double, 81> table = [] {
    std::array<double, 81> t{};
    for (int i = 0; i < 81; ++i) t[i] = std::pow(10.0, i - 40);
    return t;
  }();
  return k >= -40 && k <= 40 ? table[k + 40] : std::pow(10.0, k);
}

// floor(log10(m)) for a finite m > 0, by comparison with powers of ten (no log10 per value).
int decimal_exponent(double m) {
  int e = static_cast<int>(std::floor(std::ilogb(m) * 0.30102999566398120));  // log10(2): within 1
  while (e > -330 && m < power_of_ten(e)) --e;
  while (e < 330 && m >= power_of_ten(e + 1)) ++e;
  return e;
}

}  // namespace

double round_significant(double v, int digits) {
  if (v == 0 || !std::isfinite(v)) return v;
  char text[kNumberChars];
  const char* end = write_number(text, v, digits);  // what the writers write
  double back = v;
  std::from_chars(text, end, back);
  return back;
}

double largest_rounding(double magnitude, int digits) {
  if (!(magnitude > 0) || !std::isfinite(magnitude)) return 0;
  // Plus the text's own read-back: within half a binary ulp (it shows at 16 and 17 digits).
  return 0.5 * power_of_ten(decimal_exponent(magnitude) - digits + 1) + magnitude * 0x1p-52;
}

// Per bone: what its channels' roundings can do (a rotation of `turn` rad at most about its
// pivot, a move of `shift` cm of its start or point, `stretch` cm along its direction), and
// the longest its links can be (ASF: `start` from the parent's point to its start, `own` from
// its start to its point; BVH: `own` from the parent's point to its point). A rotation by δ
// moves a point at distance r by at most δ·r; the effects add up along the way to the root
// (each one's bound holds in whatever pose the others leave, the link bounds being pose-free).
double rounding_bound_cm(const Motion& motion, int digits) {
  const Skeleton& s = *motion.skeleton;
  const int n = static_cast<int>(s.bones.size()), channels = s.channel_count();
  std::vector<double> largest(static_cast<std::size_t>(channels), 0.0);
  for (int f = 0; f < motion.frame_count; ++f) {
    const double* frame = motion.frame(f);
    for (int c = 0; c < channels; ++c) largest[c] = std::max(largest[c], std::abs(frame[c]));
  }
  const bool asf = s.format == SkeletonFormat::Asf;
  const std::vector<BoneRest> rests = bone_rests(s);
  struct Reach {
    double turn = 0, shift = 0, stretch = 0, start = 0, own = 0;
  };
  std::vector<Reach> reach(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) {
    const BoneRest& r = rests[k];
    Reach& b = reach[k];
    Eigen::Vector3d shift = Eigen::Vector3d::Zero(), translation = Eigen::Vector3d::Zero();
    double length = 0;
    for (std::size_t i = 0; i < r.dofs.size(); ++i) {
      const int c = r.first_value + static_cast<int>(i);
      const double delta = largest_rounding(largest[c], digits);
      if (is_rotation(r.dofs[i])) {
        b.turn += delta * kRadPerDeg;
      } else if (is_length(r.dofs[i])) {
        b.stretch = delta * r.length_dir_cm.norm();
        length = largest[c] + delta;
      } else {
        const int axis = channel_axis(r.dofs[i]);
        shift[axis] = delta * s.cm_per_unit;
        translation[axis] = (largest[c] + delta) * s.cm_per_unit;
      }
    }
    b.shift = shift.norm();
    if (asf) {
      b.start = k == 0 ? 0.0 : translation.norm();  // the root's translation moves its point, no link
      b.own = r.vector_cm.norm() + length * r.length_dir_cm.norm();
    } else {
      b.own = r.base_cm.norm() + translation.norm();
    }
  }
  // Each joint point: walk to the root, `d` bounding its distance from the current bone's point.
  const std::vector<int> start = start_points(s);
  double most = 0;
  auto walk = [&](int bone, bool from_start) {
    double total = 0, d = 0;
    int cur = bone;
    if (from_start) {  // an ASF start: its bone's translation moves it, nothing else of the bone
      total += reach[cur].shift;
      d = reach[cur].start;
      cur = s.bones[cur].parent;
    }
    for (; cur >= 0; cur = s.bones[cur].parent) {
      const Reach& b = reach[cur];
      if (asf) {  // turns about its start (the root: its point); moves and stretches carry the point
        total += b.turn * (d + b.own) + b.shift + b.stretch;
        d += b.own + b.start;
      } else {  // turns what hangs below its point; its position channels move its point
        total += b.turn * d + b.shift;
        d += b.own;
      }
    }
    most = std::max(most, total);
  };
  for (int k = 0; k < n; ++k) {
    walk(k, false);
    if (start[k] >= 0) walk(k, true);
  }
  // A margin for the sums' own rounding.
  return most * (1 + 1e-9) + 1e-9;
}

double rounding_error_cm(const Motion& motion, int digits) {
  const ForwardKinematics fk(*motion.skeleton);
  std::vector<double> rounded(static_cast<std::size_t>(motion.channel_count()));
  Pose exact, written;
  double most = 0;
  for (int f = 0; f < motion.frame_count; ++f) {
    const double* frame = motion.frame(f);
    for (std::size_t c = 0; c < rounded.size(); ++c) rounded[c] = round_significant(frame[c], digits);
    fk.compute(frame, exact);
    fk.compute(rounded.data(), written);
    for (std::size_t k = 0; k < exact.position.size(); ++k)
      most = std::max(most, (exact.position[k] - written.position[k]).norm());
  }
  return most + 1e-9;
}

}  // namespace mocapz
