#include "mocap/text_reader.hpp"

#include <algorithm>
#include <bit>
#include <charconv>
#include <cstdint>
#include <cstring>
#include <cmath>
#include <fstream>
#include <sstream>

#include "mocap/error.hpp"

namespace mocapz {

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, 0, 0, "cannot open file for reading");
  std::ostringstream buffer;
  buffer << in.rdbuf();
  if (in.bad()) throw InputError(path, 0, 0, "read error");
  return std::move(buffer).str();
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

void append_number(std::string& out, double v) {
  char buf[64];
  const auto result = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, result.ptr);
}

namespace {

// "00" "01" … "99": a number's digits two at a time.
constexpr char kDigitPairs[] =
    "00010203040506070809101112131415161718192021222324252627282930313233343536373839404142434445464748495051525354"
    "555657585960616263646566676869707172737475767778798081828384858687888990919293949596979899";

// 10^k, k in [0, 22]: exact doubles.
constexpr double kExactPowers[23] = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,  1e8,  1e9,  1e10, 1e11,
                                     1e12, 1e13, 1e14, 1e15, 1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};

// What std::to_chars(general, digits) writes for v, 4x faster, where the answer is certain:
// 1 <= digits <= 15, v normal, 10^(digits-1-e) exact (e = v's decimal exponent), and
// v·10^(digits-1-e) not within its own rounding error of a tie. nullptr otherwise (the caller
// asks to_chars). Writes into `buf` (kNumberChars), returns the end.
char* general_digits(char* buf, double v, int digits) {
  if (digits < 1 || digits > 15) return nullptr;
  std::uint64_t bits = 0;
  std::memcpy(&bits, &v, sizeof bits);
  const int binary_exponent = static_cast<int>((bits >> 52) & 0x7ff) - 1023;
  if (binary_exponent == -1023 || binary_exponent == 1024) return nullptr;  // 0, subnormal, inf, NaN
  const double a = std::abs(v);
  // floor(binary_exponent·log10 2) (exact for |exponent| < 1650): the decimal exponent or
  // one less; the scaled value's range says which.
  int e = (binary_exponent * 78913) >> 18;
  int k = digits - 1 - e;
  if (k < 1 || k > 22) return nullptr;
  const double high = kExactPowers[digits];
  double x = a * kExactPowers[k];
  if (x >= high) {
    x = a * kExactPowers[--k];
    ++e;
  }
  // (A product rounded up onto 10^digits leaves, one power down, a value rounded just below
  // 10^(digits-1): to_chars decides that one.)
  if (x < kExactPowers[digits - 1]) return nullptr;
  // x < 10^15 < 2^53: its integer part and fraction are exact; the product's rounding is
  // within x·2^-53 of the true a·10^k, so a fraction that far from 1/2 rounds the same way.
  auto m = static_cast<std::uint64_t>(x);
  const double fraction = x - static_cast<double>(m);
  if (std::abs(fraction - 0.5) <= x * 0x1p-52) return nullptr;
  m += fraction > 0.5;
  if (static_cast<double>(m) >= high) m /= 10, ++e;  // 9.9999996 → 10.0000
  // The digits two at a time (m < 10^15); up to 8 as two independent halves of 4. '0's
  // after them: the fixed-width copies below read past the digits kept.
  char digit_buffer[32];
  std::memset(digit_buffer + 8, '0', 24);
  const char* digit_text = digit_buffer;
  int kept = digits;  // trailing zeros go (to_chars' general form without '#')
  if (digits <= 8) {
    const auto m32 = static_cast<std::uint32_t>(m), high4 = m32 / 10000, low4 = m32 % 10000;
    std::memcpy(digit_buffer, kDigitPairs + 2 * (high4 / 100), 2);
    std::memcpy(digit_buffer + 2, kDigitPairs + 2 * (high4 % 100), 2);
    std::memcpy(digit_buffer + 4, kDigitPairs + 2 * (low4 / 100), 2);
    std::memcpy(digit_buffer + 6, kDigitPairs + 2 * (low4 % 100), 2);
    digit_text += 8 - digits;
    // Trailing '0's without a loop (its exits mispredict): in the 8 digits as one
    // little-endian word, the last digits are the high bytes; '0' ^ '0' is a zero byte.
    if constexpr (std::endian::native == std::endian::little) {
      std::uint64_t word = 0;
      std::memcpy(&word, digit_buffer, sizeof word);
      const int zeros = std::countl_zero(word ^ 0x3030303030303030u) / 8;  // 8 only when m = 0 (not here)
      kept = digits - std::min(zeros, digits - 1);
    }
  } else {
    int left = digits;
    for (; left >= 2; left -= 2, m /= 100) std::memcpy(digit_buffer + left - 2, kDigitPairs + 2 * (m % 100), 2);
    if (left == 1) digit_buffer[0] = static_cast<char>('0' + m);
  }
  while (kept > 1 && digit_text[kept - 1] == '0') --kept;  // (done above on little-endian machines, ≤ 8 digits)
  char* p = buf;
  *p = '-';
  p += v < 0;
  // Fixed form in copies of one width (16 bytes, past the end within kNumberChars): the
  // lengths of a number's parts vary from number to number, and copies of their own length
  // branched on each (a 546-frame BVH motion's 72,072 numbers: 1.35 → 1.13 ms).
  if (e >= -4 && e < 0) {  // "0.", −e−1 zeros, the digits
    std::memcpy(p, "0.00000000000000", 16);
    p += 1 - e;
    std::memcpy(p, digit_text, 16);
    return p + kept;
  }
  if (e >= 0 && e < digits) {  // the integer digits, then '.' and the rest when any are kept
    std::memcpy(p, digit_text, 16);
    p[e + 1] = '.';
    std::memcpy(p + e + 2, digit_text + e + 1, 16);
    const int fraction = kept - e - 1;
    return p + e + 1 + (fraction > 0 ? fraction + 1 : 0);
  }
  *p++ = digit_text[0];  // scientific
  if (kept > 1) {
    *p++ = '.';
    std::memcpy(p, digit_text + 1, static_cast<std::size_t>(kept - 1));
    p += kept - 1;
  }
  *p++ = 'e';
  *p++ = e < 0 ? '-' : '+';
  const int magnitude = std::abs(e);
  if (magnitude >= 100) *p++ = static_cast<char>('0' + magnitude / 100);
  *p++ = static_cast<char>('0' + magnitude / 10 % 10);
  *p++ = static_cast<char>('0' + magnitude % 10);
  return p;
}

}  // namespace

char* write_number(char* p, double v, int significant_digits) {
  // ±0, as to_chars writes it in either form ("0", "-0"): 5,460 of a 546-frame BVH motion's
  // 72,072 numbers, each a to_chars call (≈ 180 instructions) that general_digits declines.
  if (v == 0) {
    *p = '-';
    p += std::signbit(v);
    *p = '0';
    return p + 1;
  }
  if (significant_digits <= 0) return std::to_chars(p, p + kNumberChars, v).ptr;
  if (char* end = general_digits(p, v, significant_digits)) return end;
  return std::to_chars(p, p + kNumberChars, v, std::chars_format::general, significant_digits).ptr;
}

void append_number(std::string& out, double v, int significant_digits) {
  char buf[kNumberChars];
  out.append(buf, write_number(buf, v, significant_digits));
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
