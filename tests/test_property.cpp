// The tolerance over random valid inputs (issue 12, tests/random_motion.hpp): every random
// BVH or ASF/AMC (every third seed) is compressed by the real job, decoded from the archive
// and measured joint point by joint point;
// none may be over the tolerance, and the job must never report one that is as fine. Small
// here; scripts/property_test.sh runs it long (MOCAPZ_PROPERTY_COUNT, MOCAPZ_PROPERTY_SEED).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>

#include "archive/archive.hpp"
#include "codec/error_metric.hpp"
#include "mocap/amc.hpp"
#include "mocap/asf.hpp"
#include "mocap/bvh.hpp"
#include "pipeline/database_job.hpp"
#include "random_motion.hpp"

using namespace mocapz;
namespace fs = std::filesystem;

namespace {
std::uint64_t env_number(const char* name, std::uint64_t fallback) {
  const char* v = std::getenv(name);
  return v && *v ? std::strtoull(v, nullptr, 10) : fallback;
}

bool is_asf(std::uint64_t seed) { return seed % 3 == 0; }

Motion parse_random(const test::RandomMotion& r, const std::string& name) {
  if (r.asf.empty()) {
    BvhOptions o;
    o.cm_per_unit = r.cm_per_unit;
    return parse_bvh(r.text, name + ".bvh", o);
  }
  auto skeleton = std::make_shared<const Skeleton>(parse_asf(r.asf, name + ".asf"));
  return parse_amc(r.text, name + ".amc", skeleton, r.fps);
}
}  // namespace

TEST(Property, RandomValidMotionsComeBackWithinTheTolerance) {
  const std::uint64_t count = env_number("MOCAPZ_PROPERTY_COUNT", 48), first = env_number("MOCAPZ_PROPERTY_SEED", 1);
  constexpr std::uint64_t kBatch = 48;  // motions per job (per BVH unit or AMC rate)
  // MOCAPZ_PROPERTY_KEEP=DIR keeps the last job's files there (to rerun one by hand).
  const char* keep = std::getenv("MOCAPZ_PROPERTY_KEEP");
  const fs::path dir = keep && *keep ? fs::path(keep) : fs::temp_directory_path() / ("mocapz_property_" + std::to_string(::getpid()));
  std::uint64_t checked = 0, asf_checked = 0;
  double worst = 0;
  for (std::uint64_t start = first; start < first + count; start += kBatch) {
    // A job takes one BVH unit and one AMC rate: BVH grouped by unit, AMC by rate.
    std::map<std::pair<bool, double>, std::vector<std::pair<std::string, test::RandomMotion>>> groups;
    for (std::uint64_t seed = start; seed < std::min(first + count, start + kBatch); ++seed) {
      test::RandomMotion r = is_asf(seed) ? test::random_asf_amc(seed) : test::random_bvh(seed);
      std::string name = is_asf(seed) ? "a" : "r";  // (not "r" + ...: GCC 12's -Wrestrict false positive)
      name += std::to_string(seed);
      if (is_asf(seed)) name += "_01";
      const std::pair<bool, double> key(is_asf(seed), is_asf(seed) ? r.fps : r.cm_per_unit);
      groups[key].emplace_back(name, std::move(r));
    }
    for (const auto& [key, group] : groups) {
      fs::remove_all(dir);
      fs::create_directories(dir);
      std::map<std::string, const test::RandomMotion*> of_name;
      for (const auto& [name, r] : group) {
        if (r.asf.empty()) {
          std::ofstream(dir / (name + ".bvh"), std::ios::binary) << r.text;
        } else {
          std::ofstream(dir / (name + ".amc"), std::ios::binary) << r.text;
          std::ofstream(dir / (name.substr(0, name.size() - 3) + ".asf"), std::ios::binary) << r.asf;
        }
        of_name[name] = &r;
      }
      pipeline::JobOptions job;
      job.inputs = {dir.string()};
      if (key.first)
        job.load.amc_fps = key.second;
      else
        job.load.bvh_cm_per_unit = key.second;
      const pipeline::JobResult result = pipeline::run_database_job(job);
      ASSERT_TRUE(result.failures.empty()) << result.failures.front().message;
      const std::string path = (dir / "p.mcz.h5").string();
      archive::write_archive(path, result.contents);
      archive::ArchiveReader reader(path);
      ASSERT_EQ(reader.motion_count(), static_cast<int>(group.size()));
      for (int i = 0; i < reader.motion_count(); ++i) {
        const test::RandomMotion& r = *of_name.at(reader.names()[i]);
        const Motion original = parse_random(r, reader.names()[i]);
        codec::ErrorAccumulator error;
        error.add_motion(original, reader.decode_motion(i));
        const double max_cm = error.stats().max_cm;
        const bool reported = std::find(result.over_tolerance.begin(), result.over_tolerance.end(), reader.names()[i]) !=
                              result.over_tolerance.end();
        EXPECT_LE(max_cm, job.codec.tolerance_cm) << r.description;
        EXPECT_EQ(reported, !(max_cm <= job.codec.tolerance_cm)) << r.description << ": the job's verdict differs";
        worst = std::max(worst, max_cm);
        ++checked;
        asf_checked += !r.asf.empty();
      }
    }
  }
  if (!(keep && *keep)) fs::remove_all(dir);
  EXPECT_EQ(checked, count);
  std::printf("property: %llu random motions (%llu ASF/AMC; seeds %llu..%llu), worst max joint error %.4f cm\n",
              static_cast<unsigned long long>(checked), static_cast<unsigned long long>(asf_checked),
              static_cast<unsigned long long>(first),
              static_cast<unsigned long long>(first + count - 1), worst);
}
