cmake_minimum_required(VERSION 3.20)
# The version lives in src/archive/include/archive/version.hpp (archives and --version print it).
file(STRINGS src/archive/include/archive/version.hpp mocapz_version_line REGEX "kVersion = \"[0-9.]+\"")
string(REGEX REPLACE ".*\"([0-9.]+)\".*" "\\1" mocapz_version "${mocapz_version_line}")
project(mocapz VERSION ${mocapz_version} LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(MOCAPZ_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(MOCAPZ_WERROR "Treat warnings as errors" OFF)
option(MOCAPZ_BUILD_TESTS "Build the test suite" ON)
# The benchmarks (bench/): the release build always builds them so they cannot rot; the
# sanitizer test run (scripts/test.sh --sanitize) leaves them out, it never runs them.
option(MOCAPZ_BUILD_BENCH "Build the benchmarks" ON)
# `mpirun -np N mocapz compress …` (docs/PIPELINE.md "Across machines"): Open MPI from Debian
# (libopenmpi-dev, openmpi-bin). Off by default: the serial program links no MPI.
option(MOCAPZ_MPI "Build compress for MPI jobs across processes and machines" OFF)

add_compile_options(-Wall -Wextra -Wpedantic)
# No fused multiply-add contraction: the decoder of format 3 promises the same bits on every
# machine and instruction set (docs/FORMAT.md).
add_compile_options(-ffp-contract=off)
if(MOCAPZ_WERROR)
  add_compile_options(-Werror)
endif()
if(MOCAPZ_SANITIZE)
  # vptr is off: oneTBB's flow graph destroys a task before its deallocation downcast, which
  # UBSan's vptr check reports in TBB's own header (_flow_graph_impl.h:368), not in our code.
  add_compile_options(-fsanitize=address,undefined -fno-sanitize=vptr -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(TBB REQUIRED)
# HDF5 linked statically: Debian's shared libhdf5 pulls in curl, TLS, Kerberos and LDAP (for
# its S3 and HDFS drivers), ≈ 20 ms of loading and relocation at every start (measured:
# `mocapz --help` 30 → 16 ms) — more than a one-clip `mocapz extract` needs for its work.
# --as-needed drops the libraries FindHDF5 lists for those drivers, which the archive never uses.
option(MOCAPZ_STATIC_LIBS "Link HDF5 (and its zlib and szip) statically (faster start)" ON)
if(MOCAPZ_STATIC_LIBS)
  set(HDF5_USE_STATIC_LIBRARIES ON)
  add_link_options(-Wl,--as-needed)
endif()
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
# OpenBLAS (BLAS and LAPACK) is not linked: the codec opens this shared library the first
# time the encoder needs it, so commands that only decode never load it (src/codec/openblas.cpp).
# The pthread build: calls from several threads at once are safe (the serial build's are not:
# archives differed in 12 of 120 runs at 2 threads). Its runtime package (libopenblas0-pthread)
# is what a machine running mocapz compress needs.
find_library(OPENBLAS_RUNTIME_LIBRARY NAMES libopenblas.so.0 REQUIRED
             HINTS /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/openblas-pthread NO_DEFAULT_PATH)
set(MOCAPZ_HDF5_LINK ${HDF5_C_LIBRARIES})
if(MOCAPZ_STATIC_LIBS)
  # HDF5's zlib and szip (libaec) statically too: every shared library the program loads
  # costs its start ≈ 0.1–0.3 ms on the VMs measured (docs/PIPELINE.md "Process start").
  set(MOCAPZ_HDF5_LINK "")
  foreach(lib IN LISTS HDF5_C_LIBRARIES)
    string(REGEX REPLACE "\\.so$" ".a" lib_static "${lib}")
    get_filename_component(lib_dir "${lib}" DIRECTORY)
    if(lib MATCHES "/libz\\.so$" AND EXISTS "${lib_static}")
      set(lib "${lib_static}")
    elseif(lib MATCHES "/libsz\\.so$" AND EXISTS "${lib_static}" AND EXISTS "${lib_dir}/libaec.a")
      set(lib "${lib_static};${lib_dir}/libaec.a")
    endif()
    list(APPEND MOCAPZ_HDF5_LINK ${lib})
  endforeach()
endif()

# Precompiled headers: the third-party headers most sources of a target include (Eigen,
# nlohmann-json, GoogleTest, HDF5) parsed once per target instead of once per source, with
# each target's own list (mocapz_precompile_headers); a source that includes none of them is
# left out (mocapz_no_precompiled_headers), since loading a header it does not need costs
# time too. Every source keeps its own #includes: -DMOCAPZ_PCH=OFF builds without (and so
# checks that they suffice), as the fuzz build (tests/fuzz) always does.
option(MOCAPZ_PCH "Precompile the heavy third-party headers" ON)
function(mocapz_precompile_headers target)
  if(MOCAPZ_PCH)
    target_precompile_headers(${target} PRIVATE ${ARGN})
  endif()
endfunction()
function(mocapz_no_precompiled_headers)
  set_source_files_properties(${ARGN} PROPERTIES SKIP_PRECOMPILE_HEADERS ON)
endfunction()

# The Python module (src/python, docs/PYTHON.md) needs pybind11 (Debian: pybind11-dev) and
# links the libraries into a shared object, so they are compiled position-independent;
# -fno-semantic-interposition keeps their calls as direct (and inlinable) as in the program.
# Not in the sanitizer build: an ASan module needs its runtime preloaded into the interpreter.
option(MOCAPZ_PYTHON "Build the mocapz Python module" ON)
if(MOCAPZ_PYTHON AND NOT MOCAPZ_SANITIZE)
  if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python_EXECUTABLE /usr/bin/python3)  # Debian's, whose pybind11 and numpy these are
  endif()
  set(PYBIND11_FINDPYTHON ON)
  find_package(Python 3 COMPONENTS Interpreter Development.Module)
  find_package(pybind11 CONFIG)
  if(pybind11_FOUND AND Python_FOUND)
    set(CMAKE_POSITION_INDEPENDENT_CODE ON)
    add_compile_options(-fno-semantic-interposition)
    if(MOCAPZ_STATIC_LIBS)
      # Debian's libhdf5.a is not position-independent: a target with the property
      # MOCAPZ_SHARED_DEPS (the module) links the shared HDF5 instead.
      list(GET HDF5_C_LIBRARIES 0 hdf5_static)
      get_filename_component(hdf5_dir "${hdf5_static}" DIRECTORY)
      find_library(HDF5_SHARED_LIBRARY NAMES libhdf5.so HINTS ${hdf5_dir} NO_DEFAULT_PATH REQUIRED)
      set(shared "$<BOOL:$<TARGET_PROPERTY:MOCAPZ_SHARED_DEPS>>")
      string(REPLACE ";" "$<SEMICOLON>" hdf5_static "${MOCAPZ_HDF5_LINK}")
      set(MOCAPZ_HDF5_LINK "$<IF:${shared},${HDF5_SHARED_LIBRARY},${hdf5_static}>")
    endif()
  else()
    message(WARNING "pybind11 or Python development files not found: the Python module is not built")
    set(MOCAPZ_PYTHON OFF)
  endif()
else()
  set(MOCAPZ_PYTHON OFF)
endif()

# Where the shared CMU data lives (tests and benchmarks read it in place).
set(MOCAPZ_SHARED_DATA "${CMAKE_SOURCE_DIR}/../shared/data" CACHE PATH "Folder with the shared CMU motions")

add_subdirectory(src)
add_subdirectory(pipeline)
if(MOCAPZ_PYTHON)
  add_subdirectory(src/python)
endif()
if(MOCAPZ_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(MOCAPZ_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
