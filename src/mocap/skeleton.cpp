#include "mocap/skeleton.hpp"

namespace mocapz {

const char* channel_name_asf(Channel c) {
  static const char* const names[] = {"tx", "ty", "tz", "rx", "ry", "rz", "l"};
  return names[static_cast<int>(c)];
}

const char* channel_name_bvh(Channel c) {
  static const char* const names[] = {"Xposition", "Yposition", "Zposition",
                                      "Xrotation", "Yrotation", "Zrotation", "length"};
  return names[static_cast<int>(c)];
}

int Skeleton::find_bone(std::string_view wanted) const {
  for (std::size_t i = 0; i < bones.size(); ++i)
    if (bones[i].name == wanted) return static_cast<int>(i);
  return -1;
}

int Skeleton::channel_count() const {
  int n = 0;
  for (const Bone& b : bones) n += static_cast<int>(b.dofs.size());
  return n;
}

std::vector<int> Skeleton::channel_offsets() const {
  std::vector<int> offsets(bones.size());
  int n = 0;
  for (std::size_t i = 0; i < bones.size(); ++i) {
    offsets[i] = n;
    n += static_cast<int>(bones[i].dofs.size());
  }
  return offsets;
}

}  // namespace mocapz
