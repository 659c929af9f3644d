// Running a sweep (pipeline/include/pipeline/sweep.hpp): parse once, build clip vectors once per distinct clip
// setting, encode and measure every point, then the lossless baselines on the same files.
#include "pipeline/sweep.hpp"

#include <sys/resource.h>
#include <sys/wait.h>
#include <tbb/global_control.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <map>

#include "archive/archive.hpp"
#include "codec/decoder.hpp"
#include "pipeline/database_job.hpp"

namespace mocapz::pipeline {
namespace {
using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

JobConfig point_config(const SweepSeries& s, const std::vector<std::string>& values) {
  JobConfig c = s.base;
  for (std::size_t k = 0; k < s.keys.size(); ++k) apply_setting(s.keys[k] + "=" + values[k], c);
  return c;
}

SweepResult measure_point(const ParsedInputs& inputs, const JobOptions& options, const codec::PreparedClips& clips,
                          const std::string& scratch_archive) {
  SweepResult r;
  const auto t = Clock::now();
  const JobResult job = encode_inputs(inputs, options, &clips);
  archive::write_archive(scratch_archive, job.contents);
  r.compress_s = since(t);
  {
    archive::ArchiveReader reader(scratch_archive);
    const archive::PartSizes sizes = reader.part_sizes();
    r.archive_bytes = sizes.file;
    r.codebook_bytes = sizes.codebooks;
    r.stream_bytes = sizes.motion_streams;
  }
  r.ratio = static_cast<double>(inputs.input_bytes) / static_cast<double>(r.archive_bytes);
  r.bytes_per_second = static_cast<double>(r.archive_bytes) / inputs.seconds_of_motion;
  r.rms_cm = job.error.rms_cm;
  r.p99_cm = job.error.p99_cm;
  r.max_cm = job.error.max_cm;
  for (const codec::EncodedMotion& m : job.contents.database.motions) r.fixups += static_cast<long long>(m.fixup_count());
  {  // decode speed on one core, over the first few thousand frames
    tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    const codec::EncodedDatabase& db = job.contents.database;
    long long frames = 0;
    const auto d = Clock::now();
    for (const codec::EncodedMotion& m : db.motions) {
      codec::decode_motion(db.settings, db.codebooks[m.codebook], m);
      frames += m.frame_count;
      if (frames >= 3000) break;
    }
    r.decode_frames_per_s = frames / since(d);
  }
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  r.peak_mb = usage.ru_maxrss / 1024.0;
  return r;
}

// The motion files' text, concatenated in name order (what a general-purpose tool gets).
std::string write_input_text(const ParsedInputs& inputs, const std::string& path) {
  std::ofstream out(path, std::ios::binary);
  for (const archive::MotionRecord& r : inputs.records) {
    std::ifstream in(r.source_path, std::ios::binary);
    if (!in) return r.source_path + ": cannot be read again";
    out << in.rdbuf();
  }
  return out.good() ? "" : path + ": cannot be written";
}

// Runs "tool flags -c < text" and counts the bytes it writes.
LosslessResult run_tool(const std::string& method, const std::string& text_path) {
  LosslessResult r{method, 0, 0, ""};
  const auto t = Clock::now();
  const std::string command = method + " -c < '" + text_path + "' 2>/dev/null";
  FILE* pipe = ::popen(command.c_str(), "r");
  if (!pipe) return r.error = "cannot start", r;
  char buffer[1 << 16];
  for (std::size_t n; (n = std::fread(buffer, 1, sizeof buffer, pipe)) > 0;) r.bytes += n;
  const int status = ::pclose(pipe);
  r.seconds = since(t);
  if (status != 0) r.error = "exited with status " + std::to_string(WIFEXITED(status) ? WEXITSTATUS(status) : status) +
                             " (is it installed?)";
  return r;
}

}  // namespace

SweepRun run_sweep(const SweepPlan& plan, const std::string& scratch_archive,
                   const std::function<void(std::size_t, std::size_t)>& progress) {
  SweepRun run;
  JobOptions options;
  options.inputs = plan.inputs;
  options.load = plan.load;
  auto t = Clock::now();
  const ParsedInputs inputs = read_inputs(options);  // once, for every point
  run.parse_s = since(t);
  run.motions = static_cast<int>(inputs.motions.size());
  run.input_bytes = inputs.input_bytes;
  run.seconds_of_motion = inputs.seconds_of_motion;

  // Every point, grouped by clip settings (first appearance order): one set of clip vectors
  // is alive at a time, built once per group.
  struct Point {
    int series;
    std::size_t index;
    JobConfig config;
  };
  std::vector<Point> points;
  std::vector<std::size_t> first_result(plan.series.size() + 1, 0);
  for (std::size_t s = 0; s < plan.series.size(); ++s) {
    for (std::size_t i = 0; i < plan.series[s].points.size(); ++i)
      points.push_back({static_cast<int>(s), i, point_config(plan.series[s], plan.series[s].points[i])});
    first_result[s + 1] = points.size();
  }
  std::vector<std::string> group_keys;
  std::map<std::string, std::vector<std::size_t>> groups;
  for (std::size_t p = 0; p < points.size(); ++p) {
    const std::string key = codec::clip_settings_key(points[p].config.codec);
    if (!groups.count(key)) group_keys.push_back(key);
    groups[key].push_back(p);
  }
  run.results.resize(points.size());
  std::size_t done = 0;
  for (const std::string& key : group_keys) {
    const std::vector<std::size_t>& members = groups[key];
    const codec::PreparedClips clips = codec::prepare_clips(inputs.motions, points[members.front()].config.codec);
    ++run.clip_builds;
    for (std::size_t n = 0; n < members.size(); ++n) {
      if (progress) progress(done++, points.size());
      const Point& p = points[members[n]];
      options.codec = p.config.codec;
      SweepResult r = measure_point(inputs, options, clips, scratch_archive);
      r.series = p.series;
      r.values = plan.series[p.series].points[p.index];
      r.clips_reused = n > 0;
      run.results[first_result[p.series] + p.index] = std::move(r);
    }
  }
  if (progress) progress(points.size(), points.size());
  std::remove(scratch_archive.c_str());

  // Lossless baselines on the same motion files.
  if (!plan.lossless.empty() && run.motions > 0) {
    const std::string text_path = scratch_archive + ".text";
    const std::string error = write_input_text(inputs, text_path);
    for (const std::string& method : plan.lossless) {
      if (method == "float32") {
        LosslessResult r{method, 0, 0, ""};
        for (const codec::NamedMotion& m : inputs.motions)
          r.bytes += 4ull * static_cast<std::uint64_t>(m.motion.frame_count) * m.motion.channel_count();
        run.lossless.push_back(r);
      } else if (!error.empty()) {
        run.lossless.push_back({method, 0, 0, error});
      } else {
        run.lossless.push_back(run_tool(method, text_path));
      }
    }
    std::remove(text_path.c_str());
  }
  return run;
}

}  // namespace mocapz::pipeline
