// Helpers shared by the tests: where the shared CMU data and the fixtures live.
#pragma once
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "pipeline/job_config.hpp"

namespace mocapz::test {

inline std::string shared_data_dir() { return MOCAPZ_SHARED_DATA; }
inline std::string fixtures_dir() { return MOCAPZ_FIXTURES; }

// The message of the ConfigError `apply()` throws, or "" when it throws none. Any other
// exception is not caught: it fails the test.
template <class Apply>
std::string config_error(Apply&& apply) {
  try {
    apply();
  } catch (const pipeline::ConfigError& e) {
    return e.what();
  }
  return "";
}

}  // namespace mocapz::test

// Skips a test on real data loudly when ../shared/data is not there.
#define MOCAPZ_REQUIRE_SHARED_DATA()                                                    \
  do {                                                                                   \
    if (!std::filesystem::is_directory(mocapz::test::shared_data_dir()))                 \
      GTEST_SKIP() << "SKIPPED: shared data missing at " << mocapz::test::shared_data_dir(); \
  } while (0)
