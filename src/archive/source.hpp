// What ArchiveReader reads an archive through: 1-D datasets and scalar attributes named by
// their path from the root ("motions/frames"; "." is the root itself), and the columns of a
// table (format 8) as 1-D datasets named TABLE.COLUMN ("motions/table.frames"). The HDF5 file is one
// source (open_hdf5_source); the archive fuzz target serves arbitrary contents from memory
// through the same interface, so every value the reader checks can be fuzzed without an
// HDF5 round trip per input. Every failure is an ArchiveError.
#pragma once
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "hdf5.hpp"

namespace mocapz::archive {

// Debian's HDF5 is built without its thread-safety option: every call into the library, from
// any reader or writer of the process, holds this lock (recursive: entry points nest).
std::recursive_mutex& hdf5_mutex();
using Hdf5Lock = std::lock_guard<std::recursive_mutex>;

// The element types the archive stores (and the reader asks for).
enum class Element { U8, I16, I32, U64, F64 };

template <typename T>
constexpr Element element_of();
template <>
constexpr Element element_of<std::uint8_t>() { return Element::U8; }
template <>
constexpr Element element_of<std::int16_t>() { return Element::I16; }
template <>
constexpr Element element_of<std::int32_t>() { return Element::I32; }
template <>
constexpr Element element_of<std::uint64_t>() { return Element::U64; }
template <>
constexpr Element element_of<double>() { return Element::F64; }

class ArchiveSource {
 public:
  virtual ~ArchiveSource() = default;

  // Whether a group or dataset of that path exists.
  virtual bool exists(const std::string& path) = 0;
  // Elements of a 1-D dataset (numbers or fixed-length strings), all of them stored: a
  // length that may size an allocation (a file claiming 2^31 elements it does not hold is
  // an error here, not an 8 GB vector).
  virtual std::uint64_t length(const std::string& dataset) = 0;
  // Bytes the dataset takes in the file (as stored: compressed).
  virtual std::uint64_t storage_bytes(const std::string& dataset) = 0;
  virtual std::uint64_t file_bytes() = 0;
  // Elements [first, first + count) of a numeric dataset as `type` (an integer dataset
  // read as another integer type is converted, out-of-range values clamped, as HDF5 does;
  // a dataset of another class is an error). `out` has room for count elements.
  virtual void read(const std::string& dataset, Element type, std::uint64_t first, std::uint64_t count,
                    void* out) = 0;
  // Elements [first, first + count) of a fixed-length string dataset.
  virtual std::vector<std::string> read_strings(const std::string& dataset, std::uint64_t first,
                                                std::uint64_t count) = 0;
  // Scalar attributes of the group or dataset at `object`.
  virtual std::string string_attribute(const std::string& object, const std::string& name) = 0;
  virtual std::int64_t integer_attribute(const std::string& object, const std::string& name) = 0;
  virtual double double_attribute(const std::string& object, const std::string& name) = 0;

  // Bytes one read may allocate (`--max-memory`): a larger read is an ArchiveError, before
  // the allocation. The stored lengths are bounded already by what the file holds (length()).
  void set_memory_limit(std::uint64_t bytes) { memory_limit_ = bytes; }
  std::uint64_t memory_limit() const { return memory_limit_; }
  // Throws unless `count` elements of `element_bytes` each fit in the memory limit.
  void check_allocation(const std::string& dataset, std::uint64_t count, std::uint64_t element_bytes) const {
    if (element_bytes != 0 && count > memory_limit_ / element_bytes)
      throw ArchiveError("dataset '" + dataset + "': reading " + std::to_string(count) + " elements of " +
                         std::to_string(element_bytes) + " bytes needs more than the memory limit of " +
                         std::to_string(memory_limit_) + " bytes (--max-memory)");
  }

  template <typename T>
  std::vector<T> read_range(const std::string& dataset, std::uint64_t first, std::uint64_t count) {
    const std::uint64_t n = length(dataset);
    if (first > n || count > n - first)
      throw ArchiveError("dataset '" + dataset + "': range [" + std::to_string(first) + ", " +
                         std::to_string(first + count) + ") is outside its " + std::to_string(n) + " elements");
    check_allocation(dataset, count, sizeof(T));
    std::vector<T> out(count);
    if (count > 0) read(dataset, element_of<T>(), first, count, out.data());
    return out;
  }
  template <typename T>
  std::vector<T> read_vector(const std::string& dataset) {
    return read_range<T>(dataset, 0, length(dataset));
  }
  std::vector<std::string> read_all_strings(const std::string& dataset) {
    return read_strings(dataset, 0, length(dataset));
  }
  std::string read_string_at(const std::string& dataset, std::uint64_t index) {
    if (index >= length(dataset)) throw ArchiveError("dataset '" + dataset + "': no element " + std::to_string(index));
    return read_strings(dataset, index, 1).at(0);
  }
  // A long text stored as bytes (the manifest, skeleton texts).
  std::string read_text(const std::string& dataset) {
    const std::vector<std::uint8_t> bytes = read_vector<std::uint8_t>(dataset);
    return std::string(bytes.begin(), bytes.end());
  }

 private:
  std::uint64_t memory_limit_ = UINT64_MAX;
};

// The archive file at `path`, read-only.
std::unique_ptr<ArchiveSource> open_hdf5_source(const std::string& path);

}  // namespace mocapz::archive
