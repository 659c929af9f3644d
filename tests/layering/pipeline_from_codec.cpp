// Must not compile: codec/ is below pipeline/ and cannot include it.
#include "pipeline/sweep.hpp"
