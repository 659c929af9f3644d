// `mocapz sweep CONFIG -o DIR`: a grid of settings over one input set (pipeline/include/pipeline/sweep.hpp).
#include <unistd.h>

#include <cstdio>
#include <filesystem>

#include "archive/archive.hpp"
#include "pipeline/sweep.hpp"
#include "commands.hpp"
#include "exit_codes.hpp"
#include "progress.hpp"

namespace mocapz::cli {
namespace {

struct SweepOptions {
  std::string config, output;
  int threads = 0;
  bool quiet = false;
};

int run_sweep_command(const SweepOptions& o) {
  pipeline::SweepPlan plan;
  pipeline::load_sweep_plan(o.config, plan);  // a ConfigError leaves through main: exit 2
  std::error_code ec;
  std::filesystem::create_directories(o.output, ec);
  if (ec || ::access(o.output.c_str(), W_OK) != 0) {
    std::fprintf(stderr, "mocapz: error: %s: cannot write results here\n", o.output.c_str());
    return exit_code::kOutput;
  }
  const auto limit = limit_threads(o.threads);
  const std::string scratch = (std::filesystem::path(o.output) / ".sweep-point.mcz.h5").string();
  pipeline::SweepRun run;
  {
    ProgressLine progress(o.quiet);
    run = pipeline::run_sweep(plan, scratch, [&](std::size_t done, std::size_t total) {
      progress.update({"sweep", done, total, 0, 0});
    });
  }
  if (run.motions == 0) {
    std::fprintf(stderr, "mocapz: error: no motion could be read from the sweep's inputs\n");
    return exit_code::kInput;
  }
  pipeline::write_sweep_results(o.output, plan, run);
  const std::size_t points = run.results.size();
  std::printf("reused: the parsed inputs (%d motions, %.1f MB, parsed once in %.2f s) for all %zu points; "
              "clip vectors built %d times for %zu points (reused by %zu)\n",
              run.motions, run.input_bytes / 1e6, run.parse_s, points, run.clip_builds, points,
              points - static_cast<std::size_t>(run.clip_builds));
  std::printf("| series | settings | archive bytes | ratio | KB/s of motion | RMS cm | p99 cm | max cm | fix-ups | compress s | decode frames/s |\n");
  std::printf("|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
  for (const pipeline::SweepResult& r : run.results) {
    const pipeline::SweepSeries& s = plan.series[r.series];
    std::string settings;
    for (std::size_t k = 0; k < s.keys.size(); ++k) settings += (k ? " " : "") + s.keys[k] + "=" + r.values[k];
    std::printf("| %s | %s | %llu | %.1f:1 | %.2f | %.3f | %.3f | %.3f | %lld | %.2f | %.0f |\n", s.name.c_str(),
                settings.c_str(), static_cast<unsigned long long>(r.archive_bytes), r.ratio, r.bytes_per_second / 1000,
                r.rms_cm, r.p99_cm, r.max_cm, r.fixups, r.compress_s, r.decode_frames_per_s);
  }
  for (const pipeline::LosslessResult& b : run.lossless) {
    if (!b.error.empty()) {
      std::fprintf(stderr, "mocapz: warning: baseline '%s' not measured: %s\n", b.method.c_str(), b.error.c_str());
      continue;
    }
    std::printf("| %s | lossless | %llu | %.1f:1 | %.2f | 0 | 0 | 0 | - | %.2f | - |\n", b.method.c_str(),
                static_cast<unsigned long long>(b.bytes), static_cast<double>(run.input_bytes) / b.bytes,
                b.bytes / run.seconds_of_motion / 1000, b.seconds);
  }
  std::printf("wrote %s/results.csv, results.json, rd.svg\n", o.output.c_str());
  return exit_code::kOk;
}

}  // namespace

Action add_sweep(CLI::App& app) {
  auto o = std::make_shared<SweepOptions>();
  app.add_option("config", o->config, "Sweep config (see configs/sweep-default.json)")->required();
  app.add_option("-o,--output", o->output, "Folder for results.csv, results.json and rd.svg")->required();
  add_threads_option(app, o->threads);
  app.add_flag("-q,--quiet", o->quiet, "No progress line");
  return [o] { return run_sweep_command(*o); };
}

}  // namespace mocapz::cli
