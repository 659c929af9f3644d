// SHA-256 (FIPS 180-4) of input files, recorded in the manifest so every input is accounted
// for and can be matched later.
#pragma once
#include <string>
#include <string_view>

namespace mocapz::archive {

// Lower-case hex. With the x86 SHA extensions where the CPU has them; `portable` forces the
// plain code (tests compare the two).
std::string sha256_hex(std::string_view data);
std::string sha256_hex(std::string_view data, bool portable);

}  // namespace mocapz::archive
