// Acclaim ASF skeleton reader and writer (CMU conventions, docs/METHOD.md §2.2, §3.2).
#pragma once
#include <string>
#include <string_view>

#include "mocap/skeleton.hpp"

namespace mocapz {

// Parses ASF text. Strict: any malformed input throws InputError naming path, line, column,
// what was expected and what was found. bones[0] is "root"; the rest follow in an order
// where parents precede children (the `:bonedata` order when it already is one).
Skeleton parse_asf(std::string_view text, const std::string& path);
Skeleton read_asf(const std::string& path);

// Writes ASF text that parse_asf reads back to an equal skeleton.
std::string write_asf(const Skeleton& skeleton);

}  // namespace mocapz
