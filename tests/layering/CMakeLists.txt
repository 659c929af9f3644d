# The include rules of docs/STRUCTURE.md as tests. Each probe is one source compiled as part
# of a library's consumers (linked to that library only); a probe that breaks a rule must fail
# to compile *because of the include* (the test looks for the compiler's "not found"), and
# the control probe, which includes only public headers, must build.
set(layering_probes
  #  probe                     linked to        header it must not reach
  "public_headers             mocapz_pipeline  -"
  "private_header_of_mocap    mocapz_codec     mocap/asf_tokens.hpp"
  "private_header_of_archive  mocapz_pipeline  archive/hdf5.hpp"
  "hdf5_outside_archive       mocapz_pipeline  hdf5.h"
  "codec_from_mocap           mocapz_mocap     codec/model.hpp"
  "pipeline_from_codec        mocapz_codec     pipeline/sweep.hpp")
foreach(row IN LISTS layering_probes)
  string(REGEX REPLACE " +" ";" row "${row}")
  list(GET row 0 probe)
  list(GET row 1 library)
  list(GET row 2 header)
  add_library(layering_${probe} OBJECT EXCLUDE_FROM_ALL ${probe}.cpp)
  target_link_libraries(layering_${probe} PRIVATE ${library})
  add_test(NAME layering.${probe} COMMAND ${CMAKE_COMMAND} --build ${CMAKE_BINARY_DIR} --target layering_${probe})
  # One build tool at a time in the build tree.
  set_tests_properties(layering.${probe} PROPERTIES RESOURCE_LOCK build_tree)
  if(NOT header STREQUAL "-")
    string(REPLACE "." "\\." pattern "${header}")
    # GCC: "fatal error: x.hpp: No such file or directory"; clang: "'x.hpp' file not found".
    set_tests_properties(layering.${probe} PROPERTIES
      PASS_REGULAR_EXPRESSION "${pattern}: No such file|'${pattern}' file not found")
  endif()
endforeach()

# No function of src/ or pipeline/ over 100 lines (docs/STRUCTURE.md "Function length").
find_package(Python3 COMPONENTS Interpreter QUIET)
if(Python3_Interpreter_FOUND)
  add_test(NAME layering.function_lengths
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_SOURCE_DIR}/scripts/function_lengths.py 100)
endif()
