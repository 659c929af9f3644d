// placeholder: being written
#include "mocap/skeleton.hpp"
