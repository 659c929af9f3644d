// SHA-256 (FIPS 180-4) of input files, recorded in the manifest so every input is accounted
// for and can be matched later.
#pragma once
#include <string>
#include <string_view>

namespace mocapz::archive {

std::string sha256_hex(std::string_view data);

}  // namespace mocapz::archive
