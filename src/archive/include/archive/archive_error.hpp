// The one error type of the archive: a file that is not a readable mocapz archive (missing,
// not HDF5, corrupt, hostile, too large for --max-memory) or that cannot be written. Every
// message names the file or the part of it and what was wrong (docs/SECURITY.md).
#pragma once
#include <stdexcept>

namespace mocapz::archive {

class ArchiveError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace mocapz::archive
