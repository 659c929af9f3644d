#include "archive/stored_name.hpp"

#include <cstdio>

namespace mocapz::archive {

std::string stored_name_problem(std::string_view name) {
  if (name.empty()) return "an empty name";
  if (name.size() > kMaxStoredNameBytes)
    return "longer than " + std::to_string(kMaxStoredNameBytes) + " bytes (" + std::to_string(name.size()) + ")";
  for (const char ch : name) {
    const auto c = static_cast<unsigned char>(ch);
    if (c == 0) return "a NUL byte";
    if (c < 0x20 || c == 0x7f) return "a control byte (" + printable_name(std::string_view(&ch, 1)) + ")";
    if (c == '\\') return "a backslash (a Windows path separator)";
  }
  if (name.front() == '/') return "an absolute path (a leading '/')";
  const auto letter = static_cast<unsigned char>(name[0]);
  if (name.size() >= 2 && name[1] == ':' && ((letter | 0x20) >= 'a' && (letter | 0x20) <= 'z'))
    return "a drive letter ('" + std::string(name.substr(0, 2)) + "')";
  for (std::size_t start = 0;;) {
    const std::size_t slash = name.find('/', start);
    const std::string_view part = name.substr(start, slash == std::string_view::npos ? std::string_view::npos : slash - start);
    if (part.empty()) return "an empty component ('//' or a trailing '/')";
    if (part == ".") return "a '.' component";
    if (part == "..") return "a '..' component (a path out of the folder)";
    if (part.size() > kMaxStoredNameComponentBytes)
      return "a component longer than " + std::to_string(kMaxStoredNameComponentBytes) + " bytes (" +
             std::to_string(part.size()) + ")";
    if (slash == std::string_view::npos) return "";
    start = slash + 1;
  }
}

std::string printable_name(std::string_view name) {
  constexpr std::size_t kShown = 64;
  std::string out;
  for (std::size_t i = 0; i < name.size() && i < kShown; ++i) {
    const auto c = static_cast<unsigned char>(name[i]);
    if (c < 0x20 || c >= 0x7f || c == '\\') {
      char hex[5];
      std::snprintf(hex, sizeof hex, "\\x%02x", c);
      out += hex;
    } else {
      out += static_cast<char>(c);
    }
  }
  if (name.size() > kShown) out += "... (" + std::to_string(name.size()) + " bytes)";
  return out;
}

}  // namespace mocapz::archive
