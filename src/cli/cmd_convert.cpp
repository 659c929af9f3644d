// `mocapz convert IN -o OUT`: AMC ↔ BVH, or joint positions as CSV (`frame,joint,x,y,z`, cm).
#include <filesystem>

#include "mocap/error.hpp"
#include "mocap/motion_io.hpp"
#include "commands.hpp"
#include "exit_codes.hpp"
#include "motion_output.hpp"

namespace fs = std::filesystem;

namespace mocapz::cli {
namespace {

struct ConvertOptions {
  std::string input, output, asf;
  LoadSettings load;
};

int run_convert(const ConvertOptions& options) {
  const std::string out_ext = lower_extension(options.output);
  if (out_ext != ".amc" && out_ext != ".bvh" && out_ext != ".csv") {
    std::fprintf(stderr, "mocapz: error: output %s: expected a .amc, .bvh or .csv name\n", options.output.c_str());
    return exit_code::kUsage;
  }
  const Discovery found = discover_motions({options.input}, options.asf);
  if (!found.problems.empty()) {
    std::fprintf(stderr, "mocapz: error: %s: %s\n", found.problems[0].path.c_str(), found.problems[0].message.c_str());
    return exit_code::kInput;
  }
  if (found.sources.size() != 1) {
    std::fprintf(stderr, "mocapz: error: %s: expected one motion file\n", options.input.c_str());
    return exit_code::kUsage;
  }
  SkeletonCache cache;
  const MotionSource& source = found.sources[0];
  const Motion motion = load_motion(source, options.load, cache);
  write_motion_file(motion, options.output, "");  // its errors leave through main (exit 2 or 5)
  return exit_code::kOk;
}

}  // namespace

Action add_convert(CLI::App& app) {
  auto options = std::make_shared<ConvertOptions>();
  app.add_option("input", options->input, "A .amc (its ASF found beside it) or .bvh file")->required();
  app.add_option("-o,--output", options->output, "Output: .amc (+ .asf beside it), .bvh or .csv")->required();
  app.add_option("--asf", options->asf, "Skeleton of the AMC input (default: <subject>.asf beside it)");
  app.add_option("--fps", options->load.amc_fps, "Frame rate of an AMC input")->capture_default_str()->check(CLI::PositiveNumber);
  app.add_option("--bvh-cm-per-unit", options->load.bvh_cm_per_unit, "Centimetres per BVH length unit")
      ->capture_default_str()->check(CLI::PositiveNumber);
  return [options] { return run_convert(*options); };
}

}  // namespace mocapz::cli
