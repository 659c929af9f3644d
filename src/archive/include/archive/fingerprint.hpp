// A fast 128-bit fingerprint of a file's bytes (xxHash64's round, four lanes, two seeds),
// for one question only: is the file the job reads again the one it first read? SHA-256
// (sha256.hpp) stays what the manifest records; hashing every input twice with it was 13 % of
// a compress. Not stored anywhere, so the function may change freely.
#pragma once
#include <array>
#include <cstdint>
#include <string_view>

namespace mocapz::archive {

using Fingerprint = std::array<std::uint64_t, 2>;
Fingerprint fingerprint(std::string_view data);

}  // namespace mocapz::archive
