// Must not compile: the ASF tokenizer is private to src/mocap/.
#include "mocap/asf_tokens.hpp"
