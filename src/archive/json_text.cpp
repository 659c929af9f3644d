#include "json_text.hpp"

#include <cstdint>
#include <stdexcept>

#include "archive/archive_error.hpp"

namespace mocapz::archive {

bool is_valid_utf8(std::string_view s) {
  std::size_t i = 0;
  while (i < s.size()) {
    const unsigned char c = static_cast<unsigned char>(s[i]);
    int extra = 0;
    std::uint32_t code = 0;
    if (c < 0x80) {
      ++i;
      continue;
    } else if (c >= 0xC2 && c <= 0xDF) {
      extra = 1, code = c & 0x1F;
    } else if (c >= 0xE0 && c <= 0xEF) {
      extra = 2, code = c & 0x0F;
    } else if (c >= 0xF0 && c <= 0xF4) {
      extra = 3, code = c & 0x07;
    } else {
      return false;  // a continuation byte first, an overlong 2-byte lead, or past U+10FFFF
    }
    if (i + static_cast<std::size_t>(extra) >= s.size()) return false;  // cut short
    for (int k = 1; k <= extra; ++k) {
      const unsigned char t = static_cast<unsigned char>(s[i + k]);
      if ((t & 0xC0) != 0x80) return false;
      code = (code << 6) | (t & 0x3F);
    }
    // Overlong forms, UTF-16 surrogates and values past U+10FFFF are not UTF-8.
    if ((extra == 2 && code < 0x800) || (extra == 3 && (code < 0x10000 || code > 0x10FFFF)) ||
        (code >= 0xD800 && code <= 0xDFFF))
      return false;
    i += extra + 1;
  }
  return true;
}

nlohmann::json json_text(const std::string& text) {
  if (is_valid_utf8(text)) return text;
  static const char* const kHex = "0123456789abcdef";
  std::string hex;
  hex.reserve(2 * text.size());
  for (unsigned char c : text) {
    hex += kHex[c >> 4];
    hex += kHex[c & 15];
  }
  return {{"bytes_hex", hex}};
}

std::string text_from_json(const nlohmann::json& value) {
  if (value.is_string()) return value.get<std::string>();
  if (!value.is_object() || value.size() != 1 || !value.contains("bytes_hex") || !value["bytes_hex"].is_string())
    throw ArchiveError("expected a string or {\"bytes_hex\": ...}, found " + value.dump().substr(0, 60));
  const std::string& hex = value["bytes_hex"].get_ref<const std::string&>();
  if (hex.size() % 2) throw ArchiveError("bytes_hex: an odd number of hex digits");
  auto digit = [](char c) {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    throw ArchiveError("bytes_hex: not a lower-case hex digit");
  };
  std::string text;
  text.reserve(hex.size() / 2);
  for (std::size_t i = 0; i < hex.size(); i += 2) text += static_cast<char>(digit(hex[i]) * 16 + digit(hex[i + 1]));
  return text;
}

nlohmann::json json_safe(const nlohmann::json& value) {
  if (value.is_string()) return json_text(value.get<std::string>());
  if (value.is_array()) {
    nlohmann::json out = nlohmann::json::array();
    for (const nlohmann::json& v : value) out.push_back(json_safe(v));
    return out;
  }
  if (value.is_object()) {
    nlohmann::json out = nlohmann::json::object();
    for (auto it = value.begin(); it != value.end(); ++it) {
      // A key that is not UTF-8 (none of mocapz's are) keeps its meaning in hex.
      const std::string key = is_valid_utf8(it.key()) ? it.key() : json_text(it.key())["bytes_hex"].get<std::string>();
      out[key] = json_safe(it.value());
    }
    return out;
  }
  return value;
}

}  // namespace mocapz::archive
