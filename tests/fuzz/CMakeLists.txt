# libFuzzer targets (STYLE.md practice 8): the ASF, AMC and BVH readers (fuzz_asf, fuzz_amc,
# fuzz_bvh), the job settings (fuzz_config), the archive reader with what info/verify/extract
# do (fuzz_archive, on mutations of seed_archive.mcz.h5) and one motion's stream through the
# stream reader and the decoder (fuzz_stream).
# A standalone project, independent of the main build: it compiles the sources straight
# from ../../src (and ../../pipeline) with clang's libFuzzer + ASan + UBSan.
#
#   CC=clang CXX=clang++ cmake -S tests/fuzz -B build-fuzz -G Ninja
#   cmake --build build-fuzz -j2
#   build-fuzz/fuzz_asf tests/fuzz/corpus/asf -dict=tests/fuzz/asf.dict
#
# scripts/fuzz.sh does all of this (and runs every target for a given time).
cmake_minimum_required(VERSION 3.20)
project(mocapz_fuzz LANGUAGES C CXX)  # C: FindHDF5 probes with a C compiler

if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "the fuzz targets need clang (libFuzzer): configure with CC=clang CXX=clang++")
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
# The flags below are the whole configuration: no Release/Debug defaults on top of them.
set(CMAKE_BUILD_TYPE "" CACHE STRING "" FORCE)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(TBB REQUIRED)  # the decoder runs its clips and frame runs in parallel

# The reader sources (a cache variable so a patched copy can be fuzzed: -DMOCAPZ_SRC=...).
set(MOCAPZ_SRC "${CMAKE_CURRENT_SOURCE_DIR}/../../src" CACHE PATH "The mocapz src/ folder to fuzz")
set(MOCAPZ_ROOT "${MOCAPZ_SRC}/.." CACHE PATH "The mocapz project root (for pipeline/)")
# The sanitizers and optimisation of every instrumented part: ASan + UBSan at -O1 (what CI
# runs). A long local run may use a faster build (e.g. -DMOCAPZ_FUZZ_SANITIZERS=undefined
# -DMOCAPZ_FUZZ_OPT=-O2) and then replay its corpus through this one (docs/RELIABILITY.md).
set(MOCAPZ_FUZZ_SANITIZERS "address,undefined" CACHE STRING "sanitizers of the fuzz build (besides fuzzer)")
set(MOCAPZ_FUZZ_OPT "-O1" CACHE STRING "optimisation of the coverage-instrumented sources")
set(MOCAPZ_FUZZ_FLAGS
    -g ${MOCAPZ_FUZZ_OPT} -fno-omit-frame-pointer
    -fsanitize=fuzzer,${MOCAPZ_FUZZ_SANITIZERS}
    -fno-sanitize-recover=undefined)

# Every include root of the main build: the libraries' public headers, plus src/ for the
# private ones the targets reach on purpose ("archive/hdf5.hpp", "cli/output_folder.hpp").
set(MOCAPZ_INCLUDE_ROOTS ${MOCAPZ_SRC}/mocap/include ${MOCAPZ_SRC}/codec/include ${MOCAPZ_SRC}/archive/include
    ${MOCAPZ_ROOT}/pipeline/include ${MOCAPZ_SRC})
# The source groups, each listed once.
set(MOCAPZ_TEXT_SOURCES  # the readers and writers of ASF, AMC and BVH text
    ${MOCAPZ_SRC}/mocap/error.cpp
    ${MOCAPZ_SRC}/mocap/text_reader.cpp
    ${MOCAPZ_SRC}/mocap/number_writer.cpp
    ${MOCAPZ_SRC}/mocap/simd_target.cpp
    ${MOCAPZ_SRC}/mocap/skeleton.cpp
    ${MOCAPZ_SRC}/mocap/asf.cpp
    ${MOCAPZ_SRC}/mocap/asf_tokens.cpp
    ${MOCAPZ_SRC}/mocap/asf_writer.cpp
    ${MOCAPZ_SRC}/mocap/amc.cpp
    ${MOCAPZ_SRC}/mocap/bvh.cpp
    ${MOCAPZ_SRC}/mocap/bvh_writer.cpp
    ${MOCAPZ_SRC}/mocap/side_threads.cpp)
set(MOCAPZ_GEOMETRY_SOURCES  # per-frame geometry: Eigen code that branches on no file data
    ${MOCAPZ_SRC}/mocap/rotation.cpp
    ${MOCAPZ_SRC}/mocap/fk.cpp
    ${MOCAPZ_SRC}/mocap/fk_lanes.cpp
    ${MOCAPZ_SRC}/mocap/channel_solver.cpp
    ${MOCAPZ_SRC}/mocap/convert.cpp
    ${MOCAPZ_SRC}/codec/markers.cpp
    ${MOCAPZ_SRC}/codec/markers_lanes.cpp
    ${MOCAPZ_SRC}/codec/clips.cpp
    ${MOCAPZ_SRC}/codec/bezier.cpp
    ${MOCAPZ_SRC}/codec/error_metric.cpp)

# The readers (and what they need) once, instrumented, shared by the three targets.
add_library(mocapz_readers_fuzz OBJECT ${MOCAPZ_TEXT_SOURCES}
    ${MOCAPZ_SRC}/mocap/rotation.cpp
    ${MOCAPZ_SRC}/mocap/fk.cpp)
target_include_directories(mocapz_readers_fuzz PUBLIC ${MOCAPZ_INCLUDE_ROOTS})
target_link_libraries(mocapz_readers_fuzz PUBLIC Eigen3::Eigen)
# Only the targets get libFuzzer's main; the library gets the instrumentation without it.
target_compile_options(mocapz_readers_fuzz PRIVATE
    -g ${MOCAPZ_FUZZ_OPT} -fno-omit-frame-pointer
    -fsanitize=fuzzer-no-link,${MOCAPZ_FUZZ_SANITIZERS}
    -fno-sanitize-recover=undefined)

foreach(target fuzz_asf fuzz_amc fuzz_bvh)
  add_executable(${target} ${target}.cpp)
  target_link_libraries(${target} PRIVATE mocapz_readers_fuzz)
  target_compile_options(${target} PRIVATE ${MOCAPZ_FUZZ_FLAGS} -Wall -Wextra)
  target_link_options(${target} PRIVATE ${MOCAPZ_FUZZ_FLAGS})
endforeach()

# fuzz_config: the job settings (config file text and --set), nlohmann-json only.
find_package(nlohmann_json 3 REQUIRED)
add_executable(fuzz_config fuzz_config.cpp
    ${MOCAPZ_ROOT}/pipeline/job_config.cpp
    ${MOCAPZ_SRC}/codec/settings.cpp)
target_include_directories(fuzz_config PRIVATE ${MOCAPZ_INCLUDE_ROOTS})
target_link_libraries(fuzz_config PRIVATE nlohmann_json::nlohmann_json Eigen3::Eigen)
target_compile_options(fuzz_config PRIVATE ${MOCAPZ_FUZZ_FLAGS} -Wall -Wextra)
target_link_options(fuzz_config PRIVATE ${MOCAPZ_FUZZ_FLAGS})

# fuzz_archive: the archive reader, the stream decoder and the writers extract uses, on
# structured mutations of a real small archive (seed_archive.mcz.h5) held in memory;
# fuzz_archive_hdf5: the same mutations of real HDF5 files. Need HDF5 (C).
# Its sources in two groups: the code that reads and checks what the file says gets
# libFuzzer's coverage instrumentation (and ASan + UBSan); the per-frame geometry (FK,
# rotation fits, Bezier, the decoder's matrix products: Eigen code that branches on no
# file data) gets ASan + UBSan at -O2 without coverage, else it is 90% of the run time.
find_package(HDF5 REQUIRED COMPONENTS C)
add_library(mocapz_archive_fuzz OBJECT ${MOCAPZ_TEXT_SOURCES}
    ${MOCAPZ_SRC}/mocap/motion_io.cpp
    ${MOCAPZ_SRC}/codec/entropy.cpp
    ${MOCAPZ_SRC}/codec/fixup_coding.cpp
    ${MOCAPZ_SRC}/codec/rans.cpp
    ${MOCAPZ_SRC}/codec/settings.cpp
    ${MOCAPZ_SRC}/codec/model.cpp
    ${MOCAPZ_SRC}/codec/fixups.cpp
    ${MOCAPZ_SRC}/codec/streams.cpp
    ${MOCAPZ_SRC}/codec/decimal.cpp
    ${MOCAPZ_SRC}/codec/basis_coding.cpp
    ${MOCAPZ_SRC}/codec/spill.cpp
    ${MOCAPZ_SRC}/codec/clip_rows.cpp
    ${MOCAPZ_SRC}/archive/hdf5.cpp
    ${MOCAPZ_SRC}/archive/archive.cpp
    ${MOCAPZ_SRC}/archive/archive_reader.cpp
    ${MOCAPZ_SRC}/archive/reader_codebook.cpp
    ${MOCAPZ_SRC}/archive/hdf5_source.cpp
    ${MOCAPZ_SRC}/archive/json_text.cpp
    ${MOCAPZ_SRC}/archive/stored_name.cpp
    ${MOCAPZ_SRC}/cli/output_folder.cpp)
target_compile_options(mocapz_archive_fuzz PRIVATE
    -g ${MOCAPZ_FUZZ_OPT} -fno-omit-frame-pointer
    -fsanitize=fuzzer-no-link,${MOCAPZ_FUZZ_SANITIZERS}
    -fno-sanitize-recover=undefined)
# The decoder: format 3's (decoder.cpp with its integer basis product) and formats 1–2's.
set(MOCAPZ_DECODER_SOURCES ${MOCAPZ_SRC}/codec/decoder.cpp ${MOCAPZ_SRC}/codec/decoder_tracked.cpp
    ${MOCAPZ_SRC}/codec/basis_product.cpp)
add_library(mocapz_archive_math_fuzz OBJECT ${MOCAPZ_GEOMETRY_SOURCES} ${MOCAPZ_DECODER_SOURCES})
target_compile_options(mocapz_archive_math_fuzz PRIVATE
    -g -O2 -fno-omit-frame-pointer
    -fsanitize=${MOCAPZ_FUZZ_SANITIZERS}
    -fno-sanitize-recover=undefined)
foreach(lib mocapz_archive_fuzz mocapz_archive_math_fuzz)
  target_include_directories(${lib} PUBLIC ${MOCAPZ_INCLUDE_ROOTS} ${HDF5_INCLUDE_DIRS})
  target_link_libraries(${lib} PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json ${HDF5_C_LIBRARIES} TBB::tbb)
endforeach()
# fuzz_stream: one motion's stream bytes through the stream reader and the decoder, with the
# seed archive's codebooks (read once at start): no HDF5 per input. Its skeletons are the
# seed's, never the input's, so the geometry that only walks a skeleton (FK, rotations, the
# marker layout's fits) is built without sanitizers here (-O2): the decoder, which indexes
# by what the stream says, keeps ASan + UBSan.
add_library(mocapz_stream_geometry_fuzz OBJECT ${MOCAPZ_GEOMETRY_SOURCES})
target_compile_options(mocapz_stream_geometry_fuzz PRIVATE -g -O2)
add_library(mocapz_stream_decoder_fuzz OBJECT ${MOCAPZ_DECODER_SOURCES})
target_compile_options(mocapz_stream_decoder_fuzz PRIVATE
    -g -O2 -fno-omit-frame-pointer -fsanitize=${MOCAPZ_FUZZ_SANITIZERS} -fno-sanitize-recover=undefined)
foreach(lib mocapz_stream_geometry_fuzz mocapz_stream_decoder_fuzz)
  target_include_directories(${lib} PUBLIC ${MOCAPZ_INCLUDE_ROOTS} ${HDF5_INCLUDE_DIRS})
  target_link_libraries(${lib} PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json ${HDF5_C_LIBRARIES} TBB::tbb)
endforeach()

add_executable(fuzz_archive fuzz_archive.cpp memory_source.cpp)
target_link_libraries(fuzz_archive PRIVATE mocapz_archive_fuzz mocapz_archive_math_fuzz)
add_executable(fuzz_archive_hdf5 fuzz_archive_hdf5.cpp)
target_link_libraries(fuzz_archive_hdf5 PRIVATE mocapz_archive_fuzz mocapz_archive_math_fuzz)
add_executable(fuzz_stream fuzz_stream.cpp)
target_link_libraries(fuzz_stream PRIVATE mocapz_archive_fuzz mocapz_stream_geometry_fuzz mocapz_stream_decoder_fuzz)
foreach(target fuzz_archive fuzz_archive_hdf5 fuzz_stream)
  target_compile_definitions(${target} PRIVATE
      MOCAPZ_FUZZ_SEED_ARCHIVE="${CMAKE_CURRENT_SOURCE_DIR}/seed_archive.mcz.h5")
  target_compile_options(${target} PRIVATE ${MOCAPZ_FUZZ_FLAGS} -Wall -Wextra)
  target_link_options(${target} PRIVATE ${MOCAPZ_FUZZ_FLAGS})
endforeach()
