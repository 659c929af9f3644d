#include "motion_output.hpp"

#include <filesystem>
#include <sstream>
#include <stdexcept>

#include "codec/decoder.hpp"
#include "mocap/amc.hpp"
#include "mocap/asf.hpp"
#include "mocap/bvh.hpp"
#include "mocap/convert.hpp"
#include "mocap/error.hpp"
#include "mocap/motion_io.hpp"
#include "exit_codes.hpp"

namespace fs = std::filesystem;

namespace mocapz::cli {
namespace {

// Threads to format a motion's frames on: one per 256 frames (≈ 0.3 ms of text here; a side
// thread starts in ≈ 0.1 ms), within the CPUs and `--threads`.
int text_threads(const Motion& motion) { return codec::parts_outside_tbb(motion.frame_count, 256); }

}  // namespace

void write_motion_file(const Motion& motion, const OutputFolder& folder, const std::string& relative,
                       const std::string& original_asf_text) {
  const std::string ext = lower_extension(relative);
  const bool is_amc = motion.skeleton->format == SkeletonFormat::Asf;
  if (ext == ".csv") {
    std::ostringstream out;
    write_positions_csv(motion, out);
    folder.write(relative, out.str());
  } else if (ext == ".bvh") {
    // (Not one expression: `is_amc ? converted : motion` would copy the motion.)
    folder.write(relative, is_amc ? write_bvh(amc_to_bvh(motion).motion, text_threads(motion))
                                  : write_bvh(motion, text_threads(motion)));
  } else if (ext == ".amc") {
    auto write_as_amc = [&](const Motion& amc) {  // (an AMC motion as it is: no copy of it)
      const std::string asf_relative = relative.substr(0, relative.size() - ext.size()) + ".asf";
      folder.write(asf_relative, is_amc && !original_asf_text.empty() ? original_asf_text : write_asf(*amc.skeleton));
      folder.write(relative, write_amc(amc, text_threads(amc)));
    };
    if (is_amc) return write_as_amc(motion);
    // ASF translates only its root: a BVH joint whose position channels change cannot be
    // written as AMC. Said, not written off by centimetres.
    const Conversion c = bvh_to_amc(motion);
    const ConversionError e = conversion_error(motion, c);
    if (e.max_cm > 1e-3)
      throw FormatLimitError(folder.path() + "/" + relative + ": as AMC, joint " + motion.skeleton->bones[e.bone].name +
                             " would move by up to " + std::to_string(e.max_cm) +
                             " cm (its position channels change; ASF translates only its root): write it as .bvh");
    write_as_amc(c.motion);
  } else {
    throw UsageError(folder.path() + "/" + relative + ": expected a .amc, .bvh or .csv name");
  }
}

void write_motion_file(const Motion& motion, const std::string& path, const std::string& original_asf_text) {
  const std::string ext = lower_extension(path);
  if (ext != ".csv" && ext != ".bvh" && ext != ".amc") throw UsageError(path + ": expected a .amc, .bvh or .csv name");
  const fs::path p(path);
  const OutputFolder folder(p.parent_path().string());
  write_motion_file(motion, folder, p.filename().string(), original_asf_text);
}

}  // namespace mocapz::cli
