// A line/token cursor over a whole text file, shared by the ASF, AMC and BVH readers.
// It accepts LF and CRLF, tracks line and column for error messages, and parses numbers
// with std::from_chars (locale-free, no allocation: the AMC reader's hot path).
#pragma once
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

namespace mocapz {

// Reads a whole file into memory; throws InputError naming the path on failure.
std::string read_file(const std::string& path);

// How a token appears in a message: 'abc', or "end of line" when empty.
std::string describe_token(std::string_view token);

class TextReader {
 public:
  TextReader(std::string path, std::string_view text);

  const std::string& path() const { return path_; }

  // Moves to the next line; false at end of text. The line excludes "\n" and "\r".
  bool next_line();
  std::string_view line() const { return line_; }
  int line_number() const { return line_number_; }

  // Next whitespace-separated token of the current line; false (and empty) at line end.
  bool next_token(std::string_view& token);
  // Like next_token, but a missing token is an error ("expected <what>, found end of line").
  std::string_view require_token(const std::string& what);
  // True when only whitespace remains on the current line.
  bool at_line_end();
  // The rest of the current line, trimmed.
  std::string_view rest_of_line();
  // Next token as a finite double; throws naming `what` when it is missing, not a number
  // or not finite.
  double read_double(const std::string& what);
  // Next token as an integer.
  long long read_integer(const std::string& what);

  // 1-based column of the token returned last (or of the cursor when none yet).
  int token_column() const { return token_column_; }

  // Throws InputError at the current line and the last token's column.
  [[noreturn]] void fail(const std::string& expected, std::string_view found) const;
  [[noreturn]] void fail_message(const std::string& message) const;

 private:
  std::string path_;
  std::string_view text_;
  std::size_t pos_ = 0;        // start of the next line in text_
  std::string_view line_;      // current line
  std::size_t cursor_ = 0;     // position inside line_
  int line_number_ = 0;
  int token_column_ = 1;
};

// ASCII case folding, the one place (keywords of every format are case-insensitive; other
// bytes are left alone, whatever the locale).
inline char ascii_lower(char c) { return c >= 'A' && c <= 'Z' ? static_cast<char>(c - 'A' + 'a') : c; }
inline char ascii_upper(char c) { return c >= 'a' && c <= 'z' ? static_cast<char>(c - 'a' + 'A') : c; }
std::string ascii_lower(std::string_view s);
std::string ascii_upper(std::string_view s);
// ASCII case-insensitive equality.
bool iequals(std::string_view a, std::string_view b);
// Without leading and trailing blanks (space, tab, CR, VT, FF).
std::string_view trim(std::string_view s);

// Parses a whole token as a finite double; false when it is not one (no partial parses).
bool parse_double(std::string_view token, double& value);

// Appends the shortest text that parses back to exactly `v` ("inf", "-inf" for infinities):
// what every writer uses, so written files read back bit for bit.
void append_number(std::string& out, double v);
// With `significant_digits` > 0: that many significant digits, as printf's %g writes them
// ("9.37216", "6.33626e-15"); 0: the shortest exact text, as above.
void append_number(std::string& out, double v, int significant_digits);
// The same text written at `p`, which has room for kNumberChars; returns its end (the writers'
// rows: one append a row, not one a number). What lies past the end within those
// kNumberChars may be written too (fixed-width copies): a writer gives its row that slack.
inline constexpr int kNumberChars = 48;
char* write_number(char* p, double v, int significant_digits);
// The n numbers v[0..n), each written as write_number writes it and followed by `separator`
// (a row's writer replaces the last); with `ends`, each number's end (before its separator)
// as an offset from p. The same slack past the end. Eight at a time where the CPU has AVX2
// and 1 <= significant_digits <= 8: the same text on every CPU.
char* write_numbers(char* p, const double* v, std::size_t n, int significant_digits, char separator,
                    std::uint32_t* ends = nullptr);
// The most characters write_number writes with `significant_digits` of 1 to 17 (%g's: a sign,
// "0.000" or an exponent of up to "e-308" around the digits), else 32 (the shortest exact
// form has at most 24): a writer's row needs no more, and what it reserves for a motion is
// then near its size.
constexpr int number_chars(int significant_digits) {
  return significant_digits >= 1 && significant_digits <= 17 ? significant_digits + 8 : 32;
}

// Makes room in `out` for `lines` more lines of at most `longest_line` characters, the
// writers' frames: reserved at once (up to 256 MB; more grows as strings do), the string
// never grows while they are written. Each growth copied what was written into fresh memory,
// whose first touch is costly on the VMs measured (docs/PIPELINE.md "Process start"); the
// reserve is address space until written.
inline void reserve_lines(std::string& out, std::size_t lines, std::size_t longest_line) {
  constexpr std::size_t kMostReserved = std::size_t(256) << 20;
  if (longest_line != 0 && out.size() < kMostReserved && lines <= (kMostReserved - out.size()) / longest_line)
    out.reserve(out.size() + lines * longest_line);
}

// The most significant digits any number has in the last 64 KB of `text` (a motion file's
// frames), or 0 when a number there has more than 17 (it cannot be an exact double's).
int significant_digits_of(std::string_view text);

}  // namespace mocapz
