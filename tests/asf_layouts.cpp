#include "asf_layouts.hpp"

#include <cmath>
#include <limits>
#include <numbers>

#include "mocap/amc.hpp"
#include "mocap/asf.hpp"

namespace mocapz::test {
namespace {

// Dofs added to one bone: before or after its own, each value a wave (file units; amplitude
// 0 keeps `offset`, a constant).
struct AddedDofs {
  std::string bone;
  std::vector<Channel> dofs;
  bool first = false;
  double amplitude = 0, offset = 0;
};

double wave(const AddedDofs& a, int channel, int frame) {
  const double phase = 0.7 * channel + static_cast<double>(a.bone.size());
  return a.offset + a.amplitude * std::sin(2 * std::numbers::pi * frame / (90.0 + 17 * channel) + phase);
}

AsfLayout add_dofs(const Motion& source, const std::string& name, const std::vector<AddedDofs>& added, bool same) {
  const Skeleton& src = *source.skeleton;
  auto sk = std::make_shared<Skeleton>(src);
  std::vector<const AddedDofs*> of_bone(src.bones.size(), nullptr);
  for (const AddedDofs& a : added) {
    const int k = src.find_bone(a.bone);
    if (k <= 0) throw std::invalid_argument("asf_layouts: no bone " + a.bone);
    of_bone[k] = &a;
    Bone& b = sk->bones[k];
    const std::vector<Channel>& head = a.first ? a.dofs : b.dofs;
    const std::vector<Channel>& tail = a.first ? b.dofs : a.dofs;
    std::vector<Channel> dofs = head;
    dofs.insert(dofs.end(), tail.begin(), tail.end());
    if (!b.limits.empty()) {
      const double inf = std::numeric_limits<double>::infinity();
      b.limits.insert(a.first ? b.limits.begin() : b.limits.end(), a.dofs.size(), DofLimit{-inf, inf});
    }
    b.dofs = dofs;
  }
  Motion m = source;
  m.skeleton = sk;
  const std::vector<int> from = src.channel_offsets(), to = sk->channel_offsets();
  const int channels = sk->channel_count();
  m.values.assign(std::size_t(m.frame_count) * channels, 0.0);
  for (int f = 0; f < m.frame_count; ++f)
    for (std::size_t k = 0; k < src.bones.size(); ++k) {
      const AddedDofs* a = of_bone[k];
      const std::size_t own = src.bones[k].dofs.size(), extra = a ? a->dofs.size() : 0;
      for (std::size_t i = 0; i < own; ++i) m.frame(f)[to[k] + (a && a->first ? extra : 0) + i] = source.frame(f)[from[k] + i];
      for (std::size_t i = 0; i < extra; ++i)
        m.frame(f)[to[k] + (a->first ? 0 : own) + i] = wave(*a, static_cast<int>(i), f);
    }
  // Bones that had no dofs get AMC lines too (after the others).
  for (std::size_t k = 0; k < src.bones.size(); ++k)
    if (src.bones[k].dofs.empty() && of_bone[k]) m.amc_line_order.push_back(static_cast<int>(k));
  return {name, write_asf(*sk), write_amc(m), same};
}

}  // namespace

std::vector<AsfLayout> asf_layouts(const Motion& source) {
  using C = Channel;
  const std::vector<C> t = {C::Tx, C::Ty, C::Tz};
  std::vector<AsfLayout> out;
  // Every kind of added dof, all zero: the same joints (lhipjoint had no dofs at all).
  out.push_back(add_dofs(source, "zero_translations",
                         {{"lowerback", t}, {"lhumerus", {C::L}}, {"head", {C::Tx, C::Ty, C::Tz, C::L}},
                          {"lhipjoint", t}, {"rhipjoint", {C::L}}, {"ltibia", {C::Tz, C::L, C::Tx}, true}},
                         true));
  // Shoulders that slide (≈ 3 cm), a constant shift, an arm that stretches, a bone with
  // translations only and one with `l` only, translations listed before rotations.
  out.push_back(add_dofs(source, "sliding_joints",
                         {{"lclavicle", t, false, 0.5},
                          {"rclavicle", t, false, 0, 0.25},
                          {"lhumerus", {C::L}, false, 0.4},
                          {"lhipjoint", t, false, 0.3},
                          {"rhipjoint", {C::L}, false, 0.2, 0.1},
                          {"lowerback", {C::Ty, C::Tx}, true, 0.2},
                          {"ltibia", {C::L, C::Tz}, true, 0.3}},
                         false));
  return out;
}

}  // namespace mocapz::test
