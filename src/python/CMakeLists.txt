# The `mocapz` Python module (docs/PYTHON.md): pybind11 over the same libraries as the CLI,
# built into ${CMAKE_BINARY_DIR}/python (PYTHONPATH=build/python) and installed into the
# interpreter's site-packages.
pybind11_add_module(mocapz_python module.cpp arrays.cpp motion.cpp archive.cpp compress.cpp)
set_target_properties(mocapz_python PROPERTIES OUTPUT_NAME mocapz LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python
                      MOCAPZ_SHARED_DEPS ON)
target_link_libraries(mocapz_python PRIVATE mocapz_pipeline)
# The static HDF5 and OpenBLAS inside stay private to the module: h5py, numpy or another
# module may load their own in the same process.
target_link_options(mocapz_python PRIVATE -Wl,--exclude-libs,ALL)
set(MOCAPZ_PYTHON_INSTALL_DIR "${Python_SITEARCH}" CACHE PATH "Where `cmake --install` puts the mocapz Python module")
install(TARGETS mocapz_python LIBRARY DESTINATION ${MOCAPZ_PYTHON_INSTALL_DIR})
