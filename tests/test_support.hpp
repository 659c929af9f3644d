// Helpers shared by the tests: where the shared CMU data and the fixtures live.
#pragma once
#include <gtest/gtest.h>

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include "pipeline/job_config.hpp"

namespace mocapz::test {

inline std::string shared_data_dir() { return MOCAPZ_SHARED_DATA; }
inline std::string fixtures_dir() { return MOCAPZ_FIXTURES; }

// The tests that run over every shared motion take every kDataStride-th one in a sanitizer
// build (-DMOCAPZ_SANITIZE=ON, which tests/CMakeLists.txt passes on as MOCAPZ_SANITIZED):
// ASan and UBSan check the code paths, which every motion takes alike, and they make those
// tests 5-10x slower; the release build runs them on all the data (docs/RELIABILITY.md).
inline constexpr std::size_t kDataStride = MOCAPZ_SANITIZED ? 4 : 1;

// Every kDataStride-th item of `all` (all of them in a release build).
template <class T>
std::vector<T> data_subset(std::vector<T> all) {
  std::vector<T> kept;
  for (std::size_t i = 0; i < all.size(); i += kDataStride) kept.push_back(std::move(all[i]));
  return kept;
}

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
