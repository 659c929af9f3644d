// What the layouts of other exporters cost (issue 12): one shared CMU BVH rewritten into every
// layout of tests/bvh_layouts.hpp (same motion: a dummy root, 6 channels on every joint, ...),
// each compressed alone by the real job, written, decoded back from the archive and measured.
// A layout whose extra channels never change should cost about what the plain file costs:
// they are stored once per motion, not per frame. Then the same for ASF (tests/asf_layouts.hpp:
// bones with `tx ty tz` and `l`, at zero and moving) from ../shared/data/cmu/01/01_01.amc.
//   bench_layouts [BVH...]   (default: ../shared/data/cmu-bvh/01/01_01.bvh and 02/02_01.bvh)
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "archive/archive.hpp"
#include "asf_layouts.hpp"
#include "bvh_layouts.hpp"
#include "codec/error_metric.hpp"
#include "mocap/amc.hpp"
#include "mocap/asf.hpp"
#include "mocap/bvh.hpp"
#include "pipeline/database_job.hpp"

using namespace mocapz;
namespace fs = std::filesystem;

namespace {

struct Row {
  double bytes = 0, seconds = 0, max_cm = 0;
  long long fixups = 0;
};

// Compresses `original`, written as `files` (name, text; the first is the motion) into `dir`,
// alone with the real job, and measures it decoded from the archive.
Row compress_one(const std::vector<std::pair<std::string, std::string>>& files, const Motion& original,
                 double cm_per_unit, const fs::path& dir) {
  fs::remove_all(dir);
  fs::create_directories(dir);
  for (const auto& [name, text] : files) std::ofstream(dir / name, std::ios::binary) << text;
  // The input named relative to the folder (the job run from it): the archive stores each
  // motion's path as given, so the rows do not depend on where the folder is.
  pipeline::JobOptions job;
  job.inputs = {files.front().first};
  job.load.bvh_cm_per_unit = cm_per_unit;
  const fs::path from = fs::current_path();
  fs::current_path(dir);
  const pipeline::JobResult result = pipeline::run_database_job(job);
  fs::current_path(from);
  if (!result.failures.empty()) throw std::runtime_error(result.failures.front().message);
  const std::string path = (dir / "a.mcz.h5").string();
  archive::write_archive(path, result.contents);
  archive::ArchiveReader reader(path);
  codec::ErrorAccumulator error;
  error.add_motion(original, reader.decode_motion(0));
  Row r;
  r.bytes = static_cast<double>(fs::file_size(path));
  r.seconds = original.seconds();
  r.max_cm = error.stats().max_cm;
  r.fixups = static_cast<long long>(result.contents.database.motions[0].fixup_count());
  return r;
}

void print_row(const std::string& source, const std::string& layout, int channels, const Row& r, double plain_bytes) {
  std::printf("| %s | %s | %d | %.0f | %.0f | %.2f× | %lld | %.3f |\n", source.c_str(), layout.c_str(), channels, r.bytes,
              r.bytes / r.seconds, r.bytes / plain_bytes, r.fixups, r.max_cm);
  std::fflush(stdout);
}

void asf_rows(const std::string& asf_path, const std::string& amc_path, const fs::path& dir) {
  auto sk = std::make_shared<const Skeleton>(read_asf(asf_path));
  const Motion source = read_amc(amc_path, sk, 120.0);
  std::vector<test::AsfLayout> layouts = test::asf_layouts(source);
  layouts.insert(layouts.begin(), test::AsfLayout{"plain", write_asf(*sk), write_amc(source), true});
  double plain_bytes = 0;
  for (const test::AsfLayout& l : layouts) {
    auto parsed = std::make_shared<const Skeleton>(parse_asf(l.asf, l.name + ".asf"));
    const Motion m = parse_amc(l.amc, l.name + "_01.amc", parsed, 120.0);
    const Row r = compress_one({{l.name + "_01.amc", l.amc}, {l.name + ".asf", l.asf}}, m, 1.0, dir);
    if (l.name == "plain") plain_bytes = r.bytes;
    print_row(fs::path(amc_path).stem().string(), "asf " + l.name, m.channel_count(), r, plain_bytes);
  }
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
      BvhOptions o;
      o.cm_per_unit = l.cm_per_unit;
      const Motion m = parse_bvh(l.text, l.name + ".bvh", o);
      const Row r = compress_one({{l.name + ".bvh", l.text}}, m, l.cm_per_unit, dir);
      if (l.name == "plain") plain_bytes = r.bytes;
      print_row(fs::path(input).stem().string(), l.name, m.channel_count(), r, plain_bytes);
    }
  }
  asf_rows("../shared/data/cmu/01/01.asf", "../shared/data/cmu/01/01_01.amc", dir);
  fs::remove_all(dir);
  return 0;
}
