#include "pipeline/job_config.hpp"

#include <charconv>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "mocap/bvh.hpp"

namespace mocapz::pipeline {
namespace {

std::string set_load(const std::string& key, const std::string& value, JobConfig& config, bool& known) {
  double* field = key == "amc_fps" ? &config.load.amc_fps : key == "bvh_cm_per_unit" ? &config.load.bvh_cm_per_unit : nullptr;
  known = field != nullptr;
  if (!field) return {};
  double parsed = 0;
  auto r = std::from_chars(value.data(), value.data() + value.size(), parsed);
  if (r.ec != std::errc() || r.ptr != value.data() + value.size() || value.empty())
    return key + " = '" + value + "': expected a number";
  *field = parsed;
  return {};
}

std::string set_any(const std::string& key, const std::string& value, JobConfig& config) {
  bool known = false;
  std::string error = set_load(key, value, config, known);
  if (known) return error;
  return config.codec.set(key, value);
}

}  // namespace

std::string apply_setting(const std::string& key_value, JobConfig& config) {
  const auto eq = key_value.find('=');
  if (eq == std::string::npos || eq == 0) return "--set " + key_value + ": expected key=value";
  const std::string error = set_any(key_value.substr(0, eq), key_value.substr(eq + 1), config);
  return error.empty() ? error : "--set " + key_value + ": " + error;
}

std::string apply_config_file(const std::string& path, JobConfig& config) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return path + ": cannot open config file";
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) return path + ": cannot read config file";
  return apply_config_text(text.str(), path, config);
}

std::string apply_config_text(const std::string& text, const std::string& path, JobConfig& config) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {  // parse_error, and out_of_range for 1e309
    return path + ": not valid JSON: " + e.what();
  }
  if (!j.is_object()) return path + ": expected a JSON object of settings";
  for (const auto& [key, value] : j.items()) {
    if (key == "description" || key.rfind("_", 0) == 0) continue;  // comments
    if (!value.is_number() || value.is_boolean()) return path + ": key '" + key + "': expected a number, found " + value.dump();
    const std::string error = set_any(key, value.dump(), config);
    if (!error.empty()) return path + ": " + error;
  }
  return validate(config).empty() ? "" : path + ": " + validate(config);
}

std::string validate(const JobConfig& config) {
  if (!(config.load.amc_fps > 0) || !std::isfinite(config.load.amc_fps) || config.load.amc_fps > 10000)
    return "amc_fps: expected a frame rate in (0, 10000]";
  if (!BvhOptions::valid_cm_per_unit(config.load.bvh_cm_per_unit))
    return "bvh_cm_per_unit: expected centimetres per BVH unit in [1e-4, 1e4]";
  return config.codec.validate();
}

}  // namespace mocapz::pipeline
