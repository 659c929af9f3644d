# Tests of the codec core (K-means, PCA). Needs GTest, and MOCAPZ_SHARED_DATA from the parent
# (the real-data tests skip, loudly, when that folder is absent).
find_package(GTest REQUIRED)
include(GoogleTest)

add_executable(mocapz_codec_tests
  test_clip_rows.cpp
  test_kmeans.cpp
  test_pca.cpp
  test_work_share.cpp
)
target_link_libraries(mocapz_codec_tests PRIVATE mocapz_codec_core TBB::tbb GTest::gtest_main)
target_include_directories(mocapz_codec_tests PRIVATE ${CMAKE_SOURCE_DIR}/src)  # "codec/kmeans.hpp": private
target_compile_definitions(mocapz_codec_tests PRIVATE MOCAPZ_SHARED_DATA="${MOCAPZ_SHARED_DATA}")
gtest_discover_tests(mocapz_codec_tests DISCOVERY_TIMEOUT 60)
