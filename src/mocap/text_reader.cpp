#include "mocap/text_reader.hpp"

#include <algorithm>
#include <bit>
#include <charconv>
#include <cstdint>
#include <cstring>
#include <cerrno>
#include <cmath>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include "mocap/error.hpp"

namespace mocapz {

std::string read_file(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw InputError(path, 0, 0, std::string("cannot open file for reading (") + std::strerror(errno) + ")");
  const struct Closer {
    int fd;
    ~Closer() { ::close(fd); }
  } closer{fd};  // also when an allocation below throws
  // Read into a string of the file's size (one byte more, to see the end in the same pass):
  // a stream copy grew its buffer by doubling, copying and faulting in each size on the way.
  struct stat st {};
  const bool regular = ::fstat(fd, &st) == 0 && S_ISREG(st.st_mode);
  std::string text(regular ? static_cast<std::size_t>(st.st_size) + 1 : std::size_t(1) << 16, '\0');
  std::size_t used = 0;
  for (;;) {
    if (used == text.size()) text.resize(2 * text.size());  // it grew since fstat, or not a file
    const ssize_t got = ::read(fd, text.data() + used, text.size() - used);
    if (got < 0 && errno == EINTR) continue;
    if (got < 0) throw InputError(path, 0, 0, std::string("read error (") + std::strerror(errno) + ")");
    if (got == 0) break;
    used += static_cast<std::size_t>(got);
  }
  text.resize(used);
  return text;
}

std::string describe_token(std::string_view token) {
  if (token.empty()) return "end of line";
  constexpr std::size_t kMaxShown = 40;
  std::string shown(token.substr(0, kMaxShown));
  for (char& c : shown)
    if (static_cast<unsigned char>(c) < 0x20 || static_cast<unsigned char>(c) >= 0x7f) c = '?';
  if (token.size() > kMaxShown) shown += "...";
  return "'" + shown + "'";
}

std::string ascii_lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = ascii_lower(c);
  return out;
}

std::string ascii_upper(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = ascii_upper(c);
  return out;
}

bool iequals(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (ascii_lower(a[i]) != ascii_lower(b[i])) return false;
  return true;
}

std::string_view trim(std::string_view s) {
  auto blank = [](char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; };
  while (!s.empty() && blank(s.front())) s.remove_prefix(1);
  while (!s.empty() && blank(s.back())) s.remove_suffix(1);
  return s;
}

bool parse_double(std::string_view token, double& value) {
  const char* first = token.data();
  const char* last = token.data() + token.size();
  if (first != last && *first == '+') ++first;  // from_chars rejects a leading '+'
  auto [ptr, ec] = std::from_chars(first, last, value);
  return ec == std::errc() && ptr == last && first != last;
}

TextReader::TextReader(std::string path, std::string_view text)
    : path_(std::move(path)), text_(text) {}

bool TextReader::next_line() {
  if (pos_ >= text_.size()) {
    line_ = {};
    cursor_ = 0;
    return false;
  }
  std::size_t end = text_.find('\n', pos_);
  if (end == std::string_view::npos) end = text_.size();
  line_ = text_.substr(pos_, end - pos_);
  // Every trailing CR goes: a line kept verbatim then rewrites and reads back the same.
  while (!line_.empty() && line_.back() == '\r') line_.remove_suffix(1);
  pos_ = end + 1;
  cursor_ = 0;
  ++line_number_;
  token_column_ = 1;
  return true;
}

static bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; }

bool TextReader::next_token(std::string_view& token) {
  while (cursor_ < line_.size() && is_space(line_[cursor_])) ++cursor_;
  token_column_ = static_cast<int>(cursor_) + 1;
  std::size_t start = cursor_;
  while (cursor_ < line_.size() && !is_space(line_[cursor_])) ++cursor_;
  token = line_.substr(start, cursor_ - start);
  return !token.empty();
}

std::string_view TextReader::require_token(const std::string& what) {
  std::string_view token;
  if (!next_token(token)) fail(what, token);
  return token;
}

bool TextReader::at_line_end() {
  while (cursor_ < line_.size() && is_space(line_[cursor_])) ++cursor_;
  return cursor_ >= line_.size();
}

std::string_view TextReader::rest_of_line() {
  at_line_end();
  token_column_ = static_cast<int>(cursor_) + 1;
  std::string_view rest = line_.substr(cursor_);
  while (!rest.empty() && is_space(rest.back())) rest.remove_suffix(1);
  cursor_ = line_.size();
  return rest;
}

double TextReader::read_double(const std::string& what) {
  std::string_view token = require_token(what);
  double value = 0;
  if (!parse_double(token, value)) {
    // from_chars accepts "inf"/"nan"; reject them by name so the message says why.
    fail(what + " (a finite number)", token);
  }
  if (!std::isfinite(value)) fail(what + " (a finite number)", token);
  return value;
}

long long TextReader::read_integer(const std::string& what) {
  std::string_view token = require_token(what);
  long long value = 0;
  auto [ptr, ec] = std::from_chars(token.data(), token.data() + token.size(), value);
  if (ec != std::errc() || ptr != token.data() + token.size()) fail(what, token);
  return value;
}

void TextReader::fail(const std::string& expected, std::string_view found) const {
  throw_expected(path_, line_number_, token_column_, expected, describe_token(found));
}

void TextReader::fail_message(const std::string& message) const {
  throw InputError(path_, line_number_, token_column_, message);
}

int significant_digits_of(std::string_view text) {
  constexpr std::size_t kSample = 64 * 1024;
  if (text.size() > kSample) text = text.substr(text.size() - kSample);
  int most = 0;
  std::size_t i = 0;
  while (i < text.size()) {
    // A number's mantissa: digits with at most one point, up to an exponent or its end.
    if (!std::isdigit(static_cast<unsigned char>(text[i])) && text[i] != '.') {
      ++i;
      continue;
    }
    int digits = 0;
    bool leading = true;
    for (; i < text.size() && (std::isdigit(static_cast<unsigned char>(text[i])) || text[i] == '.'); ++i) {
      if (text[i] == '.') continue;
      if (leading && text[i] == '0') continue;  // 0.00123 has 3
      leading = false;
      ++digits;
    }
    most = std::max(most, digits);
    while (i < text.size() && (text[i] == 'e' || text[i] == 'E' || text[i] == '+' || text[i] == '-' ||
                               std::isdigit(static_cast<unsigned char>(text[i]))))
      ++i;  // the exponent's digits are not significant ones
  }
  return most > 17 ? 0 : most;
}

}  // namespace mocapz
