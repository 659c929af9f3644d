// Temporary: time read_motion_stream over an archive's motions.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "archive/archive.hpp"
#include "codec/streams.hpp"

using namespace mocapz;

int main(int, char** argv) {
  archive::ArchiveReader reader(argv[1]);
  std::vector<codec::EncodedMotion> motions;
  std::vector<std::vector<std::uint8_t>> bytes;
  long long frames = 0;
  for (int i = 0; i < reader.motion_count(); ++i) {
    motions.push_back(reader.read_motion(i));
    frames += motions.back().frame_count;
    bytes.push_back(codec::write_motion_stream(motions.back(), reader.codebook_of(i)));
  }
  const int reps = argv[2] ? std::atoi(argv[2]) : 5;
  for (int rep = 0; rep < reps; ++rep) {
    double s = 0;
    for (int r = 0; r < 4; ++r)
      for (std::size_t i = 0; i < motions.size(); ++i) {
        codec::EncodedMotion& m = motions[i];
        const auto t = std::chrono::steady_clock::now();
        codec::read_motion_stream(bytes[i], reader.codebook_of(int(i)), m, m.stream_version);
        s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
      }
    std::printf("%.3f us/frame\n", 1e6 * s / (4.0 * frames));
  }
}
