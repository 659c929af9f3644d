find_package(GTest REQUIRED)
include(GoogleTest)

add_executable(mocapz_tests
  test_main.cpp
  test_text_reader.cpp
  test_rotation.cpp
  test_fk.cpp
  test_fk_lanes.cpp
  test_asf_amc.cpp
  test_bvh.cpp
  test_malformed_asf_amc.cpp
  test_malformed_bvh.cpp
  test_shared_data.cpp
  test_convert.cpp
  test_markers.cpp
  test_clips_bezier.cpp
  test_entropy.cpp
  test_rans.cpp
  test_codec.cpp
  test_decode_window.cpp
  test_side_threads.cpp
  test_mean_clips.cpp
  test_lane_math.cpp
  test_archive.cpp
  test_frozen_archive.cpp
  test_job_config.cpp
  test_settings.cpp
  test_streams.cpp
  test_format4.cpp
  test_component_choice.cpp
  test_layouts.cpp
  test_text_bytes.cpp
  test_text_rounding.cpp
  bvh_layouts.cpp
  test_asf_layouts.cpp
  asf_layouts.cpp
  test_property.cpp
  random_motion.cpp
  layout_motions.cpp
  test_untrusted_archive.cpp
  test_share.cpp
)
target_link_libraries(mocapz_tests PRIVATE mocapz_pipeline mocapz_archive mocapz_codec mocapz_mocap GTest::gtest)
# White-box: the tests also reach the libraries' private headers ("archive/hdf5.hpp" and the like).
target_include_directories(mocapz_tests PRIVATE ${CMAKE_SOURCE_DIR}/src ${HDF5_INCLUDE_DIRS})
target_compile_definitions(mocapz_tests PRIVATE
  MOCAPZ_SHARED_DATA="${MOCAPZ_SHARED_DATA}"
  MOCAPZ_FIXTURES="${CMAKE_CURRENT_SOURCE_DIR}/fixtures"
  MOCAPZ_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  MOCAPZ_SANITIZED=$<BOOL:${MOCAPZ_SANITIZE}>)
mocapz_precompile_headers(mocapz_tests <gtest/gtest.h> <Eigen/Core> <Eigen/Geometry> <nlohmann/json.hpp> <hdf5.h>
                          <filesystem>)
# random_motion.cpp and asf_layouts.cpp include none of them; test_layouts.cpp with them
# precompiled meets a GCC 12 -Warray-bounds false positive (std::string operator+ inlined
# into its line 26).
mocapz_no_precompiled_headers(random_motion.cpp asf_layouts.cpp test_layouts.cpp layout_motions.cpp)
gtest_discover_tests(mocapz_tests DISCOVERY_TIMEOUT 60)

# The program's operator new (src/cli/heap.cpp) on its own: it replaces every allocation of
# the binary it is linked into, so not into mocapz_tests.
add_executable(mocapz_heap_test test_heap.cpp ${CMAKE_SOURCE_DIR}/src/cli/heap.cpp)
target_include_directories(mocapz_heap_test PRIVATE ${CMAKE_SOURCE_DIR}/src)
target_link_libraries(mocapz_heap_test PRIVATE GTest::gtest GTest::gtest_main)
target_compile_definitions(mocapz_heap_test PRIVATE MOCAPZ_SANITIZED=$<BOOL:${MOCAPZ_SANITIZE}>)
gtest_discover_tests(mocapz_heap_test DISCOVERY_TIMEOUT 60)

# The CLI end to end: exit codes and messages as a user sees them. The determinism check
# repeats 24 compressions, 4 under the sanitizers (they are 5-10x slower and find no races).
if(MOCAPZ_SANITIZE)
  set(cli_repeats 4)
else()
  set(cli_repeats 24)
endif()
add_test(NAME cli.end_to_end
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh $<TARGET_FILE:mocapz> ${MOCAPZ_SHARED_DATA}
          ${CMAKE_CURRENT_SOURCE_DIR}/fixtures ${CMAKE_CURRENT_BINARY_DIR}/cli_work ${cli_repeats})
# The MPI job (-DMOCAPZ_MPI=ON): 1, 2 and 3 processes write the serial archive's bytes.
if(MOCAPZ_MPI)
  add_test(NAME mpi.same_archive
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mpi_test.sh $<TARGET_FILE:mocapz> ${MOCAPZ_SHARED_DATA}
            ${CMAKE_CURRENT_SOURCE_DIR}/fixtures ${CMAKE_CURRENT_BINARY_DIR}/mpi_work)
  set_tests_properties(mpi.same_archive PROPERTIES TIMEOUT 600)
endif()
add_subdirectory(codec)
add_subdirectory(layering)  # the include rules (docs/STRUCTURE.md)

# The h5py reader (scripts/mcz_read.py) against mocapz extract; skips without python3-h5py.
# Components kept whatever their bytes (components_by_bytes=0): the reader decodes bases too.
add_test(NAME python_reader.archive
  COMMAND $<TARGET_FILE:mocapz> compress ${MOCAPZ_SHARED_DATA}/cmu/07 ${MOCAPZ_SHARED_DATA}/cmu-bvh/02/02_01.bvh
          --set components_by_bytes=0 -o ${CMAKE_CURRENT_BINARY_DIR}/python_reader.mcz.h5)
set_tests_properties(python_reader.archive PROPERTIES FIXTURES_SETUP python_reader_archive)
add_test(NAME python_reader.decode
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/python_reader_test.sh ${CMAKE_CURRENT_BINARY_DIR}/python_reader.mcz.h5
          $<TARGET_FILE:mocapz>)
set_tests_properties(python_reader.decode PROPERTIES FIXTURES_REQUIRED python_reader_archive
                     SKIP_REGULAR_EXPRESSION "SKIPPED: no h5py" TIMEOUT 60)

# Archives from others (docs/SECURITY.md): crafted names and planted links, the tree around
# the output folder checked before and after; skips without python3-h5py.
add_test(NAME cli.untrusted_archives
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/untrusted_archive_test.sh $<TARGET_FILE:mocapz>
          ${CMAKE_CURRENT_SOURCE_DIR}/fixtures ${CMAKE_CURRENT_BINARY_DIR}/untrusted_work)
set_tests_properties(cli.untrusted_archives PROPERTIES SKIP_REGULAR_EXPRESSION "SKIPPED: no h5py" TIMEOUT 120)

# The Python module (src/python, docs/PYTHON.md) with pytest, against the CLI, on the bundled
# sample: needs nothing beside the repository.
if(MOCAPZ_PYTHON)
  add_test(NAME python.module
    COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python)
  set_tests_properties(python.module PROPERTIES TIMEOUT 300
    ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;MOCAPZ_EXE=$<TARGET_FILE:mocapz>")
endif()

# The viewer page (src/viewer, docs/VIEWER.md) in headless Chromium (Debian's chromium).
if(MOCAPZ_HAS_VIEWER)
  add_test(NAME viewer.page
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/viewer/viewer_test.sh $<TARGET_FILE:mocapz> ${CMAKE_CURRENT_SOURCE_DIR}/fixtures/sample
            ${CMAKE_CURRENT_BINARY_DIR}/viewer_work ${CMAKE_BINARY_DIR}/viewer/node_modules)
  set_tests_properties(viewer.page PROPERTIES TIMEOUT 300 SKIP_REGULAR_EXPRESSION "SKIPPED: no chromium")
endif()
