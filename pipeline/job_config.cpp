#include "pipeline/job_config.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "mocap/bvh.hpp"

namespace mocapz::pipeline {
namespace {

std::string set_load(const std::string& key, const std::string& value, JobConfig& config, bool& known) {
  if (key == "bvh_cm_per_unit" && (value == "auto" || value == "\"auto\"")) {
    known = true;
    config.load.bvh_auto_unit = true;
    return {};
  }
  if (key == "bvh_cm_per_unit") config.load.bvh_auto_unit = false;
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

// "input_overrides": [{"match": "truebones/*", "bvh_cm_per_unit": 100 | "auto", "amc_fps": 60}, ...]
std::string set_overrides(const nlohmann::json& list, JobConfig& config) {
  if (!list.is_array()) return "input_overrides: expected a list of {\"match\": pattern, setting: value, ...}";
  config.load.overrides.clear();
  for (const nlohmann::json& item : list) {
    const std::string where = "input_overrides[" + std::to_string(config.load.overrides.size()) + "]";
    if (!item.is_object() || !item.contains("match") || !item["match"].is_string() || item["match"].get<std::string>().empty())
      return where + ": expected an object with a non-empty \"match\" pattern";
    InputOverride o;
    o.match = item["match"].get<std::string>();
    for (const auto& [key, value] : item.items()) {
      if (key == "match") continue;
      if (key == "bvh_cm_per_unit" && value == "auto") {
        o.bvh_auto_unit = 1;
      } else if ((key == "bvh_cm_per_unit" || key == "amc_fps") && value.is_number() && !value.is_boolean()) {
        const double v = value.get<double>();
        if (key == "amc_fps" && !(v > 0 && v <= 10000)) return where + ": amc_fps: expected a frame rate in (0, 10000]";
        if (key == "bvh_cm_per_unit" && !BvhOptions::valid_cm_per_unit(v))
          return where + ": bvh_cm_per_unit: expected \"auto\" or centimetres per unit in [1e-4, 1e4]";
        (key == "amc_fps" ? o.amc_fps : o.bvh_cm_per_unit) = v;
      } else {
        return where + ": key '" + key + "': expected amc_fps (a number) or bvh_cm_per_unit (a number or \"auto\")";
      }
    }
    config.load.overrides.push_back(std::move(o));
  }
  return {};
}

// memory_mb: a whole number of MB, 0 (no bound) or at least kMinMemoryMb.
std::string set_memory(const std::string& value, JobConfig& config) {
  long long mb = -1;
  auto r = std::from_chars(value.data(), value.data() + value.size(), mb);
  if (r.ec != std::errc() || r.ptr != value.data() + value.size() || !(mb == 0 || (mb >= kMinMemoryMb && mb <= kMaxMemoryMb)))
    return "memory_mb = '" + value + "': expected 0 (no bound) or a whole number of MB in [" +
           std::to_string(kMinMemoryMb) + ", " + std::to_string(kMaxMemoryMb) + "]";
  config.memory_mb = static_cast<std::size_t>(mb);
  return {};
}

std::string set_any(const std::string& key, const std::string& value, JobConfig& config) {
  if (key == "memory_mb") return set_memory(value, config);
  bool known = false;
  std::string error = set_load(key, value, config, known);
  if (known) return error;
  return config.codec.set(key, value);
}

// The first problem of a config file's text as a message naming `path` and the key, or "".
std::string config_text_error(const std::string& text, const std::string& path, JobConfig& config) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {  // parse_error, and out_of_range for 1e309
    return path + ": not valid JSON: " + e.what();
  }
  if (!j.is_object()) return path + ": expected a JSON object of settings";
  for (const auto& [key, value] : j.items()) {
    if (key == "description" || key.rfind("_", 0) == 0) continue;  // comments
    if (key == "input_overrides") {
      if (const std::string error = set_overrides(value, config); !error.empty()) return path + ": " + error;
      continue;
    }
    if (key == "bvh_cm_per_unit" && value == "auto") {
      config.load.bvh_auto_unit = true;
      continue;
    }
    if (!value.is_number() || value.is_boolean()) return path + ": key '" + key + "': expected a number, found " + value.dump();
    const std::string error = set_any(key, value.dump(), config);
    if (!error.empty()) return path + ": " + error;
  }
  return validate(config).empty() ? "" : path + ": " + validate(config);
}

// The user's text in a message: control bytes as \xNN, so that what() is the whole message
// and prints as one line.
std::string with_control_bytes_shown(const std::string& message) {
  std::string shown;
  for (const char ch : message) {
    const auto c = static_cast<unsigned char>(ch);
    if (c < 0x20 || c == 0x7f) {
      char hex[5];
      std::snprintf(hex, sizeof hex, "\\x%02x", c);
      shown += hex;
    } else {
      shown += ch;
    }
  }
  return shown;
}

}  // namespace

ConfigError::ConfigError(const std::string& message) : std::runtime_error(with_control_bytes_shown(message)) {}

void apply_setting(const std::string& key_value, JobConfig& config) {
  const auto eq = key_value.find('=');
  if (eq == std::string::npos || eq == 0) throw ConfigError("--set " + key_value + ": expected key=value");
  const std::string error = set_any(key_value.substr(0, eq), key_value.substr(eq + 1), config);
  if (!error.empty()) throw ConfigError("--set " + key_value + ": " + error);
}

void apply_config_file(const std::string& path, JobConfig& config) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ConfigError(path + ": cannot open config file");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw ConfigError(path + ": cannot read config file");
  apply_config_text(text.str(), path, config);
}

void apply_config_text(const std::string& text, const std::string& path, JobConfig& config) {
  if (const std::string error = config_text_error(text, path, config); !error.empty()) throw ConfigError(error);
}

std::string validate(const JobConfig& config) {
  if (!(config.load.amc_fps > 0) || !std::isfinite(config.load.amc_fps) || config.load.amc_fps > 10000)
    return "amc_fps: expected a frame rate in (0, 10000]";
  if (!BvhOptions::valid_cm_per_unit(config.load.bvh_cm_per_unit))
    return "bvh_cm_per_unit: expected centimetres per BVH unit in [1e-4, 1e4]";
  return config.codec.validate();
}

nlohmann::json settings_json(const codec::CodecSettings& s) {
  nlohmann::json j = nlohmann::json::object();
  for (const codec::SettingSpec& spec : codec::setting_specs())
    std::visit([&](auto member) { j[spec.name] = s.*member; }, spec.member);
  return j;
}

}  // namespace mocapz::pipeline
