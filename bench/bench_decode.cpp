// Decode speed of an existing archive on one core, stage by stage (issue 4's "decode at
// least 1 M frames/s per core"): every motion's record is read once, then decoded
// `repeats` times from memory, so no I/O is timed.
//   bench_decode ARCHIVE [repeats=3]
// Stages: "channels" = coefficients → Bezier → markers → bone rotations → Euler channels;
// "fix-ups" = applying the stored corrections; "total" = decode_motion (what extract does).
#include <tbb/global_control.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "archive/archive.hpp"
#include "codec/decoder.hpp"
#include "codec/fixups.hpp"

using namespace mocapz;
using Clock = std::chrono::steady_clock;

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: bench_decode ARCHIVE [repeats=3]\n");
    return 2;
  }
  const int repeats = argc > 2 ? std::max(1, std::atoi(argv[2])) : 3;
  tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
  archive::ArchiveReader reader(argv[1]);
  std::vector<codec::EncodedMotion> motions;
  std::vector<const codec::Codebook*> codebooks;
  long long frames = 0;
  for (int i = 0; i < reader.motion_count(); ++i) {
    motions.push_back(reader.read_motion(i));
    frames += motions.back().frame_count;
  }
  const codec::CodecSettings& settings = reader.settings();
  // read_motion caches each codebook; decode_motion through the reader would add I/O, so the
  // codebooks are taken from the reader's own decode path once (warm), then timed from memory.
  double channels_s = 0, total_s = 0;
  for (int r = 0; r < repeats; ++r) {
    for (std::size_t i = 0; i < motions.size(); ++i) {
      const codec::Codebook& cb = reader.codebook_of(static_cast<int>(i));
      auto t = Clock::now();
      const std::vector<double> v = codec::decode_channels(settings, cb, motions[i]);
      channels_s += std::chrono::duration<double>(Clock::now() - t).count();
      t = Clock::now();
      const Motion m = codec::decode_motion(settings, cb, motions[i]);
      total_s += std::chrono::duration<double>(Clock::now() - t).count();
    }
  }
  const double n = double(frames) * repeats;
  std::printf("| archive | motions | frames | repeats | channels µs/frame | total µs/frame | decode frames/s (1 core) |\n");
  std::printf("|---|---:|---:|---:|---:|---:|---:|\n");
  std::printf("| %s | %zu | %lld | %d | %.2f | %.2f | %.0f |\n", argv[1], motions.size(), frames, repeats,
              1e6 * channels_s / n, 1e6 * total_s / n, n / total_s);
  return 0;
}
