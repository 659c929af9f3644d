#include "layout_motions.hpp"

#include <memory>

#include "asf_layouts.hpp"
#include "bvh_layouts.hpp"
#include "mocap/amc.hpp"
#include "mocap/asf.hpp"
#include "mocap/bvh.hpp"
#include "random_motion.hpp"
#include "test_support.hpp"

namespace mocapz::test {

int for_each_layout_motion(const MotionVisitor& visit) {
  int visited = 0;
  const Motion bvh_source = first_frames(read_bvh(shared_data_dir() + "/cmu-bvh/02/02_01.bvh"), 150);
  for (const BvhLayout& l : bvh_layouts(bvh_source)) {
    BvhOptions o;
    o.cm_per_unit = l.cm_per_unit;
    visit(l.name, parse_bvh(l.text, l.name + ".bvh", o));
    ++visited;
  }
  const std::string dir = shared_data_dir() + "/cmu/01";
  auto cmu = std::make_shared<const Skeleton>(read_asf(dir + "/01.asf"));
  const Motion amc_source = first_frames(read_amc(dir + "/01_01.amc", cmu, 120.0), 150);
  for (const AsfLayout& l : asf_layouts(amc_source)) {
    auto skeleton = std::make_shared<const Skeleton>(parse_asf(l.asf, l.name + ".asf"));
    visit(l.name, parse_amc(l.amc, l.name + "_01.amc", skeleton, 120.0));
    ++visited;
  }
  return visited;
}

void for_each_random_motion(std::uint64_t seeds, const MotionVisitor& visit) {
  for (std::uint64_t seed = 1; seed <= seeds; ++seed) {
    const RandomMotion bvh = random_bvh(seed);
    BvhOptions o;
    o.cm_per_unit = bvh.cm_per_unit;
    visit("random bvh " + bvh.description, parse_bvh(bvh.text, "random.bvh", o));
    const RandomMotion amc = random_asf_amc(seed);
    auto skeleton = std::make_shared<const Skeleton>(parse_asf(amc.asf, "random.asf"));
    visit("random asf " + amc.description, parse_amc(amc.text, "random.amc", skeleton, amc.fps));
  }
}

}  // namespace mocapz::test
