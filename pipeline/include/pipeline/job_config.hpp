// Settings of a database job from a JSON config file and `--set key=value`: every key is
// a codec setting (codec/settings.hpp), an input setting (amc_fps, bvh_cm_per_unit, which
// may be "auto"; in a file also input_overrides, a list of {"match": pattern, ...}) or the
// job's memory bound (memory_mb).
// Unknown keys, wrong types and out-of-range values are errors naming the key.
#pragma once
#include <nlohmann/json_fwd.hpp>
#include <stdexcept>
#include <string>

#include "codec/settings.hpp"
#include "mocap/motion_io.hpp"

namespace mocapz::pipeline {

struct JobConfig {
  codec::CodecSettings codec;
  LoadSettings load;
  // memory_mb: the job's memory bound (JobOptions::memory_mb); 0, the default, is none.
  // Not a codec setting: the archive is the same bytes at any value.
  std::size_t memory_mb = 0;
};
inline constexpr long long kMinMemoryMb = 64, kMaxMemoryMb = 1LL << 30;

// A config file, sweep config or `--set` that cannot be applied. The message names where
// (the file, or "--set key=value"), the key, and what was expected; control bytes of the
// user's text in it are shown as \xNN (a NUL would end what() early).
class ConfigError : public std::runtime_error {
 public:
  explicit ConfigError(const std::string& message);
};

// Applies a config file on top of `config`. Keys "description" and "_..." are comments.
// Throws ConfigError (and then `config` may be half applied: start again from a copy).
void apply_config_file(const std::string& path, JobConfig& config);
// The same for the file's text; `path` only names it in messages.
void apply_config_text(const std::string& text, const std::string& path, JobConfig& config);
// Applies one "key=value"; throws ConfigError.
void apply_setting(const std::string& key_value, JobConfig& config);
// A check, not an error: the first value out of range, or "" when every one is in range.
std::string validate(const JobConfig& config);
// The codec settings as a JSON object, every setting of the table (the manifest's
// "settings"; apply_config_text reads it back to the same settings).
nlohmann::json settings_json(const codec::CodecSettings& settings);

}  // namespace mocapz::pipeline
