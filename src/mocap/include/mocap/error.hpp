// The error types of mocapz, all here so every layer throws the same ones (docs/STRUCTURE.md
// "Errors" maps each to the exit code the program returns):
//   InputError          a file the user gave is malformed or unreadable: names file, line, column
//   FormatLimitError    valid data that the chosen output (BVH, AMC, the archive) cannot hold
//   CorruptStreamError  a motion stream or its records that the encoder cannot have written
//   ScratchError        the job's own scratch file (a memory bound) cannot be made, written or read
//   ContractViolation   a caller broke a function's documented precondition: a bug
// The archive adds ArchiveError (archive/archive_error.hpp) for files that are not readable
// archives; configs add ConfigError (pipeline/job_config.hpp).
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

// The motion is fine but the requested format cannot represent it (a BVH joint name with a
// space, a body farther from the origin than the archive's anchors reach). The message says
// what and how far.
class FormatLimitError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Bytes or records of a motion stream that no encoder run can produce (truncated, out of
// range, inconsistent with its codebook). The archive reader adds the file and motion name.
class CorruptStreamError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The scratch file a job with a memory bound keeps its clip vectors in (codec/clip_rows.hpp)
// cannot be made, written (disk full) or read back. Names the folder; an output error (exit 5).
class ScratchError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A function was called against its documented contract. Checked always (the checks are at
// API entry, O(1) or once per call), because a release build must not run on with a broken
// invariant; the program reports it as an internal error (exit 1).
class ContractViolation : public std::logic_error {
 public:
  using std::logic_error::logic_error;
};

}  // namespace mocapz

// MOCAPZ_EXPECTS(condition, "what the caller must guarantee"): throws ContractViolation
// naming the function and the rule when the condition is false.
#define MOCAPZ_EXPECTS(condition, rule)                                                   \
  do {                                                                                    \
    if (!(condition)) ::mocapz::contract_violated(__func__, rule);                        \
  } while (false)

namespace mocapz {
[[noreturn]] void contract_violated(const char* function, const std::string& rule);
}  // namespace mocapz
