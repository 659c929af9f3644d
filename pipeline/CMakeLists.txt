# The database job: a oneTBB flow graph over the codec's stages, then the archive writer.
add_library(mocapz_pipeline database_job.cpp input_exchange.cpp job_config.cpp sweep_plan.cpp sweep.cpp sweep_results.cpp svg_plot.cpp)
target_include_directories(mocapz_pipeline PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(mocapz_pipeline PUBLIC mocapz_archive mocapz_codec TBB::tbb)
mocapz_precompile_headers(mocapz_pipeline <nlohmann/json.hpp> <Eigen/Core> <Eigen/Geometry> <filesystem>)
mocapz_no_precompiled_headers(svg_plot.cpp)

# The MPI job (pipeline/mpi_job.hpp): only the program links it and MPI.
if(MOCAPZ_MPI)
  find_package(MPI REQUIRED COMPONENTS C)
  add_library(mocapz_mpi mpi_job.cpp)
  target_link_libraries(mocapz_mpi PUBLIC mocapz_pipeline MPI::MPI_C)
  target_compile_definitions(mocapz_mpi PUBLIC MOCAPZ_MPI)
  # MPI's C interface only (not the C++ bindings, which Open MPI and MPICH leave to a library).
  target_compile_definitions(mocapz_mpi PRIVATE OMPI_SKIP_MPICXX MPICH_SKIP_MPICXX)
endif()
