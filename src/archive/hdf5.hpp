// A thin RAII layer over the HDF5 C API: handles that close themselves, errors that throw
// ArchiveError with HDF5's own message, and the few typed reads and writes the archive
// needs (1-D datasets with chunking, shuffle/deflate and Fletcher-32 checksums; scalar and
// string attributes; hyperslab reads of a range). HDF5 holds a global lock: callers keep
// every HDF5 call on one thread at a time.
#pragma once
#include <hdf5.h>

#include <cstdint>
#include <string>
#include <vector>

#include "archive/archive_error.hpp"

namespace mocapz::archive {

class Handle {
 public:
  Handle() = default;
  explicit Handle(hid_t id) : id_(id) {}
  Handle(Handle&& o) noexcept : id_(o.id_) { o.id_ = H5I_INVALID_HID; }
  Handle& operator=(Handle&& o) noexcept;
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  ~Handle() { close(); }
  hid_t get() const { return id_; }
  explicit operator bool() const { return id_ >= 0; }
  void close();

 private:
  hid_t id_ = H5I_INVALID_HID;
};

// Silences HDF5's automatic error printing for the process (we report errors ourselves).
void quiet_hdf5_errors();

// How a dataset is stored.
struct Storage {
  bool compress = true;      // shuffle + deflate (level 6); off for already entropy-coded bytes
  std::size_t chunk = 65536;  // elements per chunk (capped by the size)
};

Handle create_file(const std::string& path);  // truncates
Handle open_file(const std::string& path);     // read-only
Handle create_group(hid_t parent, const std::string& name);
Handle open_group(hid_t parent, const std::string& name);
Handle open_dataset(hid_t parent, const std::string& name);  // through hard links only (docs/SECURITY.md)
bool exists(hid_t parent, const std::string& path);

// 1-D datasets of a native type: uint8, int16, int32, uint64, double.
template <typename T>
void write_vector(hid_t parent, const std::string& name, const std::vector<T>& values, const Storage& storage = {});
template <typename T>
std::vector<T> read_vector(hid_t parent, const std::string& name);
// Elements [first, first + count) only (a hyperslab: only the chunks it touches are read).
template <typename T>
std::vector<T> read_range(hid_t parent, const std::string& name, std::uint64_t first, std::uint64_t count);
// The same into `out` (room for count elements of the native type `native`, e.g.
// H5T_NATIVE_INT32); HDF5 converts within a class (integers clamped), a class differing
// from the dataset's is an error.
void read_range_into(hid_t parent, const std::string& name, hid_t native, std::uint64_t first, std::uint64_t count,
                     void* out);
std::uint64_t dataset_length(hid_t parent, const std::string& name);
// A 1-D dataset opened once, its length checked to be stored in the file (throws otherwise:
// a length that may size an allocation): reads of it skip both the open and
// the check (ArchiveSource's reads ask for the length, then read).
struct StoredDataset {
  Handle dataset;
  std::uint64_t length = 0;
};
StoredDataset open_stored_dataset(hid_t parent, const std::string& name);
StoredDataset open_stored_dataset(Handle dataset, const std::string& name);  // one already open
void read_range_into(const StoredDataset& stored, const std::string& name, hid_t native, std::uint64_t first,
                     std::uint64_t count, void* out);
std::uint64_t dataset_storage_bytes(hid_t parent, const std::string& name);

// Format 8's tables: one 1-D dataset of compound rows, a member per column (what formats
// 1–7 stored as a dataset each: one object to open and read instead of ten).
struct TableColumn {
  std::string name;
  hid_t type;          // the values' native type (H5T_NATIVE_INT32, H5T_NATIVE_DOUBLE, …)
  const void* values;  // one a row
};
void write_table(hid_t parent, const std::string& name, std::size_t rows, const std::vector<TableColumn>& columns);
// A table's rows read once, as the file stores them: HDF5 converting a member at a time
// converted every row of the compound each time (2 M instructions a column of 500 rows).
struct StoredTable {
  Handle row_type;  // the compound type of the rows, as stored
  std::uint64_t length = 0;
  std::vector<unsigned char> rows;
};
StoredTable read_stored_table(const StoredDataset& table, const std::string& name);
// Rows [first, first + count) of the table's member `column` into `out` as `native`, converted
// as read_range_into converts a dataset's elements (a missing member, or one of another class,
// is an error).
void read_column_into(const StoredTable& table, const std::string& name, const std::string& column, hid_t native,
                      std::uint64_t first, std::uint64_t count, void* out);

// Text: a long one as a (deflated, checksummed) byte dataset; short ones as a 1-D dataset of
// fixed-length NUL-padded UTF-8 strings (chunked and checksummed too).
void write_string(hid_t parent, const std::string& name, const std::string& text);
void write_strings(hid_t parent, const std::string& name, const std::vector<std::string>& texts);
std::vector<std::string> read_strings(hid_t parent, const std::string& name);
// `max_bytes` bounds the read buffer (count x the element size); a larger read is an error.
std::vector<std::string> read_strings(hid_t parent, const std::string& name, std::uint64_t first, std::uint64_t count,
                                      std::uint64_t max_bytes = UINT64_MAX);
// A string dataset opened and checked once, for many reads of it (a reader's per-motion texts).
struct StoredStrings {
  Handle dataset, space, type;  // the type: its elements' in memory
  std::uint64_t length = 0;
  std::size_t size = 0;         // bytes an element
};
StoredStrings open_stored_strings(hid_t parent, const std::string& name);
StoredStrings open_stored_strings(Handle dataset, const std::string& name);  // one already open
bool stores_strings(hid_t dataset, const std::string& name);  // its elements are strings (of any kind)
std::vector<std::string> read_strings(const StoredStrings& stored, const std::string& name, std::uint64_t first,
                                      std::uint64_t count, std::uint64_t max_bytes = UINT64_MAX);
// One fixed-length element as read: the padding is the trailing NULs only. A NUL inside the
// value stays in it (h5py reads it so too), for the checks to see, not cut the value short.
std::string fixed_string_value(const char* p, std::size_t size);
std::string read_string_at(hid_t parent, const std::string& name, std::uint64_t index);

// Attributes on a group or dataset (`object` "." for the parent itself).
void set_attribute(hid_t object, const std::string& name, const std::string& value);
void set_attribute(hid_t object, const std::string& name, std::int64_t value);
void set_attribute(hid_t object, const std::string& name, double value);
std::string get_string_attribute(hid_t object, const std::string& name);
std::int64_t get_integer_attribute(hid_t object, const std::string& name);
double get_double_attribute(hid_t object, const std::string& name);
// Sets a string attribute on a dataset (what it is, for h5py readers).
void describe(hid_t parent, const std::string& dataset, const std::string& description);

}  // namespace mocapz::archive
