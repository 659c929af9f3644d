// The settings table (codec/settings.hpp) drives validation, the canonical text and hash,
// `--set`, JSON in and out, the clip-settings key and configs/default.json: enumerated here,
// so a setting added to the table is checked everywhere, and one added anywhere else is not
// silently missing from the rest.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "codec/encoder.hpp"
#include "codec/settings.hpp"
#include "pipeline/job_config.hpp"
#include "pipeline/sweep.hpp"
#include "test_support.hpp"

using namespace mocapz;
using codec::CodecSettings;
using codec::SettingSpec;

namespace {

// A value of `spec`'s type other than the default, inside its range.
std::string another_value(const SettingSpec& spec, const CodecSettings& s) {
  const bool integral = !std::holds_alternative<double CodecSettings::*>(spec.member);
  const double current = std::stod(codec::setting_text(s, spec));
  double v = integral ? current + 1 : current * 0.5 + (spec.ranged ? spec.max * 0.25 : 1);
  if (spec.ranged && v > spec.max) v = integral ? current - 1 : (current + spec.max) / 2;
  if (integral) return std::to_string(static_cast<long long>(v));
  std::ostringstream out;
  out.precision(17);
  out << v;
  return out.str();
}

}  // namespace

TEST(Settings, EveryRowIsNamedOnceAndItsDefaultIsValid) {
  std::set<std::string> names;
  for (const SettingSpec& spec : codec::setting_specs()) EXPECT_TRUE(names.insert(spec.name).second) << spec.name;
  EXPECT_EQ(names.size(), 19u);
  EXPECT_EQ(CodecSettings{}.validate(), "");
}

TEST(Settings, RangesAreEnforcedAtTheirEnds) {
  for (const SettingSpec& spec : codec::setting_specs()) {
    if (!spec.ranged) continue;
    SCOPED_TRACE(spec.name);
    const bool integral = !std::holds_alternative<double CodecSettings::*>(spec.member);
    auto verdict = [&](double v) {
      CodecSettings s;
      std::ostringstream text;
      text.precision(17);
      text << v;
      EXPECT_EQ(s.set(spec.name, integral ? std::to_string(static_cast<long long>(v)) : text.str()), "");
      return s.validate();
    };
    const double below = integral ? spec.min - 1 : spec.min - 1e-9 * std::max(1.0, std::fabs(spec.min));
    const double above = integral ? spec.max + 1 : spec.max + 1e-9 * std::max(1.0, spec.max);
    EXPECT_EQ(verdict(spec.max), "");
    EXPECT_NE(verdict(above).find(std::string(spec.name) + " = "), std::string::npos);
    std::string expected_message = "expected a value in ";
    expected_message += codec::setting_range_text(spec);
    EXPECT_NE(verdict(below).find(expected_message), std::string::npos);
    if (spec.min_open)
      EXPECT_NE(verdict(spec.min), "");
    else
      EXPECT_EQ(verdict(spec.min), "");
  }
}

TEST(Settings, EachSettingChangesTheHashAndComesBackThroughSetAndJson) {
  const CodecSettings defaults;
  for (const SettingSpec& spec : codec::setting_specs()) {
    SCOPED_TRACE(spec.name);
    CodecSettings s;
    const std::string value = another_value(spec, s);
    ASSERT_EQ(s.set(spec.name, value), "");
    ASSERT_EQ(s.validate(), "") << value;
    EXPECT_NE(s.hash(), defaults.hash());
    EXPECT_NE(s.canonical_text().find(std::string(spec.name) + "=" + codec::setting_text(s, spec) + "\n"), std::string::npos);
    // --set
    pipeline::JobConfig by_set;
    EXPECT_EQ(test::config_error([&] { pipeline::apply_setting(std::string(spec.name) + "=" + value, by_set); }), "");
    EXPECT_EQ(by_set.codec.canonical_text(), s.canonical_text());
    // JSON out (the manifest) and in (a config file)
    pipeline::JobConfig by_json;
    EXPECT_EQ(test::config_error([&] { pipeline::apply_config_text(pipeline::settings_json(s).dump(), "settings.json", by_json); }), "");
    EXPECT_EQ(by_json.codec.canonical_text(), s.canonical_text());
    // The clip-settings key follows exactly the settings that shape clips.
    EXPECT_EQ(codec::clip_settings_key(s) != codec::clip_settings_key(defaults), spec.shapes_clips);
  }
}

TEST(Settings, TheCanonicalTextIsTheOneArchivesHold) {
  // Archives store this text and its hash: the table must not change them.
  EXPECT_EQ(CodecSettings{}.canonical_text(),
            "clip_frames=12\nmarker_offset_cm=12\ntolerance_cm=1\nclusters=1\npca_rms_fraction=0.4\n"
            "coefficient_step_fraction=1.7\nbasis_bits=12\nbasis_rms_fraction=0.015\nmean_step_cm=0.01\nanchor_step_cm=0.01\n"
            "anchor_yaw_step_deg=0.001\nfixup_trigger_fraction=0.95\nfixup_step_fraction=0.4\ncomponents_by_bytes=1\nclusters_by_bytes=4\nseed=1\nbezier=1\nfixed_components=0\nfixups=1\n");
}

TEST(Settings, DefaultConfigFileIsTheTable) {
  std::ifstream in(std::string(MOCAPZ_SOURCE_DIR) + "/configs/default.json");
  ASSERT_TRUE(in) << "configs/default.json";
  const nlohmann::json j = nlohmann::json::parse(in);
  const CodecSettings defaults;
  const nlohmann::json expected = pipeline::settings_json(defaults);
  std::set<std::string> codec_keys;
  for (const SettingSpec& spec : codec::setting_specs()) {
    SCOPED_TRACE(spec.name);
    codec_keys.insert(spec.name);
    ASSERT_TRUE(j.contains(spec.name));
    EXPECT_EQ(j[spec.name], expected[spec.name]);
    // (Built with +=: GCC 12's -Wrestrict false positive on "literal" + std::string.)
    std::string doc_key = "_", doc = spec.doc;
    doc_key += spec.name;
    if (spec.ranged) doc += "; ", doc += codec::setting_range_text(spec);
    EXPECT_EQ(j.value(doc_key, ""), doc);
  }
  // Every other key is an input setting or a comment.
  for (const auto& [key, value] : j.items()) {
    if (!codec_keys.count(key) && key != "description" && key[0] != '_') {
      EXPECT_TRUE(key == "amc_fps" || key == "bvh_cm_per_unit" || key == "input_overrides") << key;
    }
  }
  // And the file, as a config, gives the defaults.
  pipeline::JobConfig config;
  EXPECT_EQ(test::config_error([&] { pipeline::apply_config_file(std::string(MOCAPZ_SOURCE_DIR) + "/configs/default.json", config); }), "");
  EXPECT_EQ(config.codec.canonical_text(), defaults.canonical_text());
}

TEST(Settings, EveryShippedConfigLoads) {
  // configs/*.json: job configs through apply_config_file, sweep-*.json through the sweep reader.
  int seen = 0;
  for (const auto& entry : std::filesystem::directory_iterator(std::string(MOCAPZ_SOURCE_DIR) + "/configs")) {
    const std::string path = entry.path().string(), name = entry.path().filename().string();
    if (entry.path().extension() != ".json") continue;
    SCOPED_TRACE(name);
    ++seen;
    if (name.rfind("reference-", 0) == 0) continue;  // read through the sweeps that list them
    if (name.rfind("sweep-", 0) == 0) {
      // Their paths (inputs, references) are relative to the project root, where mocapz runs.
      const std::filesystem::path here = std::filesystem::current_path();
      std::filesystem::current_path(MOCAPZ_SOURCE_DIR);
      pipeline::SweepPlan plan;
      EXPECT_EQ(test::config_error([&] { pipeline::load_sweep_plan(path, plan); }), "");
      std::filesystem::current_path(here);
      EXPECT_FALSE(plan.series.empty());
      if (name == "sweep-default.json") {
        EXPECT_EQ(plan.references.size(), 1u);
      }
    } else {
      pipeline::JobConfig config;
      EXPECT_EQ(test::config_error([&] { pipeline::apply_config_file(path, config); }), "");
    }
  }
  EXPECT_GE(seen, 5);
}

TEST(Sweep, ReferenceSeriesAreCheckedAndReachEveryResult) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "mocapz_sweep_reference_test";
  std::filesystem::create_directories(dir);
  auto write = [&](const std::string& file, const std::string& text) {
    std::ofstream((dir / file).string()) << text;
    return (dir / file).string();
  };
  const std::string good = write("ref.json", R"({"name": "other codec", "measured": "elsewhere, on the same files",
      "points": [{"max_cm": 0.5, "bytes_per_second_of_motion": 4000}, {"max_cm": 1.5, "bytes_per_second_of_motion": 3000}]})");
  const std::string sweep = write("sweep.json", R"({"inputs": ["x"], "grid": {"tolerance_cm": [1]}, "references": [")" +
                                                    good + R"("]})");
  pipeline::SweepPlan plan;
  ASSERT_EQ(test::config_error([&] { pipeline::load_sweep_plan(sweep, plan); }), "");
  ASSERT_EQ(plan.references.size(), 1u);
  EXPECT_EQ(plan.references[0].name, "other codec");
  EXPECT_EQ(plan.references[0].max_cm, (std::vector<double>{0.5, 1.5}));
  EXPECT_EQ(plan.references[0].bytes_per_second, (std::vector<double>{4000, 3000}));
  pipeline::SweepRun run;
  run.seconds_of_motion = 10;
  pipeline::write_sweep_results((dir / "out").string(), plan, run);
  auto read = [&](const std::string& file) {
    std::ifstream in((dir / "out" / file).string());
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  const nlohmann::json results = nlohmann::json::parse(read("results.json"));
  EXPECT_EQ(results.at("references").at(0).at("points").at(1).at("bytes_per_second_of_motion"), 3000);
  EXPECT_EQ(results.at("references").at(0).at("measured"), "elsewhere, on the same files");
  EXPECT_NE(read("rd.svg").find("other codec (measured elsewhere), max"), std::string::npos);
  EXPECT_NE(read("results.csv").find("\"other codec (measured elsewhere)\""), std::string::npos);
  // Each mistake names the reference file and what was expected.
  for (const std::string& bad : {std::string(R"({"name": "x", "points": [{"max_cm": 1, "bytes_per_second_of_motion": 1}]})"),
                                 std::string(R"({"name": "x", "measured": "m", "points": [{"max_cm": -1, "bytes_per_second_of_motion": 1}]})"),
                                 std::string(R"({"name": "x", "measured": "m", "points": []})"), std::string("not json")}) {
    const std::string file = write("bad.json", bad);
    write("sweep.json", R"({"inputs": ["x"], "grid": {"tolerance_cm": [1]}, "references": [")" + file + R"("]})");
    pipeline::SweepPlan p;
    const std::string error = test::config_error([&] { pipeline::load_sweep_plan((dir / "sweep.json").string(), p); });
    EXPECT_NE(error.find(file), std::string::npos) << bad << " -> " << error;
  }
  std::filesystem::remove_all(dir);
}

TEST(JobConfig, MemoryBoundIsAJobSettingCheckedAndRefusedBySweeps) {
  pipeline::JobConfig config;
  pipeline::apply_setting("memory_mb=256", config);
  EXPECT_EQ(config.memory_mb, 256u);
  pipeline::apply_config_text(R"({"memory_mb": 0})", "c.json", config);
  EXPECT_EQ(config.memory_mb, 0u);
  EXPECT_EQ(pipeline::settings_json(config.codec).count("memory_mb"), 0u);  // not in the archive's settings
  for (const std::string bad : {"memory_mb=10", "memory_mb=-1", "memory_mb=1.5", "memory_mb=lots"})
    EXPECT_NE(test::config_error([&] { pipeline::apply_setting(bad, config); }).find("memory_mb"), std::string::npos) << bad;
  EXPECT_NE(test::config_error([&] { pipeline::apply_config_text(R"({"memory_mb": 256.5})", "c.json", config); }).find("memory_mb"),
            std::string::npos);
  // A sweep keeps every motion's clips in memory: memory_mb there is said, not ignored.
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "mocapz_sweep_memory_test";
  std::filesystem::create_directories(dir);
  const std::string sweep = (dir / "sweep.json").string();
  std::ofstream(sweep) << R"({"inputs": ["x"], "base": {"memory_mb": 256}, "grid": {"tolerance_cm": [1]}})";
  pipeline::SweepPlan plan;
  EXPECT_NE(test::config_error([&] { pipeline::load_sweep_plan(sweep, plan); }).find("memory_mb is a compress setting"),
            std::string::npos);
  std::filesystem::remove_all(dir);
}
