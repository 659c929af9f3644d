// Settings of a database job from a JSON config file and `--set key=value`: every key is
// a codec setting (codec/settings.hpp) or an input setting (amc_fps, bvh_cm_per_unit, which
// may be "auto"; in a file also input_overrides, a list of {"match": pattern, ...}).
// Unknown keys, wrong types and out-of-range values are errors naming the key.
#pragma once
#include <nlohmann/json_fwd.hpp>
#include <string>

#include "codec/settings.hpp"
#include "mocap/motion_io.hpp"

namespace mocapz::pipeline {

struct JobConfig {
  codec::CodecSettings codec;
  LoadSettings load;
};

// Applies a config file on top of `config`. Keys "description" and "_..." are comments.
// Returns an error message (naming the file and key) or "" on success.
std::string apply_config_file(const std::string& path, JobConfig& config);
// The same for the file's text; `path` only names it in messages.
std::string apply_config_text(const std::string& text, const std::string& path, JobConfig& config);
// Applies one "key=value".
std::string apply_setting(const std::string& key_value, JobConfig& config);
// Checks every value is in range; returns the first problem or "".
std::string validate(const JobConfig& config);
// The codec settings as a JSON object, every setting of the table (the manifest's
// "settings"; apply_config_text reads it back to the same settings).
nlohmann::json settings_json(const codec::CodecSettings& settings);

}  // namespace mocapz::pipeline
