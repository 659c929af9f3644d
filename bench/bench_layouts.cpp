// What the layouts of other exporters cost (issue 12): one shared CMU BVH rewritten into every
// layout of tests/bvh_layouts.hpp (same motion: a dummy root, 6 channels on every joint, ...),
// each compressed alone by the real job, written, decoded back from the archive and measured.
// A layout whose extra channels never change should cost about what the plain file costs:
// they are stored once per motion, not per frame.
//   bench_layouts [BVH...]   (default: ../shared/data/cmu-bvh/01/01_01.bvh and 02/02_01.bvh)
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "archive/archive.hpp"
#include "bvh_layouts.hpp"
#include "codec/error_metric.hpp"
#include "mocap/bvh.hpp"
#include "pipeline/database_job.hpp"

using namespace mocapz;
namespace fs = std::filesystem;

namespace {

struct Row {
  double bytes = 0, seconds = 0, max_cm = 0;
  long long fixups = 0;
};

Row compress_one(const test::BvhLayout& layout, const fs::path& dir) {
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path file = dir / (layout.name + ".bvh");
  std::ofstream(file, std::ios::binary) << layout.text;
  pipeline::JobOptions job;
  job.inputs = {file.string()};
  job.load.bvh_cm_per_unit = layout.cm_per_unit;
  const pipeline::JobResult result = pipeline::run_database_job(job);
  if (!result.failures.empty()) throw std::runtime_error(result.failures.front().message);
  const std::string path = (dir / "a.mcz.h5").string();
  archive::write_archive(path, result.contents);
  archive::ArchiveReader reader(path);
  BvhOptions o;
  o.cm_per_unit = layout.cm_per_unit;
  const Motion original = parse_bvh(layout.text, file.string(), o);
  codec::ErrorAccumulator error;
  error.add_motion(original, reader.decode_motion(0));
  Row r;
  r.bytes = static_cast<double>(fs::file_size(path));
  r.seconds = original.seconds();
  r.max_cm = error.stats().max_cm;
  r.fixups = static_cast<long long>(result.contents.database.motions[0].fixups.size());
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> inputs(argv + 1, argv + argc);
  if (inputs.empty()) inputs = {"../shared/data/cmu-bvh/01/01_01.bvh", "../shared/data/cmu-bvh/02/02_01.bvh"};
  const fs::path dir = fs::temp_directory_path() / ("bench_layouts_" + std::to_string(::getpid()));
  std::printf("| source | layout | channels | archive bytes | bytes/s of motion | vs plain | fix-ups | max cm |\n");
  std::printf("|---|---|---:|---:|---:|---:|---:|---:|\n");
  for (const std::string& input : inputs) {
    const Motion source = read_bvh(input);
    test::BvhLayout plain;
    plain.name = "plain";
    plain.text = write_bvh(source);
    std::vector<test::BvhLayout> layouts = test::bvh_layouts(source);
    layouts.insert(layouts.begin(), plain);
    double plain_bytes = 0;
    for (const test::BvhLayout& l : layouts) {
      if (l.name.rfind("frames_", 0) == 0 || l.name == "trailing_whitespace" || l.name == "padded_names" ||
          l.name == "mixed_crlf" || l.name == "exponents_3_digits")
        continue;  // text quirks: the same numbers as plain
      const Row r = compress_one(l, dir);
      if (l.name == "plain") plain_bytes = r.bytes;
      BvhOptions o;
      o.cm_per_unit = l.cm_per_unit;
      const int channels = parse_bvh(l.text, l.name + ".bvh", o).channel_count();
      std::printf("| %s | %s | %d | %.0f | %.0f | %.2f× | %lld | %.3f |\n", fs::path(input).stem().c_str(), l.name.c_str(),
                  channels, r.bytes, r.bytes / r.seconds, r.bytes / plain_bytes, r.fixups, r.max_cm);
      std::fflush(stdout);
    }
  }
  fs::remove_all(dir);
  return 0;
}
