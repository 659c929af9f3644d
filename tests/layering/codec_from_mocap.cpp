// Must not compile: mocap/ is below codec/ and cannot include it.
#include "codec/model.hpp"
