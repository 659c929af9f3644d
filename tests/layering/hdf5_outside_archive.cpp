// Must not compile: HDF5's headers are visible only inside src/archive/.
#include <hdf5.h>
