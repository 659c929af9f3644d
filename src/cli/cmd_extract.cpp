// `mocapz extract db.mcz.h5 --motion NAME [--frames A:B] -o out.amc|out.bvh|out.csv`: decodes
// only the motions asked for (their bytes, codebook and skeleton), writes each in the format
// its name says. `--all -o DIR/` writes every motion in its original format.
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <ios>
#include <memory>

#include "archive/archive.hpp"
#include "mocap/error.hpp"
#include "mocap/motion_io.hpp"
#include "mocap/text_rounding.hpp"
#include "commands.hpp"
#include "exit_codes.hpp"
#include "heap.hpp"
#include "motion_output.hpp"
#include "progress.hpp"

namespace fs = std::filesystem;

namespace mocapz::cli {
namespace {

struct ExtractOptions {
  std::string archive, output, frames, precision = "source";
  std::vector<std::string> motions;
  bool all = false, quiet = false;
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

// `--precision`: "source" (-1: the source file's significant digits), "exact" (0: shortest
// exact text) or 1..17 digits; -2 when it is none of them.
int parse_precision(const std::string& text) {
  if (text == "source") return -1;
  if (text == "exact") return 0;
  int digits = 0;
  const auto r = std::from_chars(text.data(), text.data() + text.size(), digits);
  return r.ec == std::errc() && r.ptr == text.data() + text.size() && digits >= 1 && digits <= 17 ? digits : -2;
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
  const int precision = parse_precision(o.precision);
  if (precision == -2) {
    std::fprintf(stderr, "mocapz: error: --precision %s: expected source, exact or a digit count from 1 to 17\n",
                 o.precision.c_str());
    return exit_code::kUsage;
  }
  // A folder: several motions, or a name ending in '/'; made (with its parents) if missing.
  if ((o.all || o.motions.size() > 1 || o.output.ends_with('/')) && !fs::is_directory(o.output)) {
    std::error_code error;
    fs::create_directories(o.output, error);
    if (error || !fs::is_directory(o.output))
      throw std::ios_base::failure(o.output + ": cannot create the folder" + (error ? ": " + error.message() : ""));
  }
  const auto limit = limit_threads(o.threads);
  share_main_heap();  // a long motion's runs decode on side threads too (cli/heap.hpp)
  const auto start = std::chrono::steady_clock::now();
  // An ArchiveError, output error or format limit leaves through main (exit 6, 5, 2).
  auto owned = std::make_shared<archive::ArchiveReader>(o.archive, o.max_memory);
  archive::ArchiveReader& reader = *owned;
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
  // A line of progress for several motions only (one is done before it could say anything).
  ProgressLine progress(o.quiet || wanted.size() < 2);
  long long frames_total = 0, frames_done = 0;
  for (int i : wanted) frames_total += reader.frames(i);
  std::size_t done = 0;
  for (int i : wanted) {
    progress.update({"extract", done++, wanted.size(), frames_done, frames_total});
    frames_done += reader.frames(i);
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
    Motion motion = reader.decode_motion(i, window);
    if (precision >= 0) motion.significant_digits = precision;
    const std::string own_ext = reader.format(i) == MotionFormat::Amc ? ".amc" : ".bvh";
    const std::string relative = into_folder ? reader.names()[i] + own_ext : fs::path(o.output).filename().string();
    // The digits are used only for a file of the motion's own format (CSV has its own, a
    // conversion its exact numbers). The tolerance holds for that file too: where rounding
    // could take a joint past it (the stored error plus the rounding's: its pose-free bound,
    // and where that leaves too little room the rounding measured through FK), the numbers
    // are written exact instead. An ASF in radians rounds other numbers than these: exact.
    const double tolerance = reader.settings().tolerance_cm;
    if (motion.significant_digits > 0 && lower_extension(relative) == own_ext) {
      if (motion.skeleton->asf_angle_radians) {
        std::fprintf(stderr, "mocapz: %s: written with exact numbers (its ASF is in radians: the source's digits would round "
                     "other numbers than the decoded ones)\n", reader.names()[i].c_str());
        motion.significant_digits = 0;
      } else if (const double stored = reader.stored_max_error(i);
                 stored + rounding_bound_cm(motion, motion.significant_digits) > tolerance &&
                 stored + rounding_error_cm(motion, motion.significant_digits) > tolerance) {
        std::fprintf(stderr, "mocapz: %s: written with exact numbers (%d significant digits could take a joint past the %.6g cm "
                     "tolerance)\n", reader.names()[i].c_str(), motion.significant_digits, tolerance);
        motion.significant_digits = 0;
      }
    }
    const std::string asf = reader.format(i) == MotionFormat::Amc ? reader.skeleton_text(i) : "";
    if (into_folder)
      write_motion_file(motion, *folder, relative, asf);
    else
      write_motion_file(motion, o.output, asf);
  }
  progress.update({"extract", wanted.size(), wanted.size(), frames_total, frames_total});
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  std::fprintf(stderr, "mocapz: extracted %zu motion(s) in %.1f ms\n", wanted.size(), ms);
  keep_until_exit(std::move(owned));
  return exit_code::kOk;
}

}  // namespace

Action add_extract(CLI::App& app) {
  auto o = std::make_shared<ExtractOptions>();
  app.add_option("archive", o->archive, "A mocapz archive")->required()->check(CLI::ExistingFile);
  app.add_option("--motion", o->motions, "Motion to extract (its name, or the part after the last '/'); repeatable");
  app.add_flag("--all", o->all, "Every motion, into the folder given by -o");
  app.add_option("--frames", o->frames, "Frames A:B only (0-based, B exclusive)");
  app.add_option("-o,--output", o->output, "Output .amc (+ .asf), .bvh or .csv; a folder (made if missing) for several, or DIR/")
      ->required();
  app.add_option("--precision", o->precision,
                 "Numbers of AMC/BVH output: source (the source file's significant digits, default), exact, or 1-17 digits");
  add_threads_option(app, o->threads);
  add_max_memory_option(app, o->max_memory);
  app.add_flag("-q,--quiet", o->quiet, "No progress line");
  return [o] { return run_extract(*o); };
}

}  // namespace mocapz::cli
