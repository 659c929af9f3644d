// Decode speed of an existing archive on one core, stage by stage (issue 4's "decode at
// least 1 M frames/s per core"): every motion's record is read once, then decoded
// `repeats` times from memory, so no I/O is timed.
//   bench_decode ARCHIVE [repeats=3]
// Then the latency of one extract (a fresh reader each time, warm page cache), split into
// opening the archive, reading the motion (its codebook, skeleton and stream) and decoding,
// for the motion of median length, with every core (the decode runs in parallel).
// Stages: "channels" = coefficients → Bezier → markers → bone rotations → Euler channels;
// "fix-ups" = applying the stored corrections; "total" = decode_motion (what extract does);
// "streams" = reading the motions' range-coded streams from memory (latest format only).
#include <tbb/global_control.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "archive/archive.hpp"
#include "cli/heap.hpp"
#include "codec/basis_product.hpp"
#include "codec/decoder.hpp"
#include "codec/fixups.hpp"
#include "codec/streams.hpp"

using namespace mocapz;
using Clock = std::chrono::steady_clock;

namespace {
double ms_since(Clock::time_point t) { return std::chrono::duration<double, std::milli>(Clock::now() - t).count(); }
double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}
}  // namespace

int main(int argc, char** argv) {
  mocapz::cli::back_heap_with_huge_pages();  // the heap the mocapz command runs on (src/cli/heap.cpp)
  if (argc < 2) {
    std::fprintf(stderr, "usage: bench_decode ARCHIVE [repeats=3]\n");
    return 2;
  }
  const int repeats = argc > 2 ? std::max(1, std::atoi(argv[2])) : 3;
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
    tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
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
  // Reading the streams from memory (the range decoder: clips, branches and fix-ups), what
  // verify and extract add to the decode; the bytes are the archive's (written again here).
  double streams_s = 0;
  if (reader.format_version() == archive::kFormatVersion) {
    std::vector<std::vector<std::uint8_t>> bytes;
    for (std::size_t i = 0; i < motions.size(); ++i)
      bytes.push_back(codec::write_motion_stream(motions[i], reader.codebook_of(static_cast<int>(i))));
    for (int r = 0; r < repeats; ++r)
      for (std::size_t i = 0; i < motions.size(); ++i) {
        codec::EncodedMotion m = motions[i];
        const auto t = Clock::now();
        codec::read_motion_stream(bytes[i], reader.codebook_of(static_cast<int>(i)), m, m.stream_version);
        streams_s += std::chrono::duration<double>(Clock::now() - t).count();
      }
  }
  const double n = double(frames) * repeats;
  std::printf("| archive | format | SIMD | motions | frames | repeats | channels µs/frame | total µs/frame | decode frames/s (1 core) | streams µs/frame | streams + decode frames/s |\n");
  std::printf("|---|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|\n");
  std::printf("| %s | %lld | %s | %zu | %lld | %d | %.2f | %.2f | %.0f | %s | %s |\n", argv[1],
              static_cast<long long>(reader.format_version()), codec::simd_target_name(codec::active_simd_target()),
              motions.size(), frames, repeats, 1e6 * channels_s / n, 1e6 * total_s / n, n / total_s,
              streams_s > 0 ? std::to_string(1e6 * streams_s / n).substr(0, 4).c_str() : "-",
              streams_s > 0 ? std::to_string(static_cast<long long>(n / (total_s + streams_s))).c_str() : "-");

  // Every SIMD target this machine has, forced in turn: its speed (one pass), and whether it
  // decodes every motion to the Scalar target's bits (the decoder's promise, docs/FORMAT.md).
  std::printf("\n| SIMD target | channels µs/frame (1 core) | same bits as scalar, motions |\n|---|---:|---:|\n");
  {
    tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    std::vector<std::vector<double>> reference(motions.size());
    for (const codec::SimdTarget target : codec::available_simd_targets()) {
      const codec::ForcedSimdTarget forced(target);
      double seconds = 0;
      std::size_t same = 0;
      for (std::size_t i = 0; i < motions.size(); ++i) {
        const auto t = Clock::now();
        std::vector<double> v = codec::decode_channels(settings, reader.codebook_of(static_cast<int>(i)), motions[i]);
        seconds += std::chrono::duration<double>(Clock::now() - t).count();
        if (reference[i].empty()) reference[i] = std::move(v);
        else if (v.size() == reference[i].size() && std::memcmp(v.data(), reference[i].data(), v.size() * sizeof(double)) == 0) ++same;
        else std::fprintf(stderr, "%s: %s decodes other bits than scalar\n", motions[i].name.c_str(), codec::simd_target_name(target));
      }
      const bool first = target == codec::SimdTarget::Scalar;
      std::printf("| %s | %.2f | %s |\n", codec::simd_target_name(target), 1e6 * seconds / double(frames),
                  first ? "(the reference)" : (std::to_string(same) + " of " + std::to_string(motions.size())).c_str());
    }
  }

  // One extract, split by phase; the median of 9 runs of each.
  std::vector<int> order(motions.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
  std::sort(order.begin(), order.end(), [&](int a, int b) { return motions[a].frame_count < motions[b].frame_count; });
  const int pick = order[order.size() / 2];
  std::vector<double> open_ms, read_ms, decode_ms;
  for (int r = 0; r < 9; ++r) {
    auto t = Clock::now();
    archive::ArchiveReader fresh(argv[1]);
    open_ms.push_back(ms_since(t));
    t = Clock::now();
    const codec::EncodedMotion m = fresh.read_motion(pick);
    read_ms.push_back(ms_since(t));
    t = Clock::now();
    const Motion decoded = codec::decode_motion(fresh.settings(), fresh.codebook_of(pick), m);
    decode_ms.push_back(ms_since(t));
  }
  std::printf("\n| extract of | frames | open ms | read ms | decode ms | total ms |\n|---|---:|---:|---:|---:|---:|\n");
  std::printf("| %s | %d | %.2f | %.2f | %.2f | %.2f |\n", motions[pick].name.c_str(), motions[pick].frame_count,
              median(open_ms), median(read_ms), median(decode_ms), median(open_ms) + median(read_ms) + median(decode_ms));

  // A window of 100 frames from the middle of the longest motion, from a reader kept open
  // (`extract --frames`; format 3 decodes only the runs that hold it), on one core.
  const int longest = order.back();
  const codec::FrameWindow window{std::max(0, motions[longest].frame_count / 2 - 50),
                                  std::min(100, motions[longest].frame_count)};
  std::vector<double> window_ms, whole_ms, stream_ms;
  {
    tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    for (int r = 0; r < 9; ++r) {
      auto t = Clock::now();
      const codec::EncodedMotion record = reader.read_motion(longest);  // what both include
      stream_ms.push_back(ms_since(t));
      t = Clock::now();
      const Motion part = reader.decode_motion(longest, window);
      window_ms.push_back(ms_since(t));
      t = Clock::now();
      const Motion whole = reader.decode_motion(longest);
      whole_ms.push_back(ms_since(t));
    }
  }
  std::printf("\n| window of | motion frames | window | window ms (1 core) | whole motion ms (1 core) | of which reading the record ms |\n|---|---:|---|---:|---:|---:|\n");
  std::printf("| %s | %d | %d:%d | %.2f | %.2f | %.2f |\n", motions[longest].name.c_str(), motions[longest].frame_count,
              window.first, window.first + window.count, median(window_ms), median(whole_ms), median(stream_ms));
  return 0;
}
