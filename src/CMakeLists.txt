# Data flows one way: mocap → codec → archive, with pipeline/ and cli/ on top.

# mocap: skeleton + motion model, readers/writers, forward kinematics. Depends on nothing above.
add_library(mocapz_mocap
  mocap/error.cpp
  mocap/text_reader.cpp
  mocap/number_writer.cpp
  mocap/simd_target.cpp
  mocap/skeleton.cpp
  mocap/rotation.cpp
  mocap/asf.cpp
  mocap/asf_tokens.cpp
  mocap/asf_writer.cpp
  mocap/amc.cpp
  mocap/bvh.cpp
  mocap/bvh_writer.cpp
  mocap/fk.cpp
  mocap/fk_lanes.cpp
  mocap/text_rounding.cpp
  mocap/channel_solver.cpp
  mocap/motion_io.cpp
  mocap/motion_bytes.cpp
  mocap/convert.cpp
  mocap/side_threads.cpp
)
# Public headers under <lib>/include/<lib>/ (included as "mocap/fk.hpp"); a library's private
# headers sit beside its sources and are included by bare name, so no other library can reach
# them (tests/layering checks it). docs/STRUCTURE.md.
target_include_directories(mocapz_mocap PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/mocap/include)
target_link_libraries(mocapz_mocap PUBLIC Eigen3::Eigen)
mocapz_precompile_headers(mocapz_mocap <Eigen/Core> <Eigen/Geometry>)
mocapz_no_precompiled_headers(mocap/error.cpp mocap/text_reader.cpp)

add_subdirectory(codec)  # mocapz_codec_core: K-means and PCA (BLAS/LAPACK)

# codec: markers, clips, Bezier, settings, entropy coding, fix-ups, encoder, decoder. Depends on mocap.
add_library(mocapz_codec
  codec/markers.cpp
  codec/markers_lanes.cpp
  codec/clips.cpp
  codec/bezier.cpp
  codec/error_metric.cpp
  codec/entropy.cpp
  codec/fixup_coding.cpp
  codec/rans.cpp
  codec/decimal.cpp
  codec/settings.cpp
  codec/model.cpp
  codec/fixups.cpp
  codec/basis_product.cpp
  codec/decoder.cpp
  codec/decoder_tracked.cpp
  codec/clip_stage.cpp
  codec/encoder.cpp
  codec/model_fit.cpp
  codec/component_choice.cpp
  codec/streams.cpp
  codec/basis_coding.cpp
  codec/spill.cpp
  codec/share.cpp
)
# The lane decoder's square roots: errno is never read, and without it each lane's root is one
# instruction (with it, a call into libm for every negative argument of an unselected branch).
set_source_files_properties(codec/markers_lanes.cpp PROPERTIES COMPILE_OPTIONS -fno-math-errno SKIP_PRECOMPILE_HEADERS ON)
target_include_directories(mocapz_codec PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/codec/include)
target_link_libraries(mocapz_codec PUBLIC mocapz_mocap mocapz_codec_core TBB::tbb)
mocapz_precompile_headers(mocapz_codec <Eigen/Core> <Eigen/Geometry>)
mocapz_no_precompiled_headers(codec/entropy.cpp codec/settings.cpp)

# archive: the HDF5 file (thin RAII over the C API), writer, random-access reader.
add_library(mocapz_archive
  archive/hdf5.cpp
  archive/archive.cpp
  archive/archive_reader.cpp
  archive/reader_codebook.cpp
  archive/hdf5_source.cpp
  archive/json_text.cpp
  archive/sha256.cpp
  archive/fingerprint.cpp
  archive/stored_name.cpp
)
# HDF5 is the archive's own business: its headers are visible only here.
target_include_directories(mocapz_archive PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/archive/include)
target_include_directories(mocapz_archive PRIVATE ${HDF5_INCLUDE_DIRS})
target_link_libraries(mocapz_archive PUBLIC mocapz_codec nlohmann_json::nlohmann_json PRIVATE ${MOCAPZ_HDF5_LINK})
mocapz_precompile_headers(mocapz_archive <nlohmann/json.hpp> <Eigen/Core> <Eigen/Geometry> <filesystem>)
mocapz_no_precompiled_headers(archive/hdf5.cpp archive/hdf5_source.cpp archive/sha256.cpp archive/stored_name.cpp)

add_executable(mocapz
  cli/main.cpp
  cli/heap.cpp
  cli/cmd_info.cpp
  cli/cmd_convert.cpp
  cli/cmd_compress.cpp
  cli/cmd_extract.cpp
  cli/cmd_verify.cpp
  cli/cmd_info_archive.cpp
  cli/cmd_sweep.cpp
  cli/cmd_view.cpp
  cli/view_page.cpp
  cli/progress.cpp
  cli/interrupt.cpp
  cli/motion_output.cpp
  cli/output_folder.cpp
  cli/version.cpp
  cli/threads.cpp
  cli/tbb_on_demand.cpp
)
target_link_libraries(mocapz PRIVATE mocapz_pipeline mocapz_archive mocapz_mocap CLI11::CLI11 nlohmann_json::nlohmann_json TBB::tbb)
# TBB opened at first use (cli/tbb_on_demand.cpp defines the entry points the program calls):
# with --as-needed the linker leaves libtbb out of the libraries every start loads. The
# library's path as the loader would find it (its soname in its folder), opened as it is.
target_link_options(mocapz PRIVATE LINKER:--as-needed)
target_compile_definitions(mocapz PRIVATE MOCAPZ_TBB_LIBRARY="$<TARGET_SONAME_FILE:TBB::tbb>")
if(MOCAPZ_MPI)
  target_link_libraries(mocapz PRIVATE mocapz_mpi)
endif()
# CLI11 2.1 is header-only (Debian ships no precompiled mode): every source that includes
# it compiles its validators, formatter and config parser anew, ≈ 8 s at -O3 and 24 s under
# ASan per source before any of its own code. The ten sources that include it (through
# cli/commands.hpp) are compiled as two unity sources instead of ten.
# -DMOCAPZ_UNITY_CLI=OFF compiles them one by one (and so checks each one's #includes).
option(MOCAPZ_UNITY_CLI "Compile the CLI11 sources of mocapz as two unity sources" ON)
if(MOCAPZ_UNITY_CLI)
  set_target_properties(mocapz PROPERTIES UNITY_BUILD ON UNITY_BUILD_MODE GROUP)
  set_source_files_properties(cli/main.cpp cli/cmd_info.cpp cli/cmd_info_archive.cpp cli/cmd_convert.cpp
                              cli/threads.cpp PROPERTIES UNITY_GROUP cli_a)
  set_source_files_properties(cli/cmd_compress.cpp cli/cmd_extract.cpp cli/cmd_verify.cpp cli/cmd_sweep.cpp
                              cli/cmd_view.cpp cli/version.cpp PROPERTIES UNITY_GROUP cli_b)
endif()
# `mocapz --version` says how HDF5 and OpenBLAS are linked (cli/version.cpp).
if(MOCAPZ_STATIC_LIBS)
  target_compile_definitions(mocapz PRIVATE MOCAPZ_STATIC_LIBS=1)
else()
  target_compile_definitions(mocapz PRIVATE MOCAPZ_STATIC_LIBS=0)
endif()

# The viewer page of `mocapz view` (src/viewer, docs/VIEWER.md): three.js and the viewer,
# installed from the npm registry and bundled by esbuild into one script at build time, then
# linked into the program (.incbin): the page it writes fetches nothing. Without node and
# npm (or in the sanitizer build) the program is built without it and says so.
option(MOCAPZ_VIEWER "Build the viewer page into mocapz view (needs node and npm)" ON)
find_program(MOCAPZ_NPM npm)
find_program(MOCAPZ_NODE node)
set(viewer_dir ${CMAKE_BINARY_DIR}/viewer)
if(MOCAPZ_VIEWER AND MOCAPZ_NPM AND MOCAPZ_NODE AND NOT MOCAPZ_SANITIZE)
  file(GLOB viewer_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/viewer/*.js ${CMAKE_CURRENT_SOURCE_DIR}/viewer/*.html
       ${CMAKE_CURRENT_SOURCE_DIR}/viewer/*.json ${CMAKE_CURRENT_SOURCE_DIR}/viewer/build.sh)
  set(viewer_template ${viewer_dir}/page.html)
  set(viewer_bundle ${viewer_dir}/viewer.bundle.js)
  add_custom_command(OUTPUT ${viewer_template} ${viewer_bundle}
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/viewer/build.sh ${CMAKE_CURRENT_SOURCE_DIR}/viewer ${viewer_dir}
    DEPENDS ${viewer_sources} COMMENT "Bundling the viewer page (npm ci, esbuild)" VERBATIM)
  set(MOCAPZ_HAS_VIEWER ON PARENT_SCOPE)
else()
  file(WRITE ${viewer_dir}/none "")
  set(viewer_template ${viewer_dir}/none)
  set(viewer_bundle ${viewer_dir}/none)
  set(MOCAPZ_HAS_VIEWER OFF PARENT_SCOPE)
endif()
configure_file(cli/viewer_assets.cpp.in ${viewer_dir}/viewer_assets.cpp @ONLY)
target_sources(mocapz PRIVATE ${viewer_dir}/viewer_assets.cpp ${viewer_template} ${viewer_bundle})
set_source_files_properties(${viewer_dir}/viewer_assets.cpp PROPERTIES
  OBJECT_DEPENDS "${viewer_template};${viewer_bundle}" SKIP_PRECOMPILE_HEADERS ON SKIP_UNITY_BUILD_INCLUSION ON)
