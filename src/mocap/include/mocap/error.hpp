// Errors for bad data (files from the web, corrupt archives): one exception type that
// always names the source, the place and what was expected. Programmer mistakes use assert.
#pragma once
#include <stdexcept>
#include <string>

namespace mocapz {

class InputError : public std::runtime_error {
 public:
  // line/column are 1-based; 0 means "not applicable" (e.g. an I/O failure).
  InputError(std::string path, int line, int column, const std::string& what);
  const std::string& path() const noexcept { return path_; }
  int line() const noexcept { return line_; }
  int column() const noexcept { return column_; }
  // The message without the "path:line:col: " prefix.
  const std::string& detail() const noexcept { return detail_; }

 private:
  std::string path_;
  int line_;
  int column_;
  std::string detail_;
};

// "expected X, found Y" in one place so every reader words it the same way.
[[noreturn]] void throw_expected(const std::string& path, int line, int column,
                                 const std::string& expected, const std::string& found);

}  // namespace mocapz
