// The clip vectors of one topology as the database-wide stages read them (docs/PIPELINE.md
// "A memory bound"): N rows of D floats, either in memory or in a scratch file that a job with a
// memory bound (memory_mb) writes each motion's rows to as soon as they are made. K-means,
// PCA and the encoder read rows through ClipRows, so both give the same numbers: the same
// floats in the same order, only where they come from differs.
#pragma once
#include <cstddef>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

namespace mocapz::codec {

// An unlinked temporary file in `folder`: blocks are appended (from any thread) and read
// back by offset (from any thread). It disappears with the last handle, also when the
// process is killed. Throws ScratchError (mocap/error.hpp; `compress` exits 5) naming the
// folder when it cannot be made, written (disk full) or read.
class ScratchFile {
 public:
  explicit ScratchFile(const std::string& folder);
  ~ScratchFile();
  ScratchFile(const ScratchFile&) = delete;
  ScratchFile& operator=(const ScratchFile&) = delete;
  std::uint64_t append(const void* data, std::size_t bytes);  // returns the block's offset
  void read(std::uint64_t offset, void* out, std::size_t bytes) const;

 private:
  std::string folder_;
  int fd_ = -1;
  std::mutex mutex_;  // guards end_
  std::uint64_t end_ = 0;
};

// A read-only view of N rows of D floats: row i is what was written as row i, wherever it lives.
// Cheap to copy; a file-backed view shares its per-thread read buffers with its copies.
class ClipRows {
 public:
  ClipRows() = default;
  // N×D row-major floats in memory (not owned).
  ClipRows(const float* data, std::size_t n, int d);
  // Rows in `file`: segment s holds rows [first_row[s], first_row[s + 1]) from byte
  // offset[s] (first_row has one entry more than offset; its last is N).
  ClipRows(std::shared_ptr<const ScratchFile> file, std::vector<std::size_t> first_row, std::vector<std::uint64_t> offset,
           int d);

  int dimension() const { return d_; }
  std::size_t size() const { return n_; }
  bool in_memory() const { return file_ == nullptr; }

  // Row i (D floats). From a file: valid until the calling thread's next row() on this view
  // or its copies (a per-thread buffer; rows read in increasing order are read a block ahead).
  const float* row(std::size_t i) const { return data_ ? data_ + i * static_cast<std::size_t>(d_) : read_row(i); }
  // Rows [first, first + count) contiguous: in memory a pointer to them, else read into `scratch`.
  const float* rows(std::size_t first, std::size_t count, std::vector<float>& scratch) const;

 private:
  const float* read_row(std::size_t i) const;
  void read(std::size_t first, std::size_t count, float* out) const;

  const float* data_ = nullptr;
  std::size_t n_ = 0;
  int d_ = 0;
  std::shared_ptr<const ScratchFile> file_;
  std::vector<std::size_t> first_row_;
  std::vector<std::uint64_t> offset_;
  struct Buffers;
  std::shared_ptr<Buffers> buffers_;
};

}  // namespace mocapz::codec
