#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>

#include "test_support.hpp"

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  if (!std::filesystem::is_directory(mocapz::test::shared_data_dir())) {
    std::fprintf(stderr,
                 "\n*** WARNING: shared data folder %s is missing: every test on real CMU motions "
                 "will be SKIPPED. ***\n\n",
                 mocapz::test::shared_data_dir().c_str());
  }
  return RUN_ALL_TESTS();
}
