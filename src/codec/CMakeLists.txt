# codec core: global K-means and per-cluster PCA over clip vectors (docs/METHOD.md §4.4, §4.5).
# Needs (found by the parent): Eigen3, TBB, OPENBLAS_RUNTIME_LIBRARY (opened at first use).
add_library(mocapz_codec_core STATIC
  clip_rows.cpp
  kmeans.cpp
  openblas.cpp
  pca.cpp
)
# Its headers (kmeans.hpp, pca.hpp) are private to src/codec/: the codec includes them by bare name.
target_include_directories(mocapz_codec_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)  # codec/clip_rows.hpp
target_link_libraries(mocapz_codec_core PUBLIC
  mocapz_mocap  # its error types (mocap/error.hpp)
  Eigen3::Eigen TBB::tbb ${CMAKE_DL_LIBS})
# The library's path, opened as it is (never searched for).
set_property(SOURCE openblas.cpp APPEND PROPERTY COMPILE_DEFINITIONS MOCAPZ_OPENBLAS_LIBRARY="${OPENBLAS_RUNTIME_LIBRARY}")
