// `mocapz compress <folder|files>... -o db.mcz.h5`: the database job, then a summary.
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>

#include "archive/archive.hpp"
#include "codec/share.hpp"
#include "pipeline/database_job.hpp"
#include "pipeline/job_config.hpp"
#ifdef MOCAPZ_MPI
#include "pipeline/mpi_job.hpp"
#endif
#include "commands.hpp"
#include "exit_codes.hpp"
#include "interrupt.hpp"
#include "progress.hpp"

namespace fs = std::filesystem;

namespace mocapz::cli {
namespace {

struct CompressOptions {
  std::vector<std::string> inputs, sets;
  std::string output, config, asf;
  int threads = 0;
  bool strict = false, quiet = false;
};

double peak_rss_mb() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_maxrss / 1024.0;
}

// Settings and the output folder, before any work: 0, or the exit code.
int check_before_work(const CompressOptions& o, pipeline::JobConfig& config, bool writes) {
  if (!o.config.empty()) pipeline::apply_config_file(o.config, config);  // a ConfigError leaves through main: exit 2
  for (const std::string& s : o.sets) pipeline::apply_setting(s, config);
  if (const std::string e = pipeline::validate(config); !e.empty()) {
    std::fprintf(stderr, "mocapz: error: %s\n", e.c_str());
    return exit_code::kUsage;
  }
  // Fail before the work, not after it, when the output cannot be written.
  const fs::path out_dir = fs::path(o.output).parent_path().empty() ? fs::path(".") : fs::path(o.output).parent_path();
  if (writes && (!fs::is_directory(out_dir) || ::access(out_dir.c_str(), W_OK) != 0)) {
    std::fprintf(stderr, "mocapz: error: %s: cannot write here (folder %s missing or read-only)\n", o.output.c_str(),
                 out_dir.c_str());
    return exit_code::kOutput;
  }
  return 0;
}

pipeline::JobResult run_job(const CompressOptions& o, const pipeline::JobConfig& config, pipeline::JobOptions& job) {
  job.inputs = o.inputs;
  job.asf_override = o.asf;
  job.load = config.load;
  job.codec = config.codec;
  job.memory_mb = config.memory_mb;
  ProgressLine progress(o.quiet || (job.share && !job.share->writes()));  // ended before the summary
  job.progress = [&](const pipeline::JobProgress& p) { progress.update(p); };
  return pipeline::run_database_job(job);
}

// The archive and the summary; the exit code. `leave_now(code)` ends the process (it must not
// return) when the library state is past saving (a failed HDF5 write).
int write_and_report(const CompressOptions& o, const pipeline::JobConfig& config, const pipeline::JobResult& result,
                     std::chrono::steady_clock::time_point start, const std::function<void(int)>& leave_now) {
  for (const std::string& note : result.notes) std::fprintf(stderr, "mocapz: %s\n", note.c_str());
  for (const pipeline::InputFailure& f : result.failures) std::fprintf(stderr, "mocapz: failed: %s\n", f.message.c_str());
  const std::size_t motions = result.contents.database.motions.size();
  if (motions == 0) {
    std::fprintf(stderr, "mocapz: error: no motion could be read; no archive written\n");
    return exit_code::kInput;
  }
  for (const std::string& name : result.over_tolerance)
    std::fprintf(stderr, "mocapz: error: %s: a joint is over the %.6g cm tolerance after every fix-up\n", name.c_str(),
                 config.codec.tolerance_cm);
  if (o.strict && !result.failures.empty()) {
    std::fprintf(stderr, "mocapz: error: %zu input(s) failed and --strict was given; no archive written\n",
                 result.failures.size());
    return exit_code::kInput;
  }
  if (o.strict && !result.over_tolerance.empty()) {
    std::fprintf(stderr, "mocapz: error: %zu motion(s) over the tolerance and --strict was given; no archive written\n",
                 result.over_tolerance.size());
    return exit_code::kTolerance;
  }
  const auto write_start = std::chrono::steady_clock::now();
  try {
    set_interrupt_cleanup(archive::temporary_path_for(o.output));
    archive::write_archive(o.output, result.contents);
    set_interrupt_cleanup("");
  } catch (const std::exception& e) {
    set_interrupt_cleanup("");
    std::fprintf(stderr, "mocapz: error: cannot write %s: %s\n", o.output.c_str(), e.what());
    // After a failed write HDF5 keeps a half-closed dataset that its exit handler crashes on
    // (seen with HDF5 1.10.8 and a full disk): the temporary file is already removed, so
    // leave without running library exit handlers.
    std::fflush(nullptr);
    leave_now(exit_code::kOutput);
    return exit_code::kOutput;  // (not reached)
  }
  const double write_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - write_start).count();
  const double total_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const double archive_bytes = static_cast<double>(fs::file_size(o.output));
  const pipeline::StageTimes& t = result.times;
  std::printf("| motions | failed | hours | input MB | archive bytes | ratio | KB per s of motion | RMS cm | p99 cm | max cm | time s | peak MB |\n");
  std::printf("|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
  std::printf("| %zu | %zu | %.3f | %.2f | %.0f | %.1f:1 | %.2f | %.3f | %.3f | %.3f | %.2f | %.0f |\n", motions,
              result.failures.size(), result.seconds_of_motion / 3600.0, result.input_bytes / 1e6, archive_bytes,
              result.input_bytes / archive_bytes, archive_bytes / 1e3 / result.seconds_of_motion, result.error.rms_cm,
              result.error.p99_cm, result.error.max_cm, total_s, peak_rss_mb());
  std::printf("stages (s): discover %.2f, parse %.2f, clips %.2f, k-means %.2f, pca %.2f, ", t.discover, t.parse, t.clips,
              t.kmeans, t.pca);
  if (t.component_choice > 0) std::printf("components by bytes %.2f, ", t.component_choice);
  std::printf("encode+fix-ups+errors %.2f, write %.2f\n", t.encode, write_s);
  std::printf("wrote %s\n", o.output.c_str());
  if (config.memory_mb > 0 && peak_rss_mb() > static_cast<double>(config.memory_mb))
    std::fprintf(stderr, "mocapz: warning: peak memory %.0f MB was over memory_mb = %zu (docs/PIPELINE.md, \"A memory "
                 "bound\": what still grows with the database)\n", peak_rss_mb(), config.memory_mb);
  if (!result.over_tolerance.empty()) {
    std::fprintf(stderr, "mocapz: error: %zu motion(s) over the tolerance (named above); the archive holds them as they are\n",
                 result.over_tolerance.size());
    return exit_code::kTolerance;
  }
  return result.failures.empty() ? exit_code::kOk : exit_code::kPartial;
}

#ifndef MOCAPZ_MPI
// Processes an MPI launcher started beside this one (1 when none did): Open MPI's and MPICH's.
int launched_processes() {
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE"})
    if (const char* n = std::getenv(name)) return std::max(1, std::atoi(n));
  return 1;
}
#endif

int run_compress(const CompressOptions& o) {
#ifndef MOCAPZ_MPI
  // Each process would run the whole job and write the same file: refused, not repeated.
  if (const int n = launched_processes(); n > 1) {
    std::fprintf(stderr, "mocapz: error: started as one of %d MPI processes, but this mocapz was built without MPI: "
                 "build it with -DMOCAPZ_MPI=ON (docs/PIPELINE.md \"Across machines\"), or run it without mpirun\n", n);
    return exit_code::kUsage;
  }
#endif
  pipeline::JobConfig config;
  if (const int code = check_before_work(o, config, true)) return code;
  const auto limit = limit_threads(o.threads);
  install_interrupt_handlers();
  const auto start = std::chrono::steady_clock::now();
  pipeline::JobOptions job;
  const pipeline::JobResult result = run_job(o, config, job);
  return write_and_report(o, config, result, start, [](int code) { std::_Exit(code); });
}

#ifdef MOCAPZ_MPI
// One process of `mpirun -np N mocapz compress …` (pipeline/mpi_job.hpp). Each process checks
// what it can before the work; any failure after that ends every process at once (MPI_Abort),
// so no process waits for one that is gone, and no archive is written. At the end every
// process leaves with the writer's exit code.
int run_compress_mpi(const CompressOptions& o) {
  pipeline::MpiJob mpi;
  int code = 0;
  try {
    pipeline::JobConfig config;
    code = mpi.worst(check_before_work(o, config, mpi.writes()));
    if (code != 0) return code;
    const auto limit = limit_threads(o.threads);
    install_interrupt_handlers();
    const auto start = std::chrono::steady_clock::now();
    pipeline::JobOptions job;
    job.share = &mpi.share();
    const pipeline::JobResult result = run_job(o, config, job);
    if (mpi.writes()) code = write_and_report(o, config, result, start, [&](int c) { mpi.abort(c); });
  } catch (const std::exception&) {
    std::fprintf(stderr, "mocapz: %s failed; the job stops, no archive is written\n", mpi.name().c_str());
    mpi.abort(report_error(std::current_exception()));
  }
  return mpi.writers(code);
}
#endif

}  // namespace

Action add_compress(CLI::App& app) {
  auto o = std::make_shared<CompressOptions>();
  app.add_option("inputs", o->inputs, "Motion files (.amc, .bvh) or folders of them")->required();
  app.add_option("-o,--output", o->output, "Archive to write (e.g. db.mcz.h5)")->required();
  app.add_option("--config", o->config, "JSON settings file (see configs/default.json)");
  app.add_option("--set", o->sets, "Override one setting: key=value (repeatable)");
  add_threads_option(app, o->threads);
  app.add_option("--asf", o->asf, "Skeleton for every AMC (default: <subject>.asf beside it)");
  app.add_flag("--strict", o->strict, "Fail without writing an archive if any input fails");
  app.add_flag("-q,--quiet", o->quiet, "No progress line");
#ifdef MOCAPZ_MPI
  if (pipeline::launched_by_mpi()) return [o] { return run_compress_mpi(*o); };
#endif
  return [o] { return run_compress(*o); };
}

}  // namespace mocapz::cli
