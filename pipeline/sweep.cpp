#include "pipeline/sweep.hpp"

#include <sys/resource.h>
#include <tbb/global_control.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>

#include "archive/archive.hpp"
#include "codec/decoder.hpp"
#include "pipeline/database_job.hpp"
#include "pipeline/svg_plot.hpp"

namespace fs = std::filesystem;

namespace mocapz::pipeline {
namespace {
using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

std::string value_text(const nlohmann::json& v) { return v.is_string() ? v.get<std::string>() : v.dump(); }
}  // namespace

std::string load_sweep_plan(const std::string& path, SweepPlan& plan) {
  std::ifstream in(path);
  if (!in) return path + ": cannot open sweep config";
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in);
  } catch (const nlohmann::json::parse_error& e) {
    return path + ": not valid JSON: " + e.what();
  }
  if (!j.is_object()) return path + ": expected a JSON object";
  for (const auto& [key, value] : j.items()) {
    if (key == "description") {
      plan.description = value_text(value);
    } else if (key == "inputs") {
      if (!value.is_array() || value.empty()) return path + ": 'inputs': expected a non-empty list of files or folders";
      for (const auto& v : value) {
        if (!v.is_string()) return path + ": 'inputs': expected strings";
        plan.inputs.push_back(v.get<std::string>());
      }
    } else if (key == "base") {
      if (!value.is_object()) return path + ": 'base': expected an object of settings";
      for (const auto& [k, v] : value.items()) {
        if (k.rfind("_", 0) == 0) continue;
        if (const std::string e = apply_setting(k + "=" + value_text(v), plan.base); !e.empty()) return path + ": base: " + e;
      }
    } else if (key == "grid") {
      if (!value.is_object() || value.empty()) return path + ": 'grid': expected an object of setting: [values]";
      std::vector<std::vector<std::string>> axes;
      for (const auto& [k, v] : value.items()) {
        if (!v.is_array() || v.empty()) return path + ": grid '" + k + "': expected a non-empty list of values";
        plan.keys.push_back(k);
        axes.emplace_back();
        for (const auto& x : v) {
          JobConfig probe = plan.base;
          if (const std::string e = apply_setting(k + "=" + value_text(x), probe); !e.empty()) return path + ": grid: " + e;
          axes.back().push_back(value_text(x));
        }
      }
      // The cartesian product, last key fastest.
      plan.points = {{}};
      for (const auto& axis : axes) {
        std::vector<std::vector<std::string>> next;
        for (const auto& p : plan.points)
          for (const std::string& v : axis) {
            next.push_back(p);
            next.back().push_back(v);
          }
        plan.points = std::move(next);
      }
    } else if (key.rfind("_", 0) != 0) {
      return path + ": unknown key '" + key + "' (expected description, inputs, base, grid)";
    }
  }
  if (plan.inputs.empty()) return path + ": missing 'inputs'";
  if (plan.points.empty()) return path + ": missing 'grid'";
  for (const auto& p : plan.points) {
    JobConfig c = plan.base;
    for (std::size_t k = 0; k < plan.keys.size(); ++k) apply_setting(plan.keys[k] + "=" + p[k], c);
    if (const std::string e = validate(c); !e.empty()) return path + ": a grid point is invalid: " + e;
  }
  return {};
}

SweepRun run_sweep(const SweepPlan& plan, const std::string& scratch_archive,
                   const std::function<void(std::size_t, std::size_t)>& progress) {
  SweepRun run;
  JobOptions options;
  options.inputs = plan.inputs;
  options.load = plan.base.load;
  auto t = Clock::now();
  const ParsedInputs inputs = read_inputs(options);  // once, for every point
  run.parse_s = since(t);
  run.motions = static_cast<int>(inputs.motions.size());
  run.input_bytes = inputs.input_bytes;
  for (std::size_t i = 0; i < plan.points.size(); ++i) {
    if (progress) progress(i, plan.points.size());
    JobConfig config = plan.base;
    for (std::size_t k = 0; k < plan.keys.size(); ++k) apply_setting(plan.keys[k] + "=" + plan.points[i][k], config);
    options.codec = config.codec;
    t = Clock::now();
    const JobResult job = encode_inputs(inputs, options);
    archive::write_archive(scratch_archive, job.contents);
    SweepResult r;
    r.compress_s = since(t);
    r.values = plan.points[i];
    r.motions = run.motions;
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
    for (const codec::EncodedMotion& m : job.contents.database.motions) r.fixups += static_cast<long long>(m.fixups.size());
    // Decode speed on one core, over the first few thousand frames.
    {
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
    run.results.push_back(r);
  }
  if (progress) progress(plan.points.size(), plan.points.size());
  std::remove(scratch_archive.c_str());
  return run;
}

void write_sweep_results(const std::string& folder, const SweepPlan& plan, const SweepRun& run) {
  fs::create_directories(folder);
  std::ofstream csv(fs::path(folder) / "results.csv");
  for (const std::string& k : plan.keys) csv << k << ',';
  csv << "archive_bytes,codebook_bytes,stream_bytes,ratio_vs_text,bytes_per_second_of_motion,rms_cm,p99_cm,max_cm,"
         "fixups,compress_s,decode_frames_per_s,peak_mb\n";
  nlohmann::json points = nlohmann::json::array();
  for (const SweepResult& r : run.results) {
    nlohmann::json settings = nlohmann::json::object();
    for (std::size_t k = 0; k < plan.keys.size(); ++k) {
      csv << r.values[k] << ',';
      settings[plan.keys[k]] = nlohmann::json::parse(r.values[k]);
    }
    csv << r.archive_bytes << ',' << r.codebook_bytes << ',' << r.stream_bytes << ',' << r.ratio << ','
        << r.bytes_per_second << ',' << r.rms_cm << ',' << r.p99_cm << ',' << r.max_cm << ',' << r.fixups << ','
        << r.compress_s << ',' << r.decode_frames_per_s << ',' << r.peak_mb << '\n';
    points.push_back({{"settings", settings},        {"archive_bytes", r.archive_bytes}, {"codebook_bytes", r.codebook_bytes},
                      {"stream_bytes", r.stream_bytes}, {"ratio_vs_text", r.ratio},       {"bytes_per_second_of_motion", r.bytes_per_second},
                      {"rms_cm", r.rms_cm},            {"p99_cm", r.p99_cm},             {"max_cm", r.max_cm},
                      {"fixups", r.fixups},            {"compress_s", r.compress_s},     {"decode_frames_per_s", r.decode_frames_per_s},
                      {"peak_mb", r.peak_mb}});
  }
  std::ofstream(fs::path(folder) / "results.json")
      << nlohmann::json{{"description", plan.description}, {"inputs", plan.inputs}, {"motions", run.motions},
                        {"input_bytes", run.input_bytes}, {"parse_s_once", run.parse_s}, {"points", points}}
             .dump(1)
      << "\n";
  // One curve per setting family (every swept key but the tolerance), against max and RMS error.
  std::map<std::string, std::pair<PlotSeries, PlotSeries>> families;
  for (const SweepResult& r : run.results) {
    std::string family;
    for (std::size_t k = 0; k < plan.keys.size(); ++k)
      if (plan.keys[k] != "tolerance_cm") family += (family.empty() ? "" : ", ") + plan.keys[k] + "=" + r.values[k];
    if (family.empty()) family = "mocapz";
    auto& [max_series, rms_series] = families[family];
    max_series.label = family + " (max)";
    rms_series.label = family + " (RMS)";
    max_series.x.push_back(r.max_cm);
    max_series.y.push_back(r.bytes_per_second / 1000.0);
    rms_series.x.push_back(r.rms_cm);
    rms_series.y.push_back(r.bytes_per_second / 1000.0);
  }
  std::vector<PlotSeries> series;
  for (auto& [name, pair] : families) {
    series.push_back(pair.first);
    series.push_back(pair.second);
  }
  std::ofstream(fs::path(folder) / "rd.svg")
      << svg_plot("mocapz rate–distortion", "joint error, cm (max and RMS over every joint of every frame)",
                  "KB per second of motion", series);
}

}  // namespace mocapz::pipeline
