// `mocapz info <file|folder>...`: what each motion is, and every file that failed.
#include <tbb/parallel_for.h>

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>

#include "archive/archive.hpp"
#include "mocap/error.hpp"
#include "mocap/motion_io.hpp"
#include "commands.hpp"
#include "exit_codes.hpp"

namespace mocapz::cli {
namespace {

struct InfoOptions {
  std::vector<std::string> inputs;
  std::string asf;
  bool json = false;
  LoadSettings load;
  std::uint64_t max_memory = archive::kDefaultMemoryLimit;
};

struct MotionInfo {
  const MotionSource* source = nullptr;
  std::string skeleton;
  int bones = 0, dofs = 0, frames = 0;
  double fps = 0;
  std::uintmax_t bytes = 0;
  std::optional<std::string> error;
};

MotionInfo describe(const MotionSource& source, const LoadSettings& load, SkeletonCache& cache) {
  MotionInfo info;
  info.source = &source;
  try {
    std::error_code ec;
    info.bytes = std::filesystem::file_size(source.motion_path, ec);
    const Motion m = load_motion(source, load, cache);
    info.skeleton = source.format == MotionFormat::Amc
                        ? std::filesystem::path(source.skeleton_path).filename().string()
                        : "(in file)";
    for (const Bone& b : m.skeleton->bones) info.bones += b.end_site ? 0 : 1;
    info.dofs = m.channel_count();
    info.frames = m.frame_count;
    info.fps = m.fps;
  } catch (const InputError& e) {
    info.error = e.what();
  }
  return info;
}

int run_info(const InfoOptions& options) {
  if (options.inputs.size() == 1 && archive::is_archive(options.inputs[0])) return run_archive_info(options.inputs[0], options.json, options.max_memory);
  const Discovery found = discover_motions(options.inputs, options.asf);
  std::vector<MotionInfo> infos(found.sources.size());
  SkeletonCache cache;
  tbb::parallel_for(std::size_t(0), infos.size(),
                    [&](std::size_t i) { infos[i] = describe(found.sources[i], options.load, cache); });

  std::vector<DiscoveryProblem> problems = found.problems;
  long long frames = 0;
  double seconds = 0;
  std::uintmax_t bytes = 0;
  int good = 0;
  for (const MotionInfo& i : infos) {
    if (i.error) {
      problems.push_back({i.source->motion_path, *i.error});
      continue;
    }
    ++good;
    frames += i.frames;
    seconds += i.frames / i.fps;
    bytes += i.bytes;
  }

  if (options.json) {
    nlohmann::json motions = nlohmann::json::array(), errors = nlohmann::json::array();
    for (const MotionInfo& i : infos) {
      if (i.error) continue;
      motions.push_back({{"name", i.source->name},        {"path", i.source->motion_path},
                         {"format", format_name(i.source->format)}, {"skeleton", i.skeleton},
                         {"bones", i.bones},               {"dofs", i.dofs},
                         {"frames", i.frames},             {"fps", i.fps},
                         {"seconds", i.frames / i.fps},    {"bytes", i.bytes}});
    }
    for (const DiscoveryProblem& p : problems) errors.push_back({{"path", p.path}, {"error", p.message}});
    nlohmann::json total = {{"motions", good}, {"frames", frames}, {"seconds", seconds},
                            {"bytes", bytes},  {"errors", problems.size()}};
    std::cout << nlohmann::json{{"motions", motions}, {"errors", errors}, {"total", total}}.dump(2) << "\n";
  } else {
    std::printf("%-28s %-6s %-10s %5s %5s %7s %6s %9s\n", "motion", "format", "skeleton", "bones", "dofs",
                "frames", "fps", "seconds");
    for (const MotionInfo& i : infos) {
      if (i.error) continue;
      std::printf("%-28s %-6s %-10s %5d %5d %7d %6.1f %9.2f\n", i.source->name.c_str(),
                  format_name(i.source->format), i.skeleton.c_str(), i.bones, i.dofs, i.frames, i.fps,
                  i.frames / i.fps);
    }
    std::printf("total: %d motions, %lld frames, %.1f s of motion (%.2f h), %.1f MB, %zu errors\n", good,
                frames, seconds, seconds / 3600.0, bytes / 1e6, problems.size());
  }
  for (const DiscoveryProblem& p : problems) std::fprintf(stderr, "mocapz: error: %s\n", p.message.find(p.path) == 0 ? p.message.c_str() : (p.path + ": " + p.message).c_str());
  if (problems.empty()) return good > 0 ? exit_code::kOk : exit_code::kInput;
  return good > 0 ? exit_code::kPartial : exit_code::kInput;
}

}  // namespace

Action add_info(CLI::App& app) {
  auto options = std::make_shared<InfoOptions>();
  app.add_option("inputs", options->inputs, "Motion files (.amc, .bvh) or folders of them")->required();
  app.add_option("--asf", options->asf, "Skeleton for every AMC (default: <subject>.asf beside it)");
  app.add_flag("--json", options->json, "Print JSON instead of a table");
  app.add_option("--fps", options->load.amc_fps, "Frame rate of AMC files (they do not store it)")
      ->capture_default_str()->check(CLI::PositiveNumber);
  app.add_option("--bvh-cm-per-unit", options->load.bvh_cm_per_unit, "Centimetres per BVH length unit")
      ->capture_default_str()->check(CLI::PositiveNumber);
  add_max_memory_option(app, options->max_memory);
  return [options] { return run_info(*options); };
}

}  // namespace mocapz::cli
