#include "cli/motion_output.hpp"

#include <filesystem>
#include <sstream>
#include <stdexcept>

#include "mocap/amc.hpp"
#include "mocap/asf.hpp"
#include "mocap/bvh.hpp"
#include "mocap/convert.hpp"

namespace fs = std::filesystem;

namespace mocapz::cli {
namespace {
std::string lower_extension(const std::string& path) {
  std::string e = fs::path(path).extension().string();
  for (char& c : e) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return e;
}
}  // namespace

Motion slice_frames(const Motion& m, int first, int last) {
  Motion out = m;
  const int channels = m.channel_count();
  out.frame_count = last - first;
  out.values.assign(m.values.begin() + std::size_t(first) * channels, m.values.begin() + std::size_t(last) * channels);
  out.first_frame_number = m.first_frame_number + first;
  return out;
}

void write_motion_file(const Motion& motion, const OutputFolder& folder, const std::string& relative,
                       const std::string& original_asf_text) {
  const std::string ext = lower_extension(relative);
  const bool is_amc = motion.skeleton->format == SkeletonFormat::Asf;
  if (ext == ".csv") {
    std::ostringstream out;
    write_positions_csv(motion, out);
    folder.write(relative, out.str());
  } else if (ext == ".bvh") {
    folder.write(relative, write_bvh(is_amc ? amc_to_bvh(motion).motion : motion));
  } else if (ext == ".amc") {
    const Motion amc = is_amc ? motion : bvh_to_amc(motion).motion;
    const std::string asf_relative = relative.substr(0, relative.size() - ext.size()) + ".asf";
    folder.write(asf_relative, is_amc && !original_asf_text.empty() ? original_asf_text : write_asf(*amc.skeleton));
    folder.write(relative, write_amc(amc));
  } else {
    throw std::invalid_argument(folder.path() + "/" + relative + ": expected a .amc, .bvh or .csv name");
  }
}

void write_motion_file(const Motion& motion, const std::string& path, const std::string& original_asf_text) {
  const std::string ext = lower_extension(path);
  if (ext != ".csv" && ext != ".bvh" && ext != ".amc") throw std::invalid_argument(path + ": expected a .amc, .bvh or .csv name");
  const fs::path p(path);
  const OutputFolder folder(p.parent_path().string());
  write_motion_file(motion, folder, p.filename().string(), original_asf_text);
}

}  // namespace mocapz::cli
