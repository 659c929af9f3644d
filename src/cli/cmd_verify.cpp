// `mocapz verify db.mcz.h5 [--against FOLDER]`: checks structure and every checksum, decodes
// every motion, and with --against measures each against its original (docs/METHOD.md §6.1).
#include <tbb/parallel_for.h>

#include <atomic>
#include <cstdio>
#include <map>
#include <mutex>

#include "archive/archive.hpp"
#include "codec/error_metric.hpp"
#include "mocap/error.hpp"
#include "mocap/fk.hpp"
#include "mocap/motion_io.hpp"
#include "commands.hpp"
#include "exit_codes.hpp"
#include "progress.hpp"

namespace mocapz::cli {
namespace {

struct VerifyOptions {
  std::string archive, against;
  double fps = 0, bvh_cm_per_unit = 0;  // 0: what the archive recorded for each motion
  int threads = 0;
  bool quiet = false;
  std::uint64_t max_memory = archive::kDefaultMemoryLimit;
};

// Why `original` cannot be the motion the archive decoded to `decoded` ("" if it can be).
std::string why_not_comparable(const Motion& original, const Motion& decoded) {
  if (original.frame_count != decoded.frame_count)
    return "has " + std::to_string(original.frame_count) + " frames, the archive's motion " +
           std::to_string(decoded.frame_count);
  const int joints = joint_point_count(*original.skeleton), stored = joint_point_count(*decoded.skeleton);
  if (joints != stored)
    return "its skeleton has " + std::to_string(joints) + " joints, the archive's " + std::to_string(stored);
  return "";
}

int run_verify(const VerifyOptions& o) {
  const auto limit = limit_threads(o.threads);
  int problems = 0;
  // An ArchiveError leaves through main (exit 6).
  auto owned = std::make_shared<archive::ArchiveReader>(o.archive, o.max_memory);
  archive::ArchiveReader& reader = *owned;
  reader.check_all_datasets();
  reader.manifest();
  const double tolerance = reader.settings().tolerance_cm;
  std::map<std::string, MotionSource> originals;
  if (!o.against.empty()) {
    const Discovery d = discover_motions({o.against});
    for (const MotionSource& s : d.sources) originals[s.name] = s;
  }
  const int n = reader.motion_count();
  std::vector<Motion> decoded(n);
  std::vector<std::string> failure(n);
  // The decoded motions are kept for --against only, and then within --max-memory in all
  // (each decode is checked on its own by the reader).
  std::uint64_t kept = 0;
  ProgressLine progress(o.quiet);
  long long frames_total = 0, frames_done = 0;
  for (int i = 0; i < n; ++i) frames_total += reader.frames(i);
  for (int i = 0; i < n; ++i) {  // HDF5 reads are serial; decoding is the cheap part
    progress.update({"decode", std::size_t(i), std::size_t(n), frames_done, frames_total});
    frames_done += reader.frames(i);
    try {
      Motion m = reader.decode_motion(i);
      if (o.against.empty()) continue;
      const std::uint64_t bytes = m.values.size() * sizeof(double);
      if (bytes > o.max_memory - kept)
        throw archive::ArchiveError(o.archive + ": the decoded motions up to " + reader.names()[i] +
                                    " need more than the memory limit of " + std::to_string(o.max_memory >> 20) +
                                    " MB (--max-memory) to compare with --against");
      kept += bytes;
      decoded[i] = std::move(m);
    } catch (const archive::ArchiveError& e) {
      failure[i] = e.what();
    }
  }
  progress.update({"decode", std::size_t(n), std::size_t(n), frames_total, frames_total});
  std::vector<codec::ErrorStats> measured(n);
  SkeletonCache cache;
  std::atomic<std::size_t> compared{0};
  std::atomic<long long> frames_compared{0};
  // Each motion against its original (the failure or the error it measures).
  const auto compare = [&](int i) {
    if (!failure[i].empty()) return;
    auto it = originals.find(reader.names()[i]);
    if (it == originals.end()) {
      failure[i] = "no original named " + reader.names()[i] + " under " + o.against;
      return;
    }
    try {
      // The originals are read as compress read them: the rate and unit each motion has in
      // the archive (a guessed unit, a per-input override), unless given here.
      LoadSettings load;
      load.amc_fps = o.fps > 0 ? o.fps : decoded[i].fps;
      load.bvh_cm_per_unit = o.bvh_cm_per_unit > 0 ? o.bvh_cm_per_unit : decoded[i].skeleton->cm_per_unit;
      const Motion original = load_motion(it->second, load, cache);
      if (const std::string why = why_not_comparable(original, decoded[i]); !why.empty()) {
        failure[i] = it->second.motion_path + ": " + why;
        return;
      }
      codec::ErrorAccumulator e;
      e.add_motion(original, decoded[i]);
      measured[i] = e.stats();
    } catch (const InputError& e) {
      failure[i] = e.what();
    }
  };
  // (Without --against nothing is compared: TBB is not started for nothing.)
  if (!o.against.empty()) tbb::parallel_for(0, n, [&](int i) {
    compare(i);
    progress.update({"compare", ++compared, std::size_t(n), frames_compared += reader.frames(i), frames_total});
  });
  progress.finish();
  codec::ErrorAccumulator total;
  std::printf("%-28s %7s %12s %12s  %s\n", "motion", "frames", "stored max", "measured max", "status");
  for (int i = 0; i < n; ++i) {
    const codec::ErrorStats stored = reader.stored_error(i);
    std::string status = "ok";
    if (!failure[i].empty()) {
      status = "FAILED: " + failure[i];
    } else if (!o.against.empty() && measured[i].max_cm > tolerance) {
      status = "OVER TOLERANCE";
    }
    if (status != "ok") ++problems;
    if (o.against.empty())
      std::printf("%-28s %7d %12.4f %12s  %s\n", reader.names()[i].c_str(), reader.frames(i), stored.max_cm, "-", status.c_str());
    else
      std::printf("%-28s %7d %12.4f %12.4f  %s\n", reader.names()[i].c_str(), reader.frames(i), stored.max_cm,
                  measured[i].max_cm, status.c_str());
  }
  std::printf("verify: %d motions, %d problem(s); checksums and structure %s; tolerance %.3g cm\n", n, problems,
              "ok", tolerance);
  keep_until_exit(std::move(owned));
  return problems == 0 ? exit_code::kOk : exit_code::kCorrupt;
}

}  // namespace

Action add_verify(CLI::App& app) {
  auto o = std::make_shared<VerifyOptions>();
  app.add_option("archive", o->archive, "A mocapz archive")->required()->check(CLI::ExistingFile);
  app.add_option("--against", o->against, "Folder of the original motions: measure each decoded motion against it");
  app.add_option("--fps", o->fps, "Frame rate of the original AMC files (default: each motion's, as compressed)");
  app.add_option("--bvh-cm-per-unit", o->bvh_cm_per_unit,
                 "Centimetres per BVH unit of the originals (default: each motion's, as compressed)");
  add_threads_option(app, o->threads);
  add_max_memory_option(app, o->max_memory);
  app.add_flag("-q,--quiet", o->quiet, "No progress line");
  return [o] { return run_verify(*o); };
}

}  // namespace mocapz::cli
