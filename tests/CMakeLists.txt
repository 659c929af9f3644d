find_package(GTest REQUIRED)
include(GoogleTest)

add_executable(mocapz_tests
  test_main.cpp
  test_text_reader.cpp
  test_rotation.cpp
  test_fk.cpp
  test_asf_amc.cpp
  test_bvh.cpp
  test_malformed_asf_amc.cpp
  test_malformed_bvh.cpp
  test_shared_data.cpp
  test_convert.cpp
  test_markers.cpp
  test_clips_bezier.cpp
  test_entropy.cpp
  test_codec.cpp
  test_archive.cpp
)
target_link_libraries(mocapz_tests PRIVATE mocapz_pipeline mocapz_archive mocapz_codec mocapz_mocap GTest::gtest)
target_compile_definitions(mocapz_tests PRIVATE
  MOCAPZ_SHARED_DATA="${MOCAPZ_SHARED_DATA}"
  MOCAPZ_FIXTURES="${CMAKE_CURRENT_SOURCE_DIR}/fixtures")
gtest_discover_tests(mocapz_tests DISCOVERY_TIMEOUT 60)

# The CLI end to end: exit codes and messages as a user sees them.
add_test(NAME cli.end_to_end
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh $<TARGET_FILE:mocapz> ${MOCAPZ_SHARED_DATA}
          ${CMAKE_CURRENT_SOURCE_DIR}/fixtures ${CMAKE_CURRENT_BINARY_DIR}/cli_work)
add_subdirectory(codec)
