// Writing a sweep's results (pipeline/include/pipeline/sweep.hpp): CSV and JSON of every point and baseline,
// and the rate–distortion plot.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>

#include "pipeline/sweep.hpp"
#include "svg_plot.hpp"

namespace fs = std::filesystem;

namespace mocapz::pipeline {
namespace {

// Every swept key of every series, in order of first appearance.
std::vector<std::string> all_keys(const SweepPlan& plan) {
  std::vector<std::string> keys;
  for (const SweepSeries& s : plan.series)
    for (const std::string& k : s.keys)
      if (std::find(keys.begin(), keys.end(), k) == keys.end()) keys.push_back(k);
  return keys;
}

std::string value_of(const SweepPlan& plan, const SweepResult& r, const std::string& key) {
  const SweepSeries& s = plan.series[r.series];
  for (std::size_t k = 0; k < s.keys.size(); ++k)
    if (s.keys[k] == key) return r.values[k];
  return "";
}

void write_csv(const fs::path& file, const SweepPlan& plan, const SweepRun& run) {
  std::ofstream csv(file);
  const std::vector<std::string> keys = all_keys(plan);
  csv << "series";
  for (const std::string& k : keys) csv << ',' << k;
  csv << ",archive_bytes,codebook_bytes,stream_bytes,ratio_vs_text,bytes_per_second_of_motion,rms_cm,p99_cm,max_cm,"
         "fixups,compress_s,decode_frames_per_s,peak_mb,clips_reused\n";
  for (const SweepResult& r : run.results) {
    csv << '"' << plan.series[r.series].name << '"';
    for (const std::string& k : keys) csv << ',' << value_of(plan, r, k);
    csv << ',' << r.archive_bytes << ',' << r.codebook_bytes << ',' << r.stream_bytes << ',' << r.ratio << ','
        << r.bytes_per_second << ',' << r.rms_cm << ',' << r.p99_cm << ',' << r.max_cm << ',' << r.fixups << ','
        << r.compress_s << ',' << r.decode_frames_per_s << ',' << r.peak_mb << ',' << (r.clips_reused ? 1 : 0) << '\n';
  }
  for (const ReferenceSeries& ref : plan.references)  // measured elsewhere: rate and max error only
    for (std::size_t i = 0; i < ref.max_cm.size(); ++i) {
      csv << '"' << ref.name << " (measured elsewhere)\"";
      for (std::size_t k = 0; k < keys.size(); ++k) csv << ',';
      csv << ",,,,," << ref.bytes_per_second[i] << ",,," << ref.max_cm[i] << ",,,,,\n";
    }
  for (const LosslessResult& b : run.lossless) {
    if (!b.error.empty() || b.bytes == 0) continue;
    csv << '"' << b.method << '"';
    for (std::size_t k = 0; k < keys.size(); ++k) csv << ',';
    csv << ',' << b.bytes << ",,," << static_cast<double>(run.input_bytes) / b.bytes << ','
        << b.bytes / run.seconds_of_motion << ",0,0,0,," << b.seconds << ",,,\n";
  }
}

void write_json(const fs::path& file, const SweepPlan& plan, const SweepRun& run) {
  nlohmann::json points = nlohmann::json::array();
  for (const SweepResult& r : run.results) {
    const SweepSeries& s = plan.series[r.series];
    nlohmann::json settings = nlohmann::json::object();
    for (std::size_t k = 0; k < s.keys.size(); ++k) settings[s.keys[k]] = nlohmann::json::parse(r.values[k]);
    points.push_back({{"series", s.name},          {"settings", settings},        {"archive_bytes", r.archive_bytes},
                      {"codebook_bytes", r.codebook_bytes}, {"stream_bytes", r.stream_bytes}, {"ratio_vs_text", r.ratio},
                      {"bytes_per_second_of_motion", r.bytes_per_second}, {"rms_cm", r.rms_cm}, {"p99_cm", r.p99_cm},
                      {"max_cm", r.max_cm},        {"fixups", r.fixups},          {"compress_s", r.compress_s},
                      {"decode_frames_per_s", r.decode_frames_per_s}, {"peak_mb", r.peak_mb},
                      {"clips_reused", r.clips_reused}});
  }
  nlohmann::json lossless = nlohmann::json::array();
  for (const LosslessResult& b : run.lossless) {
    nlohmann::json entry = {{"method", b.method}, {"bytes", b.bytes}, {"seconds", b.seconds}};
    if (!b.error.empty()) entry["error"] = b.error;
    else entry["ratio_vs_text"] = static_cast<double>(run.input_bytes) / static_cast<double>(b.bytes);
    lossless.push_back(entry);
  }
  nlohmann::json references = nlohmann::json::array();
  for (const ReferenceSeries& ref : plan.references) {
    nlohmann::json points = nlohmann::json::array();
    for (std::size_t i = 0; i < ref.max_cm.size(); ++i)
      points.push_back({{"max_cm", ref.max_cm[i]}, {"bytes_per_second_of_motion", ref.bytes_per_second[i]}});
    references.push_back({{"name", ref.name}, {"measured", ref.measured}, {"file", ref.file}, {"points", points}});
  }
  std::ofstream(file) << nlohmann::json{{"description", plan.description}, {"inputs", plan.inputs},
                                        {"motions", run.motions},         {"input_bytes", run.input_bytes},
                                        {"seconds_of_motion", run.seconds_of_motion},
                                        {"reused", {{"parse_s_once", run.parse_s}, {"clip_builds", run.clip_builds}}},
                                        {"points", points},               {"lossless", lossless},
                                        {"references", references}}
                             .dump(1)
                      << "\n";
}

// One curve per series and setting family (the series' keys but its curve key), max error
// solid and RMS dashed in one colour; the lossless baselines as horizontal lines.
void write_plot(const fs::path& file, const SweepPlan& plan, const SweepRun& run) {
  std::map<std::pair<int, std::string>, std::pair<PlotSeries, PlotSeries>> curves;
  std::vector<std::pair<int, std::string>> order;
  for (const SweepResult& r : run.results) {
    const SweepSeries& s = plan.series[r.series];
    std::string family;
    for (std::size_t k = 0; k < s.keys.size(); ++k)
      if (s.keys[k] != s.curve) family += (family.empty() ? "" : ", ") + s.keys[k] + "=" + r.values[k];
    const std::pair<int, std::string> id{r.series, family};
    if (!curves.count(id)) order.push_back(id);
    auto& [max_curve, rms_curve] = curves[id];
    const std::string label = s.name + (family.empty() ? "" : " (" + family + ")");
    max_curve.label = label + ", max";
    rms_curve.label = label + ", RMS";
    rms_curve.dashed = true;
    max_curve.x.push_back(r.max_cm);
    rms_curve.x.push_back(r.rms_cm);
    max_curve.y.push_back(r.bytes_per_second / 1000.0);
    rms_curve.y.push_back(r.bytes_per_second / 1000.0);
  }
  std::vector<PlotSeries> series;
  for (std::size_t c = 0; c < order.size(); ++c) {
    auto& [max_curve, rms_curve] = curves[order[c]];
    max_curve.colour = rms_curve.colour = static_cast<int>(c);
    series.push_back(max_curve);
    series.push_back(rms_curve);
  }
  for (std::size_t i = 0; i < plan.references.size(); ++i) {  // max error only: what a reference gives
    const ReferenceSeries& ref = plan.references[i];
    PlotSeries curve;
    curve.label = ref.name + " (measured elsewhere), max";
    curve.x = ref.max_cm;
    for (const double b : ref.bytes_per_second) curve.y.push_back(b / 1000.0);
    curve.colour = static_cast<int>(order.size() + i);
    series.push_back(curve);
  }
  std::vector<PlotLine> lines;
  for (const LosslessResult& b : run.lossless)
    if (b.error.empty() && b.bytes > 0) {
      const double kb_per_s = static_cast<double>(b.bytes) / run.seconds_of_motion / 1000.0;
      char label[128];
      std::snprintf(label, sizeof label, "%s (lossless): %.1f KB/s", b.method.c_str(), kb_per_s);
      lines.push_back({label, kb_per_s});
    }
  PlotAxes axes;
  axes.title = "rate–distortion: " + std::to_string(run.motions) + " motions";
  axes.x_label = "joint error, cm (max solid, RMS dashed, over every joint of every frame)";
  axes.y_label = "KB per second of motion";
  axes.log_x = axes.log_y = true;
  std::ofstream(file) << svg_plot(axes, series, lines);
}

}  // namespace

void write_sweep_results(const std::string& folder, const SweepPlan& plan, const SweepRun& run) {
  fs::create_directories(folder);
  write_csv(fs::path(folder) / "results.csv", plan, run);
  write_json(fs::path(folder) / "results.json", plan, run);
  write_plot(fs::path(folder) / "rd.svg", plan, run);
}

}  // namespace mocapz::pipeline
