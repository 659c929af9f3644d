// Job settings from a config file's text and from `--set`: every problem is a ConfigError naming
// the file or the setting (the cases tests/fuzz/fuzz_config.cpp found are kept here too).
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <unistd.h>

#include "pipeline/job_config.hpp"
#include "test_support.hpp"

using namespace mocapz;
namespace fs = std::filesystem;

TEST(JobConfig, NumberTooLargeForADoubleIsAMessageNotAnException) {
  // nlohmann-json throws out_of_range (not parse_error) for 1e309: it used to escape as an
  // "internal error" (exit 1) instead of a configuration error (exit 2).
  pipeline::JobConfig config;
  std::string error;
  EXPECT_NO_THROW(error = test::config_error([&] { pipeline::apply_config_text("{\"tolerance_cm\": 1e309}", "big.json", config); }));
  EXPECT_EQ(error.rfind("big.json: not valid JSON: ", 0), 0u) << error;
  EXPECT_NE(error.find("1e309"), std::string::npos) << error;
}

TEST(JobConfig, FileIsTheTextOfTheFile) {
  const fs::path path = fs::temp_directory_path() / ("test_job_config_" + std::to_string(::getpid()) + ".json");
  const std::string text = "{\"description\": \"x\", \"_c\": 1, \"tolerance_cm\": 2.5, \"clip_frames\": 8, \"amc_fps\": 60}";
  std::ofstream(path) << text;
  pipeline::JobConfig from_file, from_text;
  EXPECT_EQ(test::config_error([&] { pipeline::apply_config_file(path.string(), from_file); }), "");
  EXPECT_EQ(test::config_error([&] { pipeline::apply_config_text(text, path.string(), from_text); }), "");
  EXPECT_EQ(from_file.codec.canonical_text(), from_text.codec.canonical_text());
  EXPECT_EQ(from_file.codec.tolerance_cm, 2.5);
  EXPECT_EQ(from_file.codec.clip_frames, 8);
  EXPECT_EQ(from_file.load.amc_fps, 60.0);
  std::ofstream(path) << "{\"clip_frames\": 2}";
  pipeline::JobConfig bad;
  EXPECT_EQ(test::config_error([&] { pipeline::apply_config_file(path.string(), bad); }), path.string() + ": clip_frames = 2: expected a value in [4, 64]");
  fs::remove(path);
  EXPECT_EQ(test::config_error([&] { pipeline::apply_config_file(path.string(), bad); }), path.string() + ": cannot open config file");
}

TEST(JobConfig, Messages) {
  pipeline::JobConfig c;
  EXPECT_EQ(test::config_error([&] { pipeline::apply_config_text("[1]", "a.json", c); }), "a.json: expected a JSON object of settings");
  EXPECT_EQ(test::config_error([&] { pipeline::apply_config_text("{\"bogus\": 1}", "a.json", c); }), "a.json: unknown setting 'bogus'");
  EXPECT_EQ(test::config_error([&] { pipeline::apply_config_text("{\"seed\": \"1\"}", "a.json", c); }), "a.json: key 'seed': expected a number, found \"1\"");
  EXPECT_EQ(test::config_error([&] { pipeline::apply_setting("clip_frames", c); }), "--set clip_frames: expected key=value");
  EXPECT_EQ(test::config_error([&] { pipeline::apply_setting("clip_frames=x", c); }), "--set clip_frames=x: clip_frames = 'x': expected an integer");
}

TEST(JobConfig, AControlByteInASettingIsShownNotCutOff) {
  // fuzz_config: a NUL in a --set argument ended the message at the NUL (what() is a C string).
  pipeline::JobConfig c;
  const std::string error = test::config_error([&] { pipeline::apply_setting(std::string("anl\0\"erce_cm", 12), c); });
  EXPECT_EQ(error, "--set anl\\x00\"erce_cm: expected key=value");
}
