// Process exit codes: stable, documented in README.md ("Exit codes") and mapped from the
// error types in docs/STRUCTURE.md ("Errors"). Never renumber.
#pragma once
#include <stdexcept>

namespace mocapz::exit_code {
constexpr int kOk = 0;
constexpr int kInternal = 1;     // a bug: an unexpected exception
constexpr int kUsage = 2;        // bad arguments or configuration
constexpr int kInput = 3;        // the input could not be read (nothing was produced)
constexpr int kPartial = 4;      // some inputs failed; the rest was processed
constexpr int kOutput = 5;       // the output could not be written
constexpr int kCorrupt = 6;      // an archive failed its checks
constexpr int kTolerance = 7;    // a motion is over the error tolerance (compress names it)
constexpr int kInterrupted = 130;
}  // namespace mocapz::exit_code

namespace mocapz::cli {
// An argument that CLI11 accepted but the command cannot use (an output name without a
// known extension): exit 2, like a parse error.
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};
}  // namespace mocapz::cli
