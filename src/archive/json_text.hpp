// Text from input files in JSON, byte-exact. Names, paths, header lines and comments come
// from the user's files and are not always UTF-8 (a Latin-1 'ü' in a Windows path of an AMC
// header), but JSON text must be. A string that is valid UTF-8 is stored as itself; any other
// becomes {"bytes_hex": "<its bytes in hex>"} — reversible, never a lossy replacement, so
// writing the manifest cannot fail on what the inputs hold (docs/FORMAT.md).
#pragma once
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

namespace mocapz::archive {

bool is_valid_utf8(std::string_view text);
nlohmann::json json_text(const std::string& text);
// The inverse of json_text; throws ArchiveError on anything else (it reads archives).
std::string text_from_json(const nlohmann::json& value);
// Every string value (and key) of `value` through json_text, so that dump() cannot throw.
nlohmann::json json_safe(const nlohmann::json& value);

}  // namespace mocapz::archive
