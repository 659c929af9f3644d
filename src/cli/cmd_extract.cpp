// `mocapz extract db.mcz.h5 --motion NAME [--frames A:B] -o out.amc|out.bvh|out.csv`: decodes
// only the motions asked for (their bytes, codebook and skeleton), writes each in the format
// its name says. `--all -o DIR/` writes every motion in its original format.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>

#include "archive/archive.hpp"
#include "mocap/error.hpp"
#include "commands.hpp"
#include "exit_codes.hpp"
#include "motion_output.hpp"

namespace fs = std::filesystem;

namespace mocapz::cli {
namespace {

struct ExtractOptions {
  std::string archive, output, frames;
  std::vector<std::string> motions;
  bool all = false;
  int threads = 0;
  std::uint64_t max_memory = archive::kDefaultMemoryLimit;
};

// "A:B" (either side may be empty) → [first, last) within [0, frames).
bool parse_frames(const std::string& text, int frames, int& first, int& last) {
  const auto colon = text.find(':');
  if (colon == std::string::npos) return false;
  try {
    const std::string a = text.substr(0, colon), b = text.substr(colon + 1);
    std::size_t used = 0;
    first = a.empty() ? 0 : std::stoi(a, &used);
    if (!a.empty() && used != a.size()) return false;
    last = b.empty() ? frames : std::stoi(b, &used);
    if (!b.empty() && used != b.size()) return false;
  } catch (const std::exception&) {
    return false;
  }
  return 0 <= first && first < last && last <= frames;
}

int run_extract(const ExtractOptions& o) {
  if (o.all && !o.motions.empty()) {
    std::fprintf(stderr, "mocapz: error: give --motion or --all, not both\n");
    return exit_code::kUsage;
  }
  if (!o.all && o.motions.empty()) {
    std::fprintf(stderr, "mocapz: error: expected --motion NAME (or --all)\n");
    return exit_code::kUsage;
  }
  if ((o.all || o.motions.size() > 1) && !fs::is_directory(o.output)) {
    std::fprintf(stderr, "mocapz: error: -o %s: several motions need an existing folder\n", o.output.c_str());
    return exit_code::kUsage;
  }
  const auto limit = limit_threads(o.threads);
  const auto start = std::chrono::steady_clock::now();
  // An ArchiveError, output error or format limit leaves through main (exit 6, 5, 2).
  archive::ArchiveReader reader(o.archive, o.max_memory);
  // Into a folder, each motion under its stored name (checked by the reader: a relative
  // path with no way out); else the one file the user named.
  const bool into_folder = fs::is_directory(o.output);
  std::unique_ptr<OutputFolder> folder;
  if (into_folder) folder = std::make_unique<OutputFolder>(o.output);
  std::vector<int> wanted;
  if (o.all) {
    for (int i = 0; i < reader.motion_count(); ++i) wanted.push_back(i);
  } else {
    for (const std::string& name : o.motions) {
      const int i = reader.find(name);
      if (i < 0) {
        std::fprintf(stderr, "mocapz: error: %s: no motion named '%s' (or the name is ambiguous; `mocapz info %s` lists them)\n",
                     o.archive.c_str(), name.c_str(), o.archive.c_str());
        return exit_code::kUsage;
      }
      wanted.push_back(i);
    }
  }
  for (int i : wanted) {
    codec::FrameWindow window{0, reader.frames(i)};
    if (!o.frames.empty()) {
      int first = 0, last = 0;
      if (!parse_frames(o.frames, reader.frames(i), first, last)) {
        std::fprintf(stderr, "mocapz: error: --frames %s: expected A:B with 0 <= A < B <= %d for %s\n", o.frames.c_str(),
                     reader.frames(i), reader.names()[i].c_str());
        return exit_code::kUsage;
      }
      window = {first, last - first};
    }
    const Motion motion = reader.decode_motion(i, window);
    const std::string asf = reader.format(i) == MotionFormat::Amc ? reader.skeleton_text(i) : "";
    if (into_folder)
      write_motion_file(motion, *folder, reader.names()[i] + (reader.format(i) == MotionFormat::Amc ? ".amc" : ".bvh"), asf);
    else
      write_motion_file(motion, o.output, asf);
  }
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  std::fprintf(stderr, "mocapz: extracted %zu motion(s) in %.1f ms\n", wanted.size(), ms);
  return exit_code::kOk;
}

}  // namespace

Action add_extract(CLI::App& app) {
  auto o = std::make_shared<ExtractOptions>();
  app.add_option("archive", o->archive, "A mocapz archive")->required()->check(CLI::ExistingFile);
  app.add_option("--motion", o->motions, "Motion to extract (its name, or the part after the last '/'); repeatable");
  app.add_flag("--all", o->all, "Every motion, into the folder given by -o");
  app.add_option("--frames", o->frames, "Frames A:B only (0-based, B exclusive)");
  app.add_option("-o,--output", o->output, "Output .amc (+ .asf), .bvh or .csv; a folder for several")->required();
  add_threads_option(app, o->threads);
  add_max_memory_option(app, o->max_memory);
  return [o] { return run_extract(*o); };
}

}  // namespace mocapz::cli
