add_executable(bench_parse bench_parse.cpp)
target_link_libraries(bench_parse PRIVATE mocapz_mocap)

add_executable(bench_codec bench_codec.cpp)
target_link_libraries(bench_codec PRIVATE mocapz_pipeline mocapz_archive TBB::tbb)

add_executable(bench_speed bench_speed.cpp ${CMAKE_SOURCE_DIR}/src/cli/heap.cpp)  # the command's heap set-up
target_link_libraries(bench_speed PRIVATE mocapz_pipeline mocapz_archive TBB::tbb)
target_include_directories(bench_speed PRIVATE ${CMAKE_SOURCE_DIR}/src)

add_executable(bench_decode bench_decode.cpp ${CMAKE_SOURCE_DIR}/src/cli/heap.cpp)
target_link_libraries(bench_decode PRIVATE mocapz_archive TBB::tbb)
target_include_directories(bench_decode PRIVATE ${CMAKE_SOURCE_DIR}/src)  # times the private fix-up stage

# The layouts of other exporters (tests/bvh_layouts.cpp makes them from a shared BVH).
add_executable(bench_layouts bench_layouts.cpp ${CMAKE_SOURCE_DIR}/tests/bvh_layouts.cpp ${CMAKE_SOURCE_DIR}/tests/asf_layouts.cpp)
target_include_directories(bench_layouts PRIVATE ${CMAKE_SOURCE_DIR}/tests)
target_link_libraries(bench_layouts PRIVATE mocapz_pipeline mocapz_archive TBB::tbb)
