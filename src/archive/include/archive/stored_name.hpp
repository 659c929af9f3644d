// Names stored in an archive that become file names on output (a motion's name is its
// path under `extract --all -o DIR/`). Archives come from others (docs/SECURITY.md): such a
// name is data, and must not be able to point anywhere but inside the output folder.
#pragma once
#include <cstddef>
#include <string>
#include <string_view>

namespace mocapz::archive {

// Bounds of a stored name: well inside PATH_MAX (4096) and NAME_MAX (255) with room for the
// extension extract adds (".amc", ".bvh", ".asf").
constexpr std::size_t kMaxStoredNameBytes = 4096;
constexpr std::size_t kMaxStoredNameComponentBytes = 250;

// Empty if `name` may be used as a relative path inside an output folder, else the rule it
// breaks, in words. The rule: not empty, at most kMaxStoredNameBytes; no NUL or other control
// byte (< 0x20, 0x7f); no backslash; not absolute (no leading '/'); no drive letter ("C:");
// components separated by '/', none empty, '.' or '..', each at most
// kMaxStoredNameComponentBytes. Bytes >= 0x80 are allowed as they are (names need not be
// UTF-8: they are the input's file names, byte for byte).
std::string stored_name_problem(std::string_view name);

// `name` for an error message: control bytes, backslashes and bytes >= 0x80 as \xNN (a name
// cannot rewrite the terminal), cut after 64 bytes with its length.
std::string printable_name(std::string_view name);

}  // namespace mocapz::archive
