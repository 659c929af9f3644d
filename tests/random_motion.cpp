#include "random_motion.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

#include "mocap/amc.hpp"
#include "mocap/asf.hpp"
#include "mocap/bvh.hpp"
#include "mocap/skeleton.hpp"

namespace mocapz::test {
namespace {

class Dice {
 public:
  explicit Dice(std::uint64_t seed) : g_(seed) {}
  int below(int n) { return static_cast<int>(g_() % static_cast<std::uint64_t>(n)); }
  double uniform(double a, double b) { return a + (b - a) * (static_cast<double>(g_() >> 11) * 0x1.0p-53); }
  bool chance(double p) { return uniform(0, 1) < p; }
  template <typename T, std::size_t N>
  T pick(const T (&options)[N]) {
    return options[below(static_cast<int>(N))];
  }

 private:
  std::mt19937_64 g_;
};

// A smooth signal of a channel: a constant, or a few sines around a value (rotations may
// wind past ±180°, a root may walk away).
struct Signal {
  double base = 0, drift = 0;
  double amplitude[3] = {0, 0, 0}, rate[3] = {0, 0, 0}, phase[3] = {0, 0, 0};
  double at(double seconds) const {
    double v = base + drift * seconds;
    for (int i = 0; i < 3; ++i) v += amplitude[i] * std::sin(rate[i] * seconds + phase[i]);
    return v;
  }
};

const double kRates[] = {1.0, 24.0, 30.0, 60.0, 100.0, 120.0, 240.0, 29.97, 59.94, 119.875};
const int kFrames[] = {1, 2, 3, 5, 12, 13, 40, 100, 257};

Signal random_signal(Dice& d, bool rotation, double rest, bool root) {
  Signal s;
  s.base = rest;
  if (d.chance(0.25)) {  // constant: the rest value or another one
    if (d.chance(0.5)) s.base = rotation ? d.uniform(-180, 180) : rest + d.uniform(-20, 20);
    return s;
  }
  const double scale = rotation ? d.pick({5.0, 30.0, 90.0, 200.0}) : (root ? 60.0 : d.pick({0.5, 3.0, 15.0}));
  if (root && !rotation) s.drift = d.uniform(-150, 150);  // cm/s
  if (rotation && d.chance(0.1)) s.drift = d.uniform(-400, 400);  // spinning: many turns
  for (int i = 0; i < 3; ++i) {
    s.amplitude[i] = scale * d.uniform(0, 1) / (i + 1);
    s.rate[i] = d.uniform(0.3, 12.0) * (i + 1);
    s.phase[i] = d.uniform(0, 2 * std::numbers::pi);
  }
  return s;
}

}  // namespace

RandomMotion random_bvh(std::uint64_t seed) {
  Dice d(seed * 0x9E3779B97F4A7C15ull + 1);
  auto skeleton = std::make_shared<Skeleton>();
  skeleton->format = SkeletonFormat::Bvh;
  skeleton->name = "random";
  const int joints = 1 + d.below(d.chance(0.2) ? 4 : 40);
  static const Channel kAll[] = {Channel::Tx, Channel::Ty, Channel::Tz, Channel::Rx, Channel::Ry, Channel::Rz};
  std::vector<int> children;
  for (int j = 0; j < joints; ++j) {
    Bone b;
    b.name = "j";  // (then +=: GCC 12's -Wrestrict false positive on "j" + ...)
    b.name += std::to_string(j);
    // Chains mostly (a limb), branching now and then.
    b.parent = j == 0 ? -1 : (d.chance(0.7) ? j - 1 : d.below(j));
    if (j > 0 && !d.chance(0.08)) b.offset = Eigen::Vector3d(d.uniform(-25, 25), d.uniform(-25, 25), d.uniform(-25, 25));
    if (j == 0 && d.chance(0.3)) b.offset = Eigen::Vector3d(d.uniform(-50, 50), d.uniform(0, 100), d.uniform(-50, 50));
    // Channels: the usual root and joint layouts, or any subset in any order.
    const int layout = d.below(4);
    std::vector<Channel> dofs;
    if (layout == 0) {
      dofs = j == 0 ? std::vector<Channel>{Channel::Tx, Channel::Ty, Channel::Tz, Channel::Rz, Channel::Ry, Channel::Rx}
                    : std::vector<Channel>{Channel::Rz, Channel::Rx, Channel::Ry};
    } else if (layout == 1) {
      dofs = {Channel::Tx, Channel::Ty, Channel::Tz, Channel::Rz, Channel::Rx, Channel::Ry};
    } else {
      std::vector<Channel> all(std::begin(kAll), std::end(kAll));
      std::shuffle(all.begin(), all.end(), std::mt19937_64(seed + j));
      dofs.assign(all.begin(), all.begin() + d.below(7));
    }
    b.dofs = dofs;
    skeleton->bones.push_back(std::move(b));
  }
  // Some leaves get an End Site.
  std::vector<int> child_count(joints, 0);
  for (int j = 1; j < joints; ++j) ++child_count[skeleton->bones[j].parent];
  for (int j = 0; j < joints; ++j)
    if (child_count[j] == 0 && d.chance(0.6)) {
      Bone e;
      e.parent = j;
      e.end_site = true;
      e.offset = Eigen::Vector3d(d.uniform(-10, 10), d.uniform(-10, 10), d.uniform(-10, 10));
      skeleton->bones.push_back(std::move(e));
    }
  if (skeleton->channel_count() == 0) skeleton->bones[0].dofs = {Channel::Ry};  // BVH needs one
  // The writer lists joints depth-first: children must follow their parents in that order,
  // which holds (parents have lower indices; End Sites are named by the reader).

  Motion m;
  m.skeleton = skeleton;  // (frame(f) needs the channel count)
  m.fps = d.pick(kRates);
  m.frame_count = d.pick(kFrames);
  const int channels = skeleton->channel_count();
  m.values.assign(std::size_t(m.frame_count) * channels, 0.0);
  const std::vector<int> offsets = skeleton->channel_offsets();
  for (std::size_t k = 0; k < skeleton->bones.size(); ++k) {
    const Bone& b = skeleton->bones[k];
    for (std::size_t i = 0; i < b.dofs.size(); ++i) {
      const bool rotation = is_rotation(b.dofs[i]);
      const double rest = rotation ? 0.0 : b.offset[channel_axis(b.dofs[i])];
      const Signal s = random_signal(d, rotation, rest, k == 0);
      for (int f = 0; f < m.frame_count; ++f) m.frame(f)[offsets[k] + i] = s.at(f / m.fps);
    }
  }
  // Units: the lengths (offsets and position channels) in mm, m, inches or cm.
  const double cm_per_unit = d.pick({1.0, 0.1, 100.0, 2.54});
  for (Bone& b : skeleton->bones) b.offset /= cm_per_unit;
  for (int f = 0; f < m.frame_count; ++f)
    for (std::size_t k = 0; k < skeleton->bones.size(); ++k)
      for (std::size_t i = 0; i < skeleton->bones[k].dofs.size(); ++i)
        if (!is_rotation(skeleton->bones[k].dofs[i])) m.frame(f)[offsets[k] + i] /= cm_per_unit;
  skeleton->cm_per_unit = cm_per_unit;

  RandomMotion out;
  out.text = write_bvh(m);
  out.cm_per_unit = cm_per_unit;
  out.fps = m.fps;
  out.description = "seed " + std::to_string(seed) + ": " + std::to_string(joints) + " joints, " + std::to_string(channels) +
                    " channels, " + std::to_string(m.frame_count) + " frames at " + std::to_string(m.fps) + " fps, " +
                    std::to_string(cm_per_unit) + " cm per unit";
  return out;
}

RandomMotion random_asf_amc(std::uint64_t seed) {
  Dice d(seed * 0xD1B54A32D192ED03ull + 7);
  auto skeleton = std::make_shared<Skeleton>();
  skeleton->format = SkeletonFormat::Asf;
  skeleton->name = "random";
  // File units: CMU's 1/0.45 inch, inches, cm, mm (`:units length` L: 2.54/L cm per unit).
  skeleton->asf_length = d.pick({0.45, 1.0, 2.54, 25.4});
  skeleton->cm_per_unit = 2.54 / skeleton->asf_length;
  skeleton->asf_angle_radians = d.chance(0.2);
  const double units_per_cm = 1.0 / skeleton->cm_per_unit;
  static const char* const kOrders[] = {"XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX"};
  static const Channel kRoot[] = {Channel::Tx, Channel::Ty, Channel::Tz, Channel::Rx, Channel::Ry, Channel::Rz};
  static const Channel kAll[] = {Channel::Tx, Channel::Ty, Channel::Tz, Channel::Rx, Channel::Ry, Channel::Rz, Channel::L};
  const int bones = 1 + d.below(d.chance(0.2) ? 4 : 40);
  for (int k = 0; k < bones; ++k) {
    Bone b;
    b.name = k == 0 ? "root" : "b";  // (then +=: GCC 12's -Wrestrict false positive on "b" + ...)
    if (k > 0) b.name += std::to_string(k);
    b.asf_id = k;
    b.parent = k == 0 ? -1 : (d.chance(0.7) ? k - 1 : d.below(k));
    // The root: the CMU order, or any subset of its six in any order (never `l`).
    std::vector<Channel> dofs;
    if (k == 0 || !d.chance(0.4)) {
      dofs = k == 0 ? std::vector<Channel>(std::begin(kRoot), std::end(kRoot)) : std::vector<Channel>{Channel::Rx, Channel::Ry, Channel::Rz};
      if (k == 0 && d.chance(0.3)) {
        std::shuffle(dofs.begin(), dofs.end(), std::mt19937_64(seed + 1000));
        dofs.resize(static_cast<std::size_t>(1 + d.below(6)));  // (an ASF root lists at least one)
      } else if (k > 0 && d.chance(0.3)) {
        dofs.resize(static_cast<std::size_t>(d.below(3)));  // CMU-like: rx, or none
      }
    } else {
      std::vector<Channel> all(std::begin(kAll), std::end(kAll));
      std::shuffle(all.begin(), all.end(), std::mt19937_64(seed + static_cast<std::uint64_t>(k)));
      dofs.assign(all.begin(), all.begin() + d.below(8));
    }
    b.dofs = dofs;
    if (k > 0) {
      const Eigen::Vector3d v(d.uniform(-1, 1), d.uniform(-1, 1), d.uniform(-1, 1));
      b.direction = v.norm() > 1e-3 ? Eigen::Vector3d(v.normalized()) : Eigen::Vector3d(0, 1, 0);
      b.length = d.chance(0.08) ? 0.0 : d.uniform(1, 40) * units_per_cm;
    }
    b.axis_deg = d.chance(0.3) ? Eigen::Vector3d::Zero()
                               : Eigen::Vector3d(d.uniform(-180, 180), d.uniform(-90, 90), d.uniform(-180, 180));
    b.axis_order = d.pick(kOrders);
    skeleton->bones.push_back(std::move(b));
  }
  if (d.chance(0.3)) skeleton->root_position = Eigen::Vector3d(d.uniform(-50, 50), d.uniform(0, 100), d.uniform(-50, 50)) * units_per_cm;
  if (skeleton->channel_count() == 0) skeleton->bones[0].dofs = {Channel::Ry};  // AMC needs a line

  Motion m;
  m.skeleton = skeleton;
  m.fps = d.pick(kRates);
  m.frame_count = d.pick(kFrames);
  m.header_lines = {":FULLY-SPECIFIED", skeleton->asf_angle_radians ? ":RADIANS" : ":DEGREES"};
  for (int k = 0; k < bones; ++k)
    if (!skeleton->bones[k].dofs.empty()) m.amc_line_order.push_back(k);
  const int channels = skeleton->channel_count();
  m.values.assign(std::size_t(m.frame_count) * channels, 0.0);
  const std::vector<int> offsets = skeleton->channel_offsets();
  for (int k = 0; k < bones; ++k) {
    const Bone& b = skeleton->bones[k];
    for (std::size_t i = 0; i < b.dofs.size(); ++i) {
      const bool rotation = is_rotation(b.dofs[i]);
      // Translations and `l` around 0 (cm, then file units); `l` never shortens a bone past
      // its start by much (a negative length is valid, only odd).
      const Signal s = random_signal(d, rotation, 0.0, k == 0);
      const double to_file = rotation ? 1.0 : units_per_cm;
      for (int f = 0; f < m.frame_count; ++f) m.frame(f)[offsets[k] + i] = s.at(f / m.fps) * to_file;
    }
  }

  RandomMotion out;
  out.asf = write_asf(*skeleton);
  out.text = write_amc(m);
  out.cm_per_unit = skeleton->cm_per_unit;
  out.fps = m.fps;
  out.description = "seed ";
  out.description += std::to_string(seed) + " (ASF): " + std::to_string(bones) + " bones, " + std::to_string(channels) +
                     " channels, " + std::to_string(m.frame_count) + " frames at " + std::to_string(m.fps) + " fps, " +
                     std::to_string(skeleton->cm_per_unit) + " cm per unit" + (skeleton->asf_angle_radians ? ", radians" : "");
  return out;
}

}  // namespace mocapz::test
