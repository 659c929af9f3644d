// Config-driven parameter sweeps (`mocapz sweep`): a grid over settings on one input set.
// The inputs are read and parsed once and reused by every point; each point runs the
// database-wide stages, writes a real archive and measures it. Results: CSV, JSON, and a
// rate–distortion plot (SVG) of bytes per second of motion against max and RMS error.
#pragma once
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "pipeline/job_config.hpp"

namespace mocapz::pipeline {

struct SweepPlan {
  std::string description;
  std::vector<std::string> inputs;
  JobConfig base;                                 // settings every point starts from
  std::vector<std::string> keys;                  // the swept settings, in grid order
  std::vector<std::vector<std::string>> points;   // per point, one value per key (as text)
};

// Reads a sweep config: {"description", "inputs": [...], "base": {settings}, "grid": {key:
// [values]}}; every key checked as in a config file. Returns an error naming file and key.
std::string load_sweep_plan(const std::string& path, SweepPlan& plan);

struct SweepResult {
  std::vector<std::string> values;  // of SweepPlan::keys
  std::uint64_t archive_bytes = 0, codebook_bytes = 0, stream_bytes = 0;
  double ratio = 0, bytes_per_second = 0, rms_cm = 0, p99_cm = 0, max_cm = 0;
  double compress_s = 0, decode_frames_per_s = 0, peak_mb = 0;
  long long fixups = 0, frames_over_tolerance = 0;
  int motions = 0;
};

struct SweepRun {
  std::vector<SweepResult> results;
  double parse_s = 0;  // done once, reused by every point
  int motions = 0;
  std::uint64_t input_bytes = 0;
};

SweepRun run_sweep(const SweepPlan& plan, const std::string& scratch_archive,
                   const std::function<void(std::size_t done, std::size_t total)>& progress);

// results.csv, results.json and rd.svg in `folder` (created if needed).
void write_sweep_results(const std::string& folder, const SweepPlan& plan, const SweepRun& run);

}  // namespace mocapz::pipeline
