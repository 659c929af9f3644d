# libFuzzer targets for the ASF, AMC and BVH readers and the job settings (STYLE.md practice 8).
# A standalone project, independent of the main build: it compiles the reader sources
# straight from ../../src/mocap with clang's libFuzzer + ASan + UBSan.
#
#   CC=clang CXX=clang++ cmake -S tests/fuzz -B build-fuzz -G Ninja
#   cmake --build build-fuzz -j2
#   build-fuzz/fuzz_asf tests/fuzz/corpus/asf -dict=tests/fuzz/asf.dict
#
# scripts/fuzz.sh does all of this (and runs every target for a given time).
cmake_minimum_required(VERSION 3.20)
project(mocapz_fuzz LANGUAGES CXX)

if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "the fuzz targets need clang (libFuzzer): configure with CC=clang CXX=clang++")
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
# The flags below are the whole configuration: no Release/Debug defaults on top of them.
set(CMAKE_BUILD_TYPE "" CACHE STRING "" FORCE)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)

# The reader sources (a cache variable so a patched copy can be fuzzed: -DMOCAPZ_SRC=...).
set(MOCAPZ_SRC "${CMAKE_CURRENT_SOURCE_DIR}/../../src" CACHE PATH "The mocapz src/ folder to fuzz")
set(MOCAPZ_FUZZ_FLAGS
    -g -O1 -fno-omit-frame-pointer
    -fsanitize=fuzzer,address,undefined
    -fno-sanitize-recover=undefined)

# The readers (and what they need) once, instrumented, shared by the three targets.
add_library(mocapz_readers_fuzz OBJECT
    ${MOCAPZ_SRC}/mocap/error.cpp
    ${MOCAPZ_SRC}/mocap/text_reader.cpp
    ${MOCAPZ_SRC}/mocap/skeleton.cpp
    ${MOCAPZ_SRC}/mocap/rotation.cpp
    ${MOCAPZ_SRC}/mocap/asf.cpp
    ${MOCAPZ_SRC}/mocap/amc.cpp
    ${MOCAPZ_SRC}/mocap/bvh.cpp
    ${MOCAPZ_SRC}/mocap/fk.cpp)
target_include_directories(mocapz_readers_fuzz PUBLIC ${MOCAPZ_SRC})
target_link_libraries(mocapz_readers_fuzz PUBLIC Eigen3::Eigen)
# Only the targets get libFuzzer's main; the library gets the instrumentation without it.
target_compile_options(mocapz_readers_fuzz PRIVATE
    -g -O1 -fno-omit-frame-pointer
    -fsanitize=fuzzer-no-link,address,undefined
    -fno-sanitize-recover=undefined)

foreach(target fuzz_asf fuzz_amc fuzz_bvh)
  add_executable(${target} ${target}.cpp)
  target_link_libraries(${target} PRIVATE mocapz_readers_fuzz)
  target_compile_options(${target} PRIVATE ${MOCAPZ_FUZZ_FLAGS} -Wall -Wextra)
  target_link_options(${target} PRIVATE ${MOCAPZ_FUZZ_FLAGS})
endforeach()

# fuzz_config: the job settings (config file text and --set), nlohmann-json only.
find_package(nlohmann_json 3 REQUIRED)
set(MOCAPZ_ROOT "${MOCAPZ_SRC}/.." CACHE PATH "The mocapz project root (for pipeline/)")
add_executable(fuzz_config fuzz_config.cpp
    ${MOCAPZ_ROOT}/pipeline/job_config.cpp
    ${MOCAPZ_SRC}/codec/settings.cpp)
target_include_directories(fuzz_config PRIVATE ${MOCAPZ_SRC} ${MOCAPZ_ROOT})
target_link_libraries(fuzz_config PRIVATE nlohmann_json::nlohmann_json Eigen3::Eigen)
target_compile_options(fuzz_config PRIVATE ${MOCAPZ_FUZZ_FLAGS} -Wall -Wextra)
target_link_options(fuzz_config PRIVATE ${MOCAPZ_FUZZ_FLAGS})
