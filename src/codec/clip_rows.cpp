// The clip row store: memory, or an unlinked scratch file read with pread. See clip_rows.hpp.
#include "codec/clip_rows.hpp"

#include <fcntl.h>
#include <tbb/enumerable_thread_specific.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <stdexcept>

#include "mocap/error.hpp"

namespace mocapz::codec {

ScratchFile::ScratchFile(const std::string& folder) : folder_(folder) {
#ifdef O_TMPFILE
  fd_ = ::open(folder.c_str(), O_TMPFILE | O_RDWR | O_EXCL | O_CLOEXEC, 0600);
#endif
  if (fd_ < 0) {  // no O_TMPFILE here (or not on this file system): a named file, unlinked at once
    std::string name = folder + "/mocapz-scratch-XXXXXX";
    fd_ = ::mkstemp(name.data());
    if (fd_ >= 0) ::unlink(name.c_str());
  }
  if (fd_ < 0)
    throw ScratchError("scratch folder " + folder + ": cannot make a temporary file: " + std::strerror(errno));
}

ScratchFile::~ScratchFile() {
  if (fd_ >= 0) ::close(fd_);
}

std::uint64_t ScratchFile::append(const void* data, std::size_t bytes) {
  std::uint64_t at = 0;
  {
    const std::lock_guard guard(mutex_);
    at = end_;
    end_ += bytes;
  }
  const auto* p = static_cast<const char*>(data);
  for (std::size_t done = 0; done < bytes;) {
    const ssize_t n = ::pwrite(fd_, p + done, bytes - done, static_cast<off_t>(at + done));
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0)
      throw ScratchError("scratch folder " + folder_ + ": cannot write to its temporary file: " +
                         (n < 0 ? std::strerror(errno) : "nothing written") + " (disk full? point TMPDIR elsewhere)");
    done += static_cast<std::size_t>(n);
  }
  return at;
}

void ScratchFile::read(std::uint64_t offset, void* out, std::size_t bytes) const {
  auto* p = static_cast<char*>(out);
  for (std::size_t done = 0; done < bytes;) {
    const ssize_t n = ::pread(fd_, p + done, bytes - done, static_cast<off_t>(offset + done));
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0)
      throw ScratchError("scratch folder " + folder_ + ": cannot read its temporary file back: " +
                         (n < 0 ? std::strerror(errno) : "the file is shorter than written"));
    done += static_cast<std::size_t>(n);
  }
}

// Per thread: the rows last read (a block of them when read in increasing order).
struct ClipRows::Buffers {
  struct Rows {
    std::vector<float> values;
    std::size_t first = std::numeric_limits<std::size_t>::max(), count = 0;
  };
  tbb::enumerable_thread_specific<Rows> rows;
};

ClipRows::ClipRows(const float* data, std::size_t n, int d) : data_(data), n_(n), d_(d) {
  MOCAPZ_EXPECTS(d >= 1 && (data != nullptr || n == 0), "rows of d >= 1 floats");
}

ClipRows::ClipRows(std::shared_ptr<const ScratchFile> file, std::vector<std::size_t> first_row,
                   std::vector<std::uint64_t> offset, int d)
    : n_(first_row.empty() ? 0 : first_row.back()), d_(d), file_(std::move(file)), first_row_(std::move(first_row)),
      offset_(std::move(offset)), buffers_(std::make_shared<Buffers>()) {
  MOCAPZ_EXPECTS(d >= 1 && file_ && first_row_.size() == offset_.size() + 1 && first_row_.front() == 0 &&
                     std::is_sorted(first_row_.begin(), first_row_.end()),
                 "segments of a scratch file: first rows from 0, one more than offsets");
}

void ClipRows::read(std::size_t first, std::size_t count, float* out) const {
  MOCAPZ_EXPECTS(first + count <= n_, "rows within the store");
  const std::size_t dd = static_cast<std::size_t>(d_);
  while (count > 0) {
    const auto s = static_cast<std::size_t>(std::upper_bound(first_row_.begin(), first_row_.end(), first) -
                                            first_row_.begin() - 1);
    const std::size_t take = std::min(count, first_row_[s + 1] - first);
    file_->read(offset_[s] + (first - first_row_[s]) * dd * sizeof(float), out, take * dd * sizeof(float));
    out += take * dd;
    first += take;
    count -= take;
  }
}

const float* ClipRows::read_row(std::size_t i) const {
  MOCAPZ_EXPECTS(i < n_, "a row of the store");
  Buffers::Rows& b = buffers_->rows.local();
  const std::size_t dd = static_cast<std::size_t>(d_);
  if (i >= b.first && i - b.first < b.count) return b.values.data() + (i - b.first) * dd;
  // The row after the last one read: a pass in row order; read 256 KB of rows at a time.
  const bool in_order = b.count > 0 && i == b.first + b.count;
  const std::size_t ahead = std::max<std::size_t>(1, (256u << 10) / (dd * sizeof(float)));
  const std::size_t count = in_order ? std::min(ahead, n_ - i) : 1;
  b.values.resize(std::max(b.values.size(), count * dd));
  b.first = i;
  b.count = 0;  // (a failed read leaves no stale rows)
  read(i, count, b.values.data());
  b.count = count;
  return b.values.data();
}

const float* ClipRows::rows(std::size_t first, std::size_t count, std::vector<float>& scratch) const {
  MOCAPZ_EXPECTS(first + count <= n_, "rows within the store");
  if (data_) return data_ + first * static_cast<std::size_t>(d_);
  scratch.resize(count * static_cast<std::size_t>(d_));
  read(first, count, scratch.data());
  return scratch.data();
}

}  // namespace mocapz::codec
