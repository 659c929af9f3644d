// The codec on whole folders (issue 3's table), end to end: the database job encodes every
// motion of a folder as one database, the archive is written, then every motion is decoded
// back *from the archive* and measured against its original as docs/METHOD.md §6.1 (FK on the
// subject's own skeleton). Prints a Markdown table; sizes are the archive's real bytes.
//   bench_codec [--set key=value]... [FOLDER...]   (default: ../shared/data/cmu and cmu-bvh)
#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "archive/archive.hpp"
#include "pipeline/job_config.hpp"
#include "codec/error_metric.hpp"
#include "codec/streams.hpp"
#include "mocap/motion_io.hpp"
#include "pipeline/database_job.hpp"

using namespace mocapz;
using Clock = std::chrono::steady_clock;

namespace {
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

void print_row(const std::string& folder, const pipeline::JobConfig& config) {
  pipeline::JobOptions job;
  job.inputs = {folder};
  job.load = config.load;
  job.codec = config.codec;
  auto t = Clock::now();
  const pipeline::JobResult result = pipeline::run_database_job(job);
  const double encode_s = since(t);
  for (const pipeline::InputFailure& f : result.failures) std::fprintf(stderr, "skipped %s\n", f.message.c_str());
  const std::string path = (std::filesystem::temp_directory_path() / "bench_codec.mcz.h5").string();
  archive::write_archive(path, result.contents);

  std::size_t fixup_bytes = 0;
  long long fixups = 0;
  for (const codec::EncodedMotion& m : result.contents.database.motions) {
    fixup_bytes += codec::fixup_stream_bytes(m, result.contents.database.codebooks[m.codebook]);
    fixups += static_cast<long long>(m.fixup_count());
  }
  archive::ArchiveReader reader(path);
  const archive::PartSizes sizes = reader.part_sizes();
  t = Clock::now();
  std::vector<Motion> decoded(reader.motion_count());
  for (int i = 0; i < reader.motion_count(); ++i) decoded[i] = reader.decode_motion(i);
  const double decode_s = since(t);

  // The originals, to measure against.
  const Discovery found = discover_motions({folder});
  std::map<std::string, MotionSource> by_name;
  for (const MotionSource& s : found.sources) by_name[s.name] = s;
  std::vector<codec::ErrorAccumulator> error(decoded.size());
  SkeletonCache cache;
  tbb::parallel_for(std::size_t(0), decoded.size(), [&](std::size_t i) {
    error[i].add_motion(load_motion(by_name.at(reader.names()[i]), config.load, cache), decoded[i]);
  });
  codec::ErrorAccumulator total;
  for (std::size_t i = 0; i < error.size(); ++i) {
    if (error[i].stats().max_cm > config.codec.tolerance_cm)
      std::fprintf(stderr, "over tolerance: %s max %.3f cm\n", reader.names()[i].c_str(), error[i].stats().max_cm);
    total.merge(error[i]);
  }
  const codec::ErrorStats e = total.stats();
  const double file = static_cast<double>(sizes.file);
  const std::uint64_t other = sizes.file - sizes.codebooks - sizes.motion_streams - sizes.skeletons;
  std::printf("| %s | %zu | %.1f | %.2f | %.0f | %llu | %llu | %zu (%lld) | %llu | %llu | %.1f:1 | %.0f | %.3f | %.3f | %.3f | %.2f | %.2f |\n",
              folder.c_str(), decoded.size(), result.seconds_of_motion, result.input_bytes / 1e6, file,
              static_cast<unsigned long long>(sizes.codebooks),
              static_cast<unsigned long long>(sizes.motion_streams - fixup_bytes), fixup_bytes, fixups,
              static_cast<unsigned long long>(sizes.skeletons), static_cast<unsigned long long>(other),
              result.input_bytes / file, file / result.seconds_of_motion, e.rms_cm, e.p99_cm, e.max_cm, encode_s, decode_s);
  std::remove(path.c_str());
}
}  // namespace

int main(int argc, char** argv) {
  pipeline::JobConfig config;
  std::vector<std::string> folders;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--set" && i + 1 < argc) {
      try {
        pipeline::apply_setting(argv[++i], config);
      } catch (const pipeline::ConfigError& e) {
        std::fprintf(stderr, "bench_codec: %s\n", e.what());
        return 2;
      }
    } else {
      folders.push_back(a);
    }
  }
  if (const std::string err = pipeline::validate(config); !err.empty()) {
    std::fprintf(stderr, "bench_codec: %s\n", err.c_str());
    return 2;
  }
  if (folders.empty()) folders = {"../shared/data/cmu", "../shared/data/cmu-bvh"};
  std::string settings = config.codec.canonical_text();
  std::replace(settings.begin(), settings.end(), '\n', ' ');
  std::printf("Settings: `%s`\n\n", settings.c_str());
  std::printf("| input | motions | seconds | input MB | archive bytes | codebook | clips | fix-ups (count) | skeletons | index, manifest, HDF5 | ratio vs text | bytes/s of motion | RMS cm | p99 cm | max cm | encode s | decode s |\n");
  std::printf("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
  for (const std::string& folder : folders) print_row(folder, config);
  return 0;
}
