// `mocapz view db.mcz.h5 --motion NAME [--against ORIGINAL] -o page.html`: one self-contained
// page that plays the decoded motion, beside or over the original, each joint coloured by its
// error (docs/VIEWER.md). `-o data.json` writes only the page's data.
#include <cstdio>
#include <filesystem>

#include "archive/archive.hpp"
#include "mocap/error.hpp"
#include "mocap/fk.hpp"
#include "mocap/motion_io.hpp"
#include "commands.hpp"
#include "exit_codes.hpp"
#include "heap.hpp"
#include "output_folder.hpp"
#include "view_page.hpp"

namespace fs = std::filesystem;

namespace mocapz::cli {
namespace {

struct ViewOptions {
  std::string archive, motion, against, output;
  bool no_original = false;
  std::uint64_t max_memory = archive::kDefaultMemoryLimit;
};

// The original motion file, read on the archive's own skeleton settings (frame rate, BVH
// unit); it must describe the same joints over the same frames as the decoded motion.
Motion read_original(const std::string& path, const Motion& decoded) {
  const Discovery found = discover_motions({path});
  if (!found.problems.empty()) throw InputError(found.problems[0].path, 0, 0, found.problems[0].message);
  if (found.sources.size() != 1) throw UsageError("--against " + path + ": expected one .amc or .bvh file");
  LoadSettings load;
  load.amc_fps = decoded.fps;
  load.bvh_cm_per_unit = decoded.skeleton->cm_per_unit;
  SkeletonCache cache;
  Motion original = load_motion(found.sources[0], load, cache);
  const Skeleton &a = *original.skeleton, &b = *decoded.skeleton;
  bool same = a.format == b.format && a.bones.size() == b.bones.size() && joint_point_count(a) == joint_point_count(b);
  for (std::size_t k = 0; same && k < a.bones.size(); ++k) same = a.bones[k].name == b.bones[k].name && a.bones[k].dofs == b.bones[k].dofs;
  if (!same) throw UsageError("--against " + path + ": not the skeleton of the archived motion (its bones or channels differ)");
  if (original.frame_count != decoded.frame_count)
    throw UsageError("--against " + path + ": " + std::to_string(original.frame_count) + " frames, the archived motion has " +
                     std::to_string(decoded.frame_count));
  return original;
}

int run_view(const ViewOptions& o) {
  const std::string ext = lower_extension(o.output);
  if (ext != ".html" && ext != ".json") throw UsageError(o.output + ": expected a .html (the page) or .json (its data) name");
  if (ext == ".html" && !has_view_page())
    throw UsageError("this mocapz was built without the viewer page (-DMOCAPZ_VIEWER=OFF, or no node and npm when it was built); -o x.json writes its data");
  share_main_heap();  // its runs decode on side threads too (cli/heap.hpp)
  archive::ArchiveReader reader(o.archive, o.max_memory);
  const int i = reader.find(o.motion);
  if (i < 0) {
    std::fprintf(stderr, "mocapz: error: %s: no motion named '%s' (or the name is ambiguous; `mocapz info %s` lists them)\n",
                 o.archive.c_str(), o.motion.c_str(), o.archive.c_str());
    return exit_code::kUsage;
  }
  const Motion decoded = reader.decode_motion(i);
  // The original: --against, else the file the archive was made from when it is still there.
  std::string against = o.against;
  if (against.empty() && !o.no_original && fs::is_regular_file(reader.source_path(i))) against = reader.source_path(i);
  Motion original;
  if (!against.empty()) original = read_original(against, decoded);
  ViewData data;
  data.name = reader.names()[i];
  data.decoded = &decoded;
  data.original = against.empty() ? nullptr : &original;
  data.original_name = against;
  data.tolerance_cm = reader.settings().tolerance_cm;
  const std::string json = view_data_json(data);
  const fs::path out(o.output);
  OutputFolder(out.parent_path().string()).write(out.filename().string(), ext == ".json" ? json : view_page(json));
  std::fprintf(stderr, "mocapz: wrote %s (%s, %d frames%s)\n", o.output.c_str(), data.name.c_str(), decoded.frame_count,
               against.empty() ? "; no original: error colours need --against" : ("; against " + against).c_str());
  return exit_code::kOk;
}

}  // namespace

Action add_view(CLI::App& app) {
  auto o = std::make_shared<ViewOptions>();
  app.add_option("archive", o->archive, "A mocapz archive")->required()->check(CLI::ExistingFile);
  app.add_option("--motion", o->motion, "Motion to show (its name, or the part after the last '/')")->required();
  app.add_option("--against", o->against,
                 "The original motion file, drawn beside or over the decoded one, joints coloured by their error "
                 "(default: the file the archive was made from, if it is still there)");
  app.add_flag("--no-original", o->no_original, "Do not look for the original file");
  app.add_option("-o,--output", o->output, "The page to write (.html), or only its data (.json)")->required();
  add_max_memory_option(app, o->max_memory);
  return [o] { return run_view(*o); };
}

}  // namespace mocapz::cli
