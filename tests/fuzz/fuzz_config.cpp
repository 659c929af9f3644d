// Fuzz target for the job settings (pipeline/job_config: config files and `--set key=value`;
// see docs/RELIABILITY.md, "Fuzzing"). Byte 0 picks the mode, the rest is the input:
//   even: the text of a JSON config file, through apply_config_text (what
//         apply_config_file does with the file's bytes), on top of the defaults;
//   odd:  `--set` arguments, one per line, each through apply_setting, then validate().
// Properties, for any input:
//  1. no crash, hang, leak, UB or exception (every problem is a returned message);
//  2. a config-file error is a non-empty message starting with the file name; a `--set`
//     error starts with "--set " and the argument; a validate() error starts with the name
//     of a setting;
//  3. apply_config_text succeeds only with settings that validate();
//  4. valid settings, written back as a JSON config from their canonical text and applied to
//     the defaults, give the same settings: same canonical text, same hash, same input
//     settings (bit for bit); and applying that JSON again changes nothing.
#include <algorithm>
#include <charconv>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "fuzz_support.hpp"
#include "codec/settings.hpp"
#include "pipeline/job_config.hpp"

using namespace mocapz_fuzz;
using mocapz::pipeline::JobConfig;

namespace {

// The message of the ConfigError `apply()` throws, or "" (any other exception escapes: a finding).
template <class Apply>
std::string config_error(Apply&& apply) {
  try {
    apply();
  } catch (const mocapz::pipeline::ConfigError& e) {
    return e.what();
  }
  return "";
}

constexpr const char* kPath = "fuzz.json";

// Every key a message may name: the codec's settings table and the job's own two.
std::vector<std::string> keys() {
  std::vector<std::string> k{"amc_fps", "bvh_cm_per_unit"};
  for (const mocapz::codec::SettingSpec& spec : mocapz::codec::setting_specs()) k.emplace_back(spec.name);
  return k;
}

bool starts_with(const std::string& s, std::string_view prefix) { return s.compare(0, prefix.size(), prefix) == 0; }

// A validate() message names its setting first: "<key> = <value>: expected ..." or "<key>: ...".
bool names_a_key(const std::string& message) {
  static const std::vector<std::string> all = keys();
  for (const std::string& key : all) {
    if (starts_with(message, key) && message.size() > key.size() &&
        (message[key.size()] == ' ' || message[key.size()] == ':'))
      return true;
  }
  return false;
}

std::string shortest(double v) {
  char buffer[32];
  const auto r = std::to_chars(buffer, buffer + sizeof buffer, v);
  return std::string(buffer, r.ptr);
}

// The settings as a config file: every key with the value from the canonical text.
std::string as_json(const JobConfig& c) {
  std::string json = "{\n  \"description\": \"written back by fuzz_config\"";
  const std::string canonical = c.codec.canonical_text();
  std::size_t pos = 0;
  while (pos < canonical.size()) {
    const std::size_t end = canonical.find('\n', pos);
    const std::string line = canonical.substr(pos, end - pos);
    pos = end == std::string::npos ? canonical.size() : end + 1;
    const std::size_t eq = line.find('=');
    FUZZ_CHECK(eq != std::string::npos, "canonical_text line without '=': " + line);
    json += ",\n  \"" + line.substr(0, eq) + "\": " + line.substr(eq + 1);
  }
  json += ",\n  \"amc_fps\": " + shortest(c.load.amc_fps);
  json += ",\n  \"bvh_cm_per_unit\": " + shortest(c.load.bvh_cm_per_unit) + "\n}\n";
  return json;
}

void check_same(const JobConfig& a, const JobConfig& b, const std::string& what) {
  FUZZ_CHECK(a.codec.canonical_text() == b.codec.canonical_text(),
             what + ": canonical text differs:\n" + a.codec.canonical_text() + "--- vs\n" + b.codec.canonical_text());
  FUZZ_CHECK(a.codec.hash() == b.codec.hash(), what + ": settings hash differs");
  FUZZ_CHECK_SAME(a.load.amc_fps, b.load.amc_fps, what + ": amc_fps");
  FUZZ_CHECK_SAME(a.load.bvh_cm_per_unit, b.load.bvh_cm_per_unit, what + ": bvh_cm_per_unit");
}

// Property 4 for settings that validate.
void check_round_trip(const JobConfig& config) {
  const std::string json = as_json(config);
  JobConfig again;
  const std::string error = config_error([&] { mocapz::pipeline::apply_config_text(json, "rewritten.json", again); });
  FUZZ_CHECK(error.empty(), "valid settings written back as JSON are refused: " + error + "\n--- written:\n" + json);
  check_same(config, again, "JSON round trip");
  JobConfig twice = again;
  FUZZ_CHECK(config_error([&] { mocapz::pipeline::apply_config_text(json, "rewritten.json", twice); }).empty(), "second apply fails");
  check_same(again, twice, "applying the same JSON twice");
}

void fuzz_file(const std::string& text) {
  JobConfig config;
  const std::string error = config_error([&] { mocapz::pipeline::apply_config_text(text, kPath, config); });
  if (!error.empty()) {
    FUZZ_CHECK(starts_with(error, std::string(kPath) + ": ") && error.size() > std::string(kPath).size() + 2,
               "config error does not name the file: '" + error + "'");
    note("rejected", error.c_str());
    return;
  }
  const std::string invalid = mocapz::pipeline::validate(config);
  FUZZ_CHECK(invalid.empty(), "apply_config_text accepted settings that do not validate: " + invalid);
  check_round_trip(config);
  note("accepted", "round trip ok");
}

void fuzz_set(std::string_view lines) {
  JobConfig config;
  std::size_t pos = 0;
  while (pos <= lines.size()) {
    const std::size_t end = std::min(lines.find('\n', pos), lines.size());
    const std::string argument(lines.substr(pos, end - pos));
    pos = end + 1;
    const std::string error = config_error([&] { mocapz::pipeline::apply_setting(argument, config); });
    if (!error.empty()) {
      // (Control bytes are shown as \xNN: then only the prefix is the argument's.)
      const bool plain = std::none_of(argument.begin(), argument.end(),
                                      [](char c) { return static_cast<unsigned char>(c) < 0x20 || c == 0x7f; });
      FUZZ_CHECK(plain ? starts_with(error, "--set " + argument) && error.size() > 6 + argument.size()
                       : starts_with(error, "--set "),
                 "--set error does not name the argument: '" + error + "'");
      note("rejected", error.c_str());
      return;
    }
    // A setting that was applied applies again to the same result (no hidden state).
    JobConfig again = config;
    FUZZ_CHECK(config_error([&] { mocapz::pipeline::apply_setting(argument, again); }).empty(), "--set " + argument + " fails the second time");
    check_same(config, again, "--set twice");
  }
  const std::string invalid = mocapz::pipeline::validate(config);
  if (!invalid.empty()) {
    FUZZ_CHECK(names_a_key(invalid), "validate() message does not start with a setting: '" + invalid + "'");
    note("invalid", invalid.c_str());
    return;
  }
  check_round_trip(config);
  note("accepted", "round trip ok");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::string_view rest(reinterpret_cast<const char*>(data) + 1, size - 1);
  if (data[0] % 2 == 0)
    fuzz_file(std::string(rest));
  else
    fuzz_set(rest);
  return 0;
}
