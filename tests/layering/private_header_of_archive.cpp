// Must not compile: the HDF5 wrapper is private to src/archive/.
#include "archive/hdf5.hpp"
