// Reading a sweep config into a SweepPlan (pipeline/include/pipeline/sweep.hpp).
#include <algorithm>
#include <cctype>
#include <fstream>
#include <string>
#include <vector>
#include <nlohmann/json.hpp>

#include "pipeline/sweep.hpp"

namespace mocapz::pipeline {
namespace {

std::string value_text(const nlohmann::json& v) { return v.is_string() ? v.get<std::string>() : v.dump(); }

// apply_setting, its message prefixed with where in the sweep config the setting is.
void apply_setting_at(const std::string& where, const std::string& key_value, JobConfig& config) {
  try {
    apply_setting(key_value, config);
  } catch (const ConfigError& e) {
    throw ConfigError(where + ": " + e.what());
  }
}

// Settings of an object ({"key": value}) on top of `config`; "_..." keys are comments.
void apply_settings(const nlohmann::json& object, const std::string& where, JobConfig& config) {
  if (!object.is_object()) throw ConfigError(where + ": expected an object of settings");
  for (const auto& [k, v] : object.items())
    if (k.rfind("_", 0) != 0) apply_setting_at(where, k + "=" + value_text(v), config);
}

// A grid {key: [values]} → keys and the cartesian product of the values (last key fastest).
void read_grid(const nlohmann::json& grid, const std::string& where, SweepSeries& series) {
  if (!grid.is_object() || grid.empty()) throw ConfigError(where + ": expected an object of setting: [values]");
  std::vector<std::vector<std::string>> axes;
  for (const auto& [k, v] : grid.items()) {
    if (!v.is_array() || v.empty()) throw ConfigError(where + " '" + k + "': expected a non-empty list of values");
    series.keys.push_back(k);
    axes.emplace_back();
    for (const auto& x : v) {
      JobConfig probe = series.base;
      apply_setting_at(where, k + "=" + value_text(x), probe);
      axes.back().push_back(value_text(x));
    }
  }
  std::size_t count = 1;
  for (const auto& axis : axes) {
    count *= axis.size();
    if (count > kMaxSweepPoints)
      throw ConfigError(where + ": more than " + std::to_string(kMaxSweepPoints) + " points (each one is a whole compression)");
  }
  series.points = {{}};
  for (const auto& axis : axes) {
    std::vector<std::vector<std::string>> next;
    for (const auto& p : series.points)
      for (const std::string& v : axis) {
        next.push_back(p);
        next.back().push_back(v);
      }
    series.points = std::move(next);
  }
}

std::string default_curve(const SweepSeries& s) {
  for (const std::string& k : s.keys)
    if (k == "tolerance_cm") return k;
  return s.keys.back();
}

// A general-purpose compressor the sweep may run on the input text: a known tool and
// short flags only (the config is not a shell).
bool valid_lossless(const std::string& method) {
  if (method == "float32") return true;
  std::vector<std::string> words;
  for (std::size_t at = 0; at <= method.size();) {
    const std::size_t space = std::min(method.find(' ', at), method.size());
    words.push_back(method.substr(at, space - at));
    at = space + 1;
  }
  static const std::vector<std::string> tools = {"gzip", "xz", "zstd", "bzip2"};
  if (std::find(tools.begin(), tools.end(), words[0]) == tools.end()) return false;
  for (std::size_t w = 1; w < words.size(); ++w) {
    const std::string& flag = words[w];
    if (flag.size() < 2 || flag[0] != '-') return false;
    for (std::size_t i = 1; i < flag.size(); ++i)
      if (!std::isalnum(static_cast<unsigned char>(flag[i]))) return false;
  }
  return true;
}

nlohmann::json read_json_file(const std::string& path, const std::string& what) {
  std::ifstream in(path);
  if (!in) throw ConfigError(path + ": cannot open " + what);
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {  // parse_error, and out_of_range for 1e309
    throw ConfigError(path + ": not valid JSON: " + e.what());
  }
}

// A reference series file (sweep.hpp ReferenceSeries); `where` names the config that lists it.
ReferenceSeries read_reference(const std::string& path, const std::string& where) {
  const nlohmann::json j = read_json_file(path, "reference series (" + where + ")");
  ReferenceSeries r;
  r.file = path;
  if (!j.is_object() || !j.contains("name") || !j["name"].is_string() || !j.contains("measured") ||
      !j["measured"].is_string() || !j.contains("points") || !j["points"].is_array() || j["points"].empty())
    throw ConfigError(path + ": expected {\"name\": \"...\", \"measured\": \"...\", \"points\": [{\"max_cm\", "
                      "\"bytes_per_second_of_motion\"}, ...]}");
  r.name = j["name"].get<std::string>();
  r.measured = j["measured"].get<std::string>();
  for (const auto& p : j["points"]) {
    const std::string at = path + ": point " + std::to_string(r.max_cm.size() + 1);
    for (const char* k : {"max_cm", "bytes_per_second_of_motion"})
      if (!p.is_object() || !p.contains(k) || !p[k].is_number() || !(p[k].get<double>() > 0))
        throw ConfigError(at + ": '" + k + "' must be a number > 0");
    r.max_cm.push_back(p["max_cm"].get<double>());
    r.bytes_per_second.push_back(p["bytes_per_second_of_motion"].get<double>());
  }
  return r;
}

}  // namespace

void load_sweep_plan(const std::string& path, SweepPlan& plan) {
  const nlohmann::json j = read_json_file(path, "sweep config");
  if (!j.is_object()) throw ConfigError(path + ": expected a JSON object");
  JobConfig base;
  for (const auto& [key, value] : j.items()) {
    if (key == "description") {
      plan.description = value_text(value);
    } else if (key == "inputs") {
      if (!value.is_array() || value.empty()) throw ConfigError(path + ": 'inputs': expected a non-empty list of files or folders");
      for (const auto& v : value) {
        if (!v.is_string()) throw ConfigError(path + ": 'inputs': expected strings");
        plan.inputs.push_back(v.get<std::string>());
      }
    } else if (key == "base") {
      apply_settings(value, path + ": base", base);
    } else if (key == "lossless") {
      if (!value.is_array()) throw ConfigError(path + ": 'lossless': expected a list like [\"xz -9\", \"float32\"]");
      for (const auto& v : value) {
        if (!v.is_string() || !valid_lossless(v.get<std::string>()))
          throw ConfigError(path + ": 'lossless': " + value_text(v) + " is not one of gzip, xz, zstd, bzip2 (with flags like -9) or float32");
        plan.lossless.push_back(v.get<std::string>());
      }
    } else if (key == "references") {
      if (!value.is_array()) throw ConfigError(path + ": 'references': expected a list of files like configs/reference-acl-cmu.json");
      for (const auto& v : value) {
        if (!v.is_string()) throw ConfigError(path + ": 'references': expected strings");
        plan.references.push_back(read_reference(v.get<std::string>(), path));
      }
    } else if (key != "grid" && key != "series" && key.rfind("_", 0) != 0) {
      throw ConfigError(path + ": unknown key '" + key +
                        "' (expected description, inputs, base, grid, series, lossless, references)");
    }
  }
  plan.load = base.load;
  // The series, after "base" whatever the key order in the file.
  if (j.contains("grid")) {
    SweepSeries s;
    s.name = "mocapz";
    s.base = base;
    read_grid(j["grid"], path + ": grid", s);
    s.curve = default_curve(s);
    plan.series.push_back(std::move(s));
  }
  if (j.contains("series")) {
    if (!j["series"].is_array()) throw ConfigError(path + ": 'series': expected a list of {name, base, grid, curve}");
    for (const auto& item : j["series"]) {
      const std::string where = path + ": series " + std::to_string(plan.series.size() + 1);
      if (!item.is_object() || !item.contains("name") || !item["name"].is_string() || !item.contains("grid"))
        throw ConfigError(where + ": expected {\"name\": \"...\", \"base\": {...}, \"grid\": {...}}");
      SweepSeries s;
      s.name = item["name"].get<std::string>();
      s.base = base;
      for (const auto& [k, v] : item.items()) {
        if (k == "base") {
          apply_settings(v, where + " base", s.base);
        } else if (k != "name" && k != "grid" && k != "curve" && k.rfind("_", 0) != 0) {
          throw ConfigError(where + ": unknown key '" + k + "' (expected name, base, grid, curve)");
        }
      }
      if (s.base.load.amc_fps != plan.load.amc_fps || s.base.load.bvh_cm_per_unit != plan.load.bvh_cm_per_unit)
        throw ConfigError(where + ": input settings (amc_fps, bvh_cm_per_unit) belong in the top-level base");
      read_grid(item["grid"], where + " grid", s);
      s.curve = item.contains("curve") ? value_text(item["curve"]) : default_curve(s);
      if (std::find(s.keys.begin(), s.keys.end(), s.curve) == s.keys.end())
        throw ConfigError(where + ": curve '" + s.curve + "' is not one of its grid's keys");
      plan.series.push_back(std::move(s));
    }
  }
  if (plan.inputs.empty()) throw ConfigError(path + ": missing 'inputs'");
  if (plan.series.empty()) throw ConfigError(path + ": missing 'grid' (or 'series')");
  std::size_t total = 0;
  for (const SweepSeries& s : plan.series) total += s.points.size();
  if (total > kMaxSweepPoints)
    throw ConfigError(path + ": " + std::to_string(total) + " points in all, more than " + std::to_string(kMaxSweepPoints));
  for (const SweepSeries& s : plan.series)
    for (const auto& p : s.points) {
      JobConfig c = s.base;
      for (std::size_t k = 0; k < s.keys.size(); ++k) apply_setting(s.keys[k] + "=" + p[k], c);
      if (const std::string e = validate(c); !e.empty()) throw ConfigError(path + ": a point of series '" + s.name + "' is invalid: " + e);
      if (c.memory_mb != 0)  // said, not ignored
        throw ConfigError(path + ": series '" + s.name + "': memory_mb is a compress setting; a sweep keeps every "
                          "motion's clips in memory to reuse them across its points");
    }
}

}  // namespace mocapz::pipeline
