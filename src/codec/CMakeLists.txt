# codec core: global K-means and per-cluster PCA over clip vectors (docs/METHOD.md §4.4, §4.5).
# Needs (found by the parent): Eigen3, TBB, LAPACKE_INCLUDE_DIR, MOCAPZ_LAPACK_LINK (BLAS, LAPACK, LAPACKE).
add_library(mocapz_codec_core STATIC
  blas_threads.cpp
  clip_rows.cpp
  kmeans.cpp
  pca.cpp
)
# Its headers (kmeans.hpp, pca.hpp) are private to src/codec/: the codec includes them by bare name.
target_include_directories(mocapz_codec_core PRIVATE ${LAPACKE_INCLUDE_DIR})
target_include_directories(mocapz_codec_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)  # codec/clip_rows.hpp
target_link_libraries(mocapz_codec_core PUBLIC
  mocapz_mocap  # its error types (mocap/error.hpp)
  Eigen3::Eigen TBB::tbb ${MOCAPZ_LAPACK_LINK})
