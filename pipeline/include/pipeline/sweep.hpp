// Config-driven parameter sweeps (`mocapz sweep`): series of settings grids on one input set,
// plus lossless baselines on the same files. The inputs are read and parsed once for every
// point; clip vectors (markers, anchors, Bezier fits) are built once per distinct clip
// setting (codec::clip_settings_key) and reused by every point that shares it. Each point
// runs the database-wide stages, writes a real archive and measures it. Results: CSV, JSON,
// and a rate–distortion plot (SVG) of bytes per second of motion against max and RMS error.
#pragma once
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "pipeline/job_config.hpp"

namespace mocapz::pipeline {

// One family of settings: a grid over some keys on top of the plan's base.
struct SweepSeries {
  std::string name;
  JobConfig base;                                // the plan's base, then the series' own
  std::vector<std::string> keys;                 // the swept settings, in grid order
  std::vector<std::vector<std::string>> points;  // per point, one value per key (as text)
  std::string curve;  // the key along each plotted curve (points equal in the others)
};

// Most points a sweep config may ask for, over all its series (each is a compression).
inline constexpr std::size_t kMaxSweepPoints = 1000;

// Points measured elsewhere (another codec on the same inputs: configs/reference-*.json), drawn
// beside the sweep's own and copied into its results, never measured by it. The file:
//   {"name", "measured": "who, how, on what", "points": [{"max_cm", "bytes_per_second_of_motion"}]}
struct ReferenceSeries {
  std::string file, name, measured;
  std::vector<double> max_cm, bytes_per_second;
};

struct SweepPlan {
  std::string description;
  std::vector<std::string> inputs;
  LoadSettings load;                  // input settings: one for every series
  std::vector<SweepSeries> series;
  std::vector<std::string> lossless;  // "gzip -9", "xz -9", "zstd -19", "bzip2 -9", "float32"
  std::vector<ReferenceSeries> references;
};

// Reads a sweep config:
//   {"description", "inputs": [...], "base": {settings}, "grid": {key: [values]},
//    "series": [{"name", "base": {settings}, "grid": {...}, "curve": key}], "lossless": [...],
//    "references": ["configs/reference-acl-cmu.json", ...]}
// "grid" at the top is the series "mocapz"; "series" adds more (at least one of the two).
// Paths (inputs, references) are relative to where mocapz runs.
// Every key is checked as in a config file. Throws ConfigError naming the file and key.
void load_sweep_plan(const std::string& path, SweepPlan& plan);

struct SweepResult {
  int series = 0;                   // index into SweepPlan::series
  std::vector<std::string> values;  // of its series' keys
  std::uint64_t archive_bytes = 0, codebook_bytes = 0, stream_bytes = 0;
  double ratio = 0, bytes_per_second = 0, rms_cm = 0, p99_cm = 0, max_cm = 0;
  double compress_s = 0, decode_frames_per_s = 0, peak_mb = 0;
  long long fixups = 0, frames_over_tolerance = 0;
  bool clips_reused = false;        // its clip vectors came from an earlier point
};

struct LosslessResult {
  std::string method;
  std::uint64_t bytes = 0;
  double seconds = 0;
  std::string error;  // why it could not be measured ("" if it was)
};

struct SweepRun {
  std::vector<SweepResult> results;  // series by series, point by point (the plan's order)
  std::vector<LosslessResult> lossless;
  double parse_s = 0;  // done once, reused by every point
  int motions = 0, clip_builds = 0;
  std::uint64_t input_bytes = 0;
  double seconds_of_motion = 0;
};

SweepRun run_sweep(const SweepPlan& plan, const std::string& scratch_archive,
                   const std::function<void(std::size_t done, std::size_t total)>& progress);

// results.csv, results.json and rd.svg in `folder` (created if needed).
void write_sweep_results(const std::string& folder, const SweepPlan& plan, const SweepRun& run);

}  // namespace mocapz::pipeline
