// Parse speed of the readers, single thread, text already in memory (the disk is not
// measured): MB/s of AMC and BVH text over every motion under a folder.
//   bench_parse [folder=../shared/data] [repeats=3]
#include <chrono>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "mocap/amc.hpp"
#include "mocap/asf.hpp"
#include "mocap/bvh.hpp"
#include "mocap/motion_io.hpp"
#include "mocap/text_reader.hpp"

using namespace mocapz;

int main(int argc, char** argv) {
  const std::string folder = argc > 1 ? argv[1] : "../shared/data";
  const int repeats = argc > 2 ? std::max(1, std::atoi(argv[2])) : 3;
  const Discovery found = discover_motions({folder});
  struct Input {
    MotionSource source;
    std::string text;
    std::shared_ptr<const Skeleton> skeleton;
  };
  std::vector<Input> inputs;
  for (const MotionSource& s : found.sources) {
    Input in{s, read_file(s.motion_path), nullptr};
    if (s.format == MotionFormat::Amc) in.skeleton = std::make_shared<const Skeleton>(read_asf(s.skeleton_path));
    inputs.push_back(std::move(in));
  }
  std::printf("| format | files | MB | frames | best of %d: s | MB/s | frames/s |\n|---|---:|---:|---:|---:|---:|---:|\n",
              repeats);
  for (MotionFormat format : {MotionFormat::Amc, MotionFormat::Bvh}) {
    double bytes = 0, best = 1e300;
    long long frames = 0;
    int files = 0;
    for (int r = 0; r < repeats; ++r) {
      frames = 0;
      files = 0;
      bytes = 0;
      const auto start = std::chrono::steady_clock::now();
      for (const Input& in : inputs) {
        if (in.source.format != format) continue;
        const Motion m = format == MotionFormat::Amc ? parse_amc(in.text, in.source.motion_path, in.skeleton, 120.0)
                                                     : parse_bvh(in.text, in.source.motion_path);
        frames += m.frame_count;
        bytes += static_cast<double>(in.text.size());
        ++files;
      }
      best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    }
    if (files == 0) continue;
    std::printf("| %s | %d | %.1f | %lld | %.3f | %.0f | %.0f |\n", format_name(format), files, bytes / 1e6, frames,
                best, bytes / 1e6 / best, frames / best);
  }
  return 0;
}
