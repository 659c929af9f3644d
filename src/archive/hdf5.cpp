#include "hdf5.hpp"

#include <algorithm>
#include <cstring>

namespace mocapz::archive {
namespace {

herr_t collect_error(unsigned depth, const H5E_error2_t* e, void* data) {
  auto* out = static_cast<std::string*>(data);
  if (depth < 3 && e->desc && *e->desc) {
    if (!out->empty()) *out += "; ";
    *out += e->desc;
  }
  return 0;
}

// HDF5's own error stack as one line.
std::string hdf5_message() {
  std::string message;
  H5Ewalk2(H5E_DEFAULT, H5E_WALK_DOWNWARD, collect_error, &message);
  H5Eclear2(H5E_DEFAULT);
  return message.empty() ? "HDF5 error" : message;
}

[[noreturn]] void fail(const std::string& what) { throw ArchiveError(what + ": " + hdf5_message()); }

hid_t check(hid_t id, const std::string& what) {
  if (id < 0) fail(what);
  return id;
}
void check_status(herr_t status, const std::string& what) {
  if (status < 0) fail(what);
}

template <typename T>
hid_t native_type();
template <>
hid_t native_type<std::uint8_t>() { return H5T_NATIVE_UINT8; }
template <>
hid_t native_type<std::int16_t>() { return H5T_NATIVE_INT16; }
template <>
hid_t native_type<std::int32_t>() { return H5T_NATIVE_INT32; }
template <>
hid_t native_type<std::uint64_t>() { return H5T_NATIVE_UINT64; }
template <>
hid_t native_type<double>() { return H5T_NATIVE_DOUBLE; }

// No timestamps in object headers: the same input gives the same bytes.
Handle creation_properties(hid_t cls) {
  Handle p(check(H5Pcreate(cls), "property list"));
  check_status(H5Pset_obj_track_times(p.get(), false), "object times");
  return p;
}

// Every link on the way to an object must be a hard link, as the writer makes them: an
// external link would make HDF5 open another file named by the archive, a soft link point
// elsewhere in it (docs/SECURITY.md).
void check_hard_links(hid_t parent, const std::string& path) {
  for (std::size_t slash = path.find('/');; slash = path.find('/', slash + 1)) {
    const std::string prefix = path.substr(0, slash);
    H5L_info_t info{};
    if (H5Lget_info(parent, prefix.c_str(), &info, H5P_DEFAULT) < 0) fail("cannot open '" + path + "'");
    if (info.type != H5L_TYPE_HARD) throw ArchiveError("'" + prefix + "' is a soft or external link, not an object (corrupt?)");
    if (slash == std::string::npos) return;
  }
}

}  // namespace

Handle open_dataset(hid_t parent, const std::string& name) {
  check_hard_links(parent, name);
  return Handle(check(H5Dopen2(parent, name.c_str(), H5P_DEFAULT), "cannot open dataset '" + name + "'"));
}

namespace {

// The length of a dataset's 1-D dataspace (any other rank is an error).
hsize_t one_dimension(hid_t space, const std::string& name) {
  if (H5Sget_simple_extent_ndims(space) != 1) throw ArchiveError("dataset '" + name + "': expected one dimension");
  hsize_t n = 0;
  H5Sget_simple_extent_dims(space, &n, nullptr);
  return n;
}

// Before a dataset's length sizes an allocation: every one of its `n` elements must be stored
// in the file. The writer writes every element, so a chunk that was never written (HDF5 reads
// it as zeros, unchecked) is damage; and it keeps a small file from claiming 2^31 elements
// (an 8 GB allocation) with one chunk written and the rest absent.
//
// And what the stored bytes can honestly hold: only the filters the writer uses (shuffle,
// deflate, Fletcher-32: deflate inflates at most 1032:1), no chunk larger than
// kMaxChunkBytes (HDF5 allocates a whole chunk to read any element of it), no data kept in
// external files (the archive would name files for mocapz to read).
constexpr std::uint64_t kMaxDeflateRatio = 1032;
constexpr std::uint64_t kMaxChunkBytes = std::uint64_t(64) << 20;

void check_stored(hid_t ds, hsize_t n, const std::string& name) {
  Handle dcpl(check(H5Dget_create_plist(ds), "storage of " + name));
  if (H5Pget_external_count(dcpl.get()) != 0) throw ArchiveError("dataset '" + name + "': stored in external files (corrupt?)");
  const int filters = H5Pget_nfilters(dcpl.get());
  for (int i = 0; i < filters; ++i) {
    unsigned flags = 0;
    std::size_t values = 0;
    const H5Z_filter_t id = H5Pget_filter2(dcpl.get(), static_cast<unsigned>(i), &flags, &values, nullptr, 0, nullptr, nullptr);
    if (id != H5Z_FILTER_DEFLATE && id != H5Z_FILTER_SHUFFLE && id != H5Z_FILTER_FLETCHER32)
      throw ArchiveError("dataset '" + name + "': filter " + std::to_string(id) +
                         " is not one mocapz writes (shuffle, deflate, Fletcher-32)");
  }
  if (n == 0) return;
  Handle type(check(H5Dget_type(ds), "type of " + name));
  const std::size_t size = H5Tget_size(type.get());
  if (size == 0) throw ArchiveError("dataset '" + name + "': elements of no size");
  switch (H5Pget_layout(dcpl.get())) {
    case H5D_COMPACT:
      return;  // in the object header itself
    case H5D_CONTIGUOUS: {
      if (H5Dget_storage_size(ds) / size < n)
        throw ArchiveError("dataset '" + name + "': " + std::to_string(n) + " elements, fewer stored (corrupt?)");
      return;
    }
    case H5D_CHUNKED: {
      hsize_t chunk = 0, stored = 0;
      if (H5Pget_chunk(dcpl.get(), 1, &chunk) != 1 || chunk == 0) throw ArchiveError("dataset '" + name + "': bad chunking");
      Handle space(check(H5Dget_space(ds), "dataspace of " + name));
      check_status(H5Dget_num_chunks(ds, space.get(), &stored), "chunks of " + name);
      if (stored < n / chunk + (n % chunk != 0))
        throw ArchiveError("dataset '" + name + "': " + std::to_string(n) + " elements, not all stored (corrupt?)");
      if (chunk > kMaxChunkBytes / size)
        throw ArchiveError("dataset '" + name + "': chunks of " + std::to_string(chunk) + " elements of " +
                           std::to_string(size) + " bytes (mocapz reads chunks of at most 64 MB)");
      const std::uint64_t storage = H5Dget_storage_size(ds);
      if (storage < UINT64_MAX / kMaxDeflateRatio && n > kMaxDeflateRatio * storage / size + 1)
        throw ArchiveError("dataset '" + name + "': " + std::to_string(n) + " elements of " + std::to_string(size) +
                           " bytes cannot come from its " + std::to_string(storage) +
                           " stored bytes (deflate inflates at most 1032:1; corrupt?)");
      return;
    }
    default:
      throw ArchiveError("dataset '" + name + "': unexpected storage layout");
  }
}

}  // namespace

Handle& Handle::operator=(Handle&& o) noexcept {
  if (this != &o) {
    close();
    id_ = o.id_;
    o.id_ = H5I_INVALID_HID;
  }
  return *this;
}

void Handle::close() {
  if (id_ >= 0) {
    H5Idec_ref(id_);
    id_ = H5I_INVALID_HID;
  }
}

void quiet_hdf5_errors() {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  // No filter plugins (shared libraries HDF5 would load for a filter id an archive names):
  // mocapz needs none, and an archive must not choose code to run.
  H5PLset_loading_state(0);
}

Handle create_file(const std::string& path) {
  quiet_hdf5_errors();
  Handle fcpl = creation_properties(H5P_FILE_CREATE);
  // The HDF5 1.10 object format: its chunk indexes (single chunk, fixed array) take a few
  // bytes where 1.8's B-trees took 48 KB per archive. Readable by HDF5 >= 1.10 (h5py too).
  Handle fapl(check(H5Pcreate(H5P_FILE_ACCESS), "file access properties"));
  check_status(H5Pset_libver_bounds(fapl.get(), H5F_LIBVER_V110, H5F_LIBVER_V110), "file format version");
  return Handle(check(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, fcpl.get(), fapl.get()), "cannot create " + path));
}

Handle open_file(const std::string& path) {
  quiet_hdf5_errors();
  if (H5Fis_hdf5(path.c_str()) <= 0) {
    H5Eclear2(H5E_DEFAULT);
    throw ArchiveError("not an HDF5 file (or unreadable)");  // the caller names the file
  }
  return Handle(check(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), "cannot open the file"));
}

Handle create_group(hid_t parent, const std::string& name) {
  Handle gcpl = creation_properties(H5P_GROUP_CREATE);
  return Handle(check(H5Gcreate2(parent, name.c_str(), H5P_DEFAULT, gcpl.get(), H5P_DEFAULT), "cannot create group " + name));
}

Handle open_group(hid_t parent, const std::string& name) {
  return Handle(check(H5Gopen2(parent, name.c_str(), H5P_DEFAULT), "missing group '" + name + "'"));
}

bool exists(hid_t parent, const std::string& path) {
  // Link by link, as H5Lexists needs every parent to exist.
  std::size_t pos = 0;
  while (true) {
    const std::size_t slash = path.find('/', pos);
    const std::string prefix = path.substr(0, slash);
    const htri_t r = H5Lexists(parent, prefix.c_str(), H5P_DEFAULT);
    H5L_info_t info{};
    // Only hard links count (see check_hard_links): what an external or soft link names is
    // not followed.
    if (r <= 0 || H5Lget_info(parent, prefix.c_str(), &info, H5P_DEFAULT) < 0 || info.type != H5L_TYPE_HARD) {
      H5Eclear2(H5E_DEFAULT);
      return false;
    }
    if (slash == std::string::npos) return true;
    pos = slash + 1;
  }
}

namespace {
// At most `limit` elements per chunk, as few chunks as that allows, all of one size: HDF5
// stores a partial last chunk of an uncompressed dataset at full size, so equal chunks waste
// less than one element per chunk instead of up to a whole chunk (12 KB of the shared data's
// 1.7 MB motion stream). Deflated chunks keep the plain split: the padding deflates to
// nothing and smaller chunks deflate worse (+3 KB of codebooks measured).
hsize_t balanced_chunk(hsize_t n, hsize_t limit) {
  limit = std::max<hsize_t>(1, std::min(n, limit));
  const hsize_t chunks = (n + limit - 1) / limit;
  return std::max<hsize_t>(1, (n + chunks - 1) / chunks);
}
}  // namespace

template <typename T>
void write_vector(hid_t parent, const std::string& name, const std::vector<T>& values, const Storage& storage) {
  const hsize_t n = values.size();
  Handle space(check(H5Screate_simple(1, &n, nullptr), "dataspace"));
  Handle dcpl = creation_properties(H5P_DATASET_CREATE);
  if (n > 0) {
    const hsize_t chunk =
        storage.compress ? std::max<hsize_t>(1, std::min<hsize_t>(n, storage.chunk)) : balanced_chunk(n, storage.chunk);
    check_status(H5Pset_chunk(dcpl.get(), 1, &chunk), "chunking");
    if (storage.compress) {
      check_status(H5Pset_shuffle(dcpl.get()), "shuffle filter");
      check_status(H5Pset_deflate(dcpl.get(), 6), "deflate filter");
    }
    check_status(H5Pset_fletcher32(dcpl.get()), "checksum filter");
  }
  Handle ds(check(H5Dcreate2(parent, name.c_str(), native_type<T>(), space.get(), H5P_DEFAULT, dcpl.get(), H5P_DEFAULT),
                  "cannot create dataset " + name));
  if (n > 0) check_status(H5Dwrite(ds.get(), native_type<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()), "cannot write " + name);
}

void write_table(hid_t parent, const std::string& name, std::size_t rows, const std::vector<TableColumn>& columns) {
  std::size_t row_bytes = 0;
  for (const TableColumn& c : columns) row_bytes += H5Tget_size(c.type);
  Handle type(check(H5Tcreate(H5T_COMPOUND, row_bytes), "table type"));
  std::vector<unsigned char> bytes(rows * row_bytes);
  std::size_t at = 0;
  for (const TableColumn& c : columns) {
    const std::size_t size = H5Tget_size(c.type);
    check_status(H5Tinsert(type.get(), c.name.c_str(), at, c.type), "table column " + c.name);
    for (std::size_t r = 0; r < rows; ++r)
      std::memcpy(bytes.data() + r * row_bytes + at, static_cast<const unsigned char*>(c.values) + r * size, size);
    at += size;
  }
  const hsize_t n = rows;
  Handle space(check(H5Screate_simple(1, &n, nullptr), "dataspace"));
  Handle dcpl = creation_properties(H5P_DATASET_CREATE);
  if (n > 0) {  // as write_vector: shuffled (by byte of the row), deflated, checksummed
    const hsize_t chunk = std::min<hsize_t>(n, 65536);
    check_status(H5Pset_chunk(dcpl.get(), 1, &chunk), "chunking");
    check_status(H5Pset_shuffle(dcpl.get()), "shuffle filter");
    check_status(H5Pset_deflate(dcpl.get(), 6), "deflate filter");
    check_status(H5Pset_fletcher32(dcpl.get()), "checksum filter");
  }
  Handle ds(check(H5Dcreate2(parent, name.c_str(), type.get(), space.get(), H5P_DEFAULT, dcpl.get(), H5P_DEFAULT),
                  "cannot create dataset " + name));
  if (n > 0) check_status(H5Dwrite(ds.get(), type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, bytes.data()), "cannot write " + name);
}

StoredTable read_stored_table(const StoredDataset& table, const std::string& name) {
  const hid_t ds = table.dataset.get();
  Handle type(check(H5Dget_type(ds), "type of " + name));
  if (H5Tget_class(type.get()) != H5T_COMPOUND) throw ArchiveError("dataset '" + name + "': expected a table (compound rows)");
  // Numbers only: a member of variable length would have HDF5 allocate memory into the rows.
  for (int i = 0; i < H5Tget_nmembers(type.get()); ++i) {
    const H5T_class_t c = H5Tget_member_class(type.get(), static_cast<unsigned>(i));
    if (c != H5T_INTEGER && c != H5T_FLOAT) throw ArchiveError("dataset '" + name + "': a column that is not numbers (corrupt?)");
  }
  // Read as stored, no conversion (a native compound type, aligned, made HDF5 convert every
  // member of every row: 2.8 M instructions for 500); read_column_into converts one member.
  StoredTable t;
  t.row_type = std::move(type);
  t.length = table.length;
  t.rows.resize(table.length * H5Tget_size(t.row_type.get()));  // (the caller checked it against the memory limit)
  // A checksum mismatch (Fletcher-32) makes this read fail: corruption is never silent.
  if (table.length > 0)
    check_status(H5Dread(ds, t.row_type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, t.rows.data()),
                 "cannot read dataset '" + name + "' (corrupt?)");
  return t;
}

void read_column_into(const StoredTable& table, const std::string& name, const std::string& column, hid_t native,
                      std::uint64_t first, std::uint64_t count, void* out) {
  const std::string shown = "dataset '" + name + "', column '" + column + "'";
  if (first > table.length || count > table.length - first)
    throw ArchiveError(shown + ": range [" + std::to_string(first) + ", " + std::to_string(first + count) +
                       ") is outside its " + std::to_string(table.length) + " rows");
  const int index = H5Tget_member_index(table.row_type.get(), column.c_str());
  if (index < 0) {
    H5Eclear2(H5E_DEFAULT);
    throw ArchiveError(shown + ": missing");
  }
  const auto member_index = static_cast<unsigned>(index);
  Handle member(check(H5Tget_member_type(table.row_type.get(), member_index), "type of " + shown));
  if (H5Tget_class(member.get()) != H5Tget_class(native)) throw ArchiveError(shown + ": unexpected element type");
  if (count == 0) return;
  // The member's values side by side, then converted in place by HDF5 (a no-op when the
  // types agree), as a dataset's elements are when read.
  const std::size_t from = H5Tget_size(member.get()), to = H5Tget_size(native);
  const std::size_t row = H5Tget_size(table.row_type.get()), at = H5Tget_member_offset(table.row_type.get(), member_index);
  if (from == 0 || at > row || from > row - at) throw ArchiveError(shown + ": outside its row (corrupt?)");
  std::vector<unsigned char> values(count * std::max(from, to));
  for (std::uint64_t i = 0; i < count; ++i)
    std::memcpy(values.data() + i * from, table.rows.data() + (first + i) * row + at, from);
  check_status(H5Tconvert(member.get(), native, count, values.data(), nullptr, H5P_DEFAULT), "cannot convert " + shown);
  std::memcpy(out, values.data(), count * to);
}

std::uint64_t dataset_length(hid_t parent, const std::string& name) {
  Handle ds = open_dataset(parent, name);
  Handle space(check(H5Dget_space(ds.get()), "dataspace of " + name));
  const hsize_t n = one_dimension(space.get(), name);
  return n;
}

std::uint64_t dataset_storage_bytes(hid_t parent, const std::string& name) {
  Handle ds = open_dataset(parent, name);
  return H5Dget_storage_size(ds.get());
}

StoredDataset open_stored_dataset(hid_t parent, const std::string& name) {
  return open_stored_dataset(open_dataset(parent, name), name);
}

StoredDataset open_stored_dataset(Handle dataset, const std::string& name) {
  StoredDataset d{std::move(dataset), 0};
  Handle space(check(H5Dget_space(d.dataset.get()), "dataspace of " + name));
  d.length = one_dimension(space.get(), name);
  check_stored(d.dataset.get(), d.length, name);
  return d;
}

void read_range_into(const StoredDataset& stored, const std::string& name, hid_t native, std::uint64_t first,
                     std::uint64_t count, void* out) {
  const hid_t ds = stored.dataset.get();
  const std::uint64_t n = stored.length;
  if (first > n || count > n - first)
    throw ArchiveError("dataset '" + name + "': range [" + std::to_string(first) + ", " + std::to_string(first + count) +
                       ") is outside its " + std::to_string(n) + " elements");
  Handle type(check(H5Dget_type(ds), "type of " + name));
  if (H5Tget_class(type.get()) != H5Tget_class(native)) throw ArchiveError("dataset '" + name + "': unexpected element type");
  if (count == 0) return;
  Handle space(check(H5Dget_space(ds), "dataspace of " + name));
  const hsize_t start = first, size = count;
  check_status(H5Sselect_hyperslab(space.get(), H5S_SELECT_SET, &start, nullptr, &size, nullptr), "selection");
  Handle memory(check(H5Screate_simple(1, &size, nullptr), "dataspace"));
  // A checksum mismatch (Fletcher-32) makes this read fail: corruption is never silent.
  check_status(H5Dread(ds, native, memory.get(), space.get(), H5P_DEFAULT, out),
               "cannot read dataset '" + name + "' (corrupt?)");
}

void read_range_into(hid_t parent, const std::string& name, hid_t native, std::uint64_t first, std::uint64_t count,
                     void* out) {
  read_range_into(open_stored_dataset(parent, name), name, native, first, count, out);
}

template <typename T>
std::vector<T> read_range(hid_t parent, const std::string& name, std::uint64_t first, std::uint64_t count) {
  // Checked before the allocation: a range the file does not hold sizes nothing.
  const StoredDataset stored = open_stored_dataset(parent, name);
  if (first > stored.length || count > stored.length - first)
    throw ArchiveError("dataset '" + name + "': range [" + std::to_string(first) + ", " + std::to_string(first + count) +
                       ") is outside its " + std::to_string(stored.length) + " elements");
  std::vector<T> out(count);
  read_range_into(stored, name, native_type<T>(), first, count, out.data());
  return out;
}

template <typename T>
std::vector<T> read_vector(hid_t parent, const std::string& name) {
  return read_range<T>(parent, name, 0, dataset_length(parent, name));
}

#define MOCAPZ_INSTANTIATE(T)                                                                          \
  template void write_vector<T>(hid_t, const std::string&, const std::vector<T>&, const Storage&);    \
  template std::vector<T> read_vector<T>(hid_t, const std::string&);                                  \
  template std::vector<T> read_range<T>(hid_t, const std::string&, std::uint64_t, std::uint64_t);
MOCAPZ_INSTANTIATE(std::uint8_t)
MOCAPZ_INSTANTIATE(std::int16_t)
MOCAPZ_INSTANTIATE(std::int32_t)
MOCAPZ_INSTANTIATE(std::uint64_t)
MOCAPZ_INSTANTIATE(double)
#undef MOCAPZ_INSTANTIATE

// Long texts (the manifest, skeletons) are bytes: chunked, deflated and checksummed like
// every other dataset (HDF5 cannot filter variable-length strings).
void write_string(hid_t parent, const std::string& name, const std::string& text) {
  write_vector(parent, name, std::vector<std::uint8_t>(text.begin(), text.end()));
  Handle ds = open_dataset(parent, name);
  set_attribute(ds.get(), "encoding", std::string("utf-8 text stored as bytes"));
}

namespace {
// Short strings as fixed-length (NUL-padded) elements: chunked and checksummed too.
Handle fixed_string_type(std::size_t size) {
  Handle t(check(H5Tcopy(H5T_C_S1), "string type"));
  check_status(H5Tset_size(t.get(), std::max<std::size_t>(1, size)), "string type");
  check_status(H5Tset_strpad(t.get(), H5T_STR_NULLPAD), "string type");
  check_status(H5Tset_cset(t.get(), H5T_CSET_UTF8), "string type");
  return t;
}
}  // namespace

bool stores_strings(hid_t dataset, const std::string& name) {
  Handle file_type(check(H5Dget_type(dataset), "type of " + name));
  return H5Tget_class(file_type.get()) == H5T_STRING;
}

// A 1-D fixed-length string dataset, checked as read_strings needs.
StoredStrings open_stored_strings(hid_t parent, const std::string& name) {
  return open_stored_strings(open_dataset(parent, name), name);
}

StoredStrings open_stored_strings(Handle dataset, const std::string& name) {
  StoredStrings d;
  d.dataset = std::move(dataset);
  Handle file_type(check(H5Dget_type(d.dataset.get()), "type of " + name));
  if (H5Tget_class(file_type.get()) != H5T_STRING || H5Tis_variable_str(file_type.get()) != 0)
    throw ArchiveError("dataset '" + name + "': expected fixed-length strings");
  d.space = Handle(check(H5Dget_space(d.dataset.get()), "dataspace of " + name));
  if (H5Sget_simple_extent_ndims(d.space.get()) != 1) throw ArchiveError("dataset '" + name + "': expected one dimension");
  hsize_t n = 0;
  H5Sget_simple_extent_dims(d.space.get(), &n, nullptr);
  d.length = n;
  d.size = H5Tget_size(file_type.get());
  if (d.size == 0 || d.size > (1u << 20)) throw ArchiveError("dataset '" + name + "': implausible string size");
  check_stored(d.dataset.get(), n, name);
  d.type = fixed_string_type(d.size);
  return d;
}

void write_strings(hid_t parent, const std::string& name, const std::vector<std::string>& texts) {
  std::size_t size = 1;
  for (const std::string& t : texts) size = std::max(size, t.size());
  Handle type = fixed_string_type(size);
  const hsize_t n = texts.size();
  Handle space(check(H5Screate_simple(1, &n, nullptr), "dataspace"));
  Handle dcpl = creation_properties(H5P_DATASET_CREATE);
  if (n > 0) {
    const hsize_t chunk = std::max<hsize_t>(1, std::min<hsize_t>(n, std::max<std::size_t>(1, 65536 / size)));
    check_status(H5Pset_chunk(dcpl.get(), 1, &chunk), "chunking");
    check_status(H5Pset_deflate(dcpl.get(), 6), "deflate filter");
    check_status(H5Pset_fletcher32(dcpl.get()), "checksum filter");
  }
  Handle ds(check(H5Dcreate2(parent, name.c_str(), type.get(), space.get(), H5P_DEFAULT, dcpl.get(), H5P_DEFAULT),
                  "cannot create dataset " + name));
  std::string buffer(size * texts.size(), '\0');
  for (std::size_t i = 0; i < texts.size(); ++i) std::copy(texts[i].begin(), texts[i].end(), buffer.begin() + i * size);
  if (n > 0) check_status(H5Dwrite(ds.get(), type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, buffer.data()), "cannot write " + name);
}

std::string fixed_string_value(const char* p, std::size_t size) {
  while (size > 0 && p[size - 1] == '\0') --size;
  return std::string(p, size);
}

std::vector<std::string> read_strings(const StoredStrings& stored, const std::string& name, std::uint64_t first,
                                      std::uint64_t count, std::uint64_t max_bytes) {
  const std::uint64_t n = stored.length;
  const std::size_t size = stored.size;
  if (first > n || count > n - first)
    throw ArchiveError("dataset '" + name + "': strings [" + std::to_string(first) + ", " + std::to_string(first + count) +
                       ") are outside its " + std::to_string(n));
  // The read buffer is count x size bytes (size up to 1 MB): within the memory limit first.
  if (count > max_bytes / size)
    throw ArchiveError("dataset '" + name + "': " + std::to_string(count) + " strings of " + std::to_string(size) +
                       " bytes are more than the memory limit of " + std::to_string(max_bytes) + " bytes (--max-memory)");
  std::vector<std::string> out;
  if (count == 0) return out;
  const hsize_t start = first, size_n = count;
  check_status(H5Sselect_hyperslab(stored.space.get(), H5S_SELECT_SET, &start, nullptr, &size_n, nullptr), "selection");
  Handle memory(check(H5Screate_simple(1, &size_n, nullptr), "dataspace"));
  std::string buffer(size * count, '\0');
  check_status(H5Dread(stored.dataset.get(), stored.type.get(), memory.get(), stored.space.get(), H5P_DEFAULT, buffer.data()),
               "cannot read dataset '" + name + "' (corrupt?)");
  out.reserve(count);
  for (hsize_t i = 0; i < count; ++i) {
    out.push_back(fixed_string_value(buffer.data() + i * size, size));
  }
  return out;
}

std::vector<std::string> read_strings(hid_t parent, const std::string& name, std::uint64_t first, std::uint64_t count,
                                      std::uint64_t max_bytes) {
  return read_strings(open_stored_strings(parent, name), name, first, count, max_bytes);
}

std::vector<std::string> read_strings(hid_t parent, const std::string& name) {
  return read_strings(parent, name, 0, dataset_length(parent, name));
}

std::string read_string_at(hid_t parent, const std::string& name, std::uint64_t index) {
  if (index >= dataset_length(parent, name)) throw ArchiveError("dataset '" + name + "': no element " + std::to_string(index));
  return read_strings(parent, name, index, 1).at(0);
}

void set_attribute(hid_t object, const std::string& name, const std::string& value) {
  Handle type(check(H5Tcopy(H5T_C_S1), "string type"));
  check_status(H5Tset_size(type.get(), std::max<std::size_t>(1, value.size())), "string type");
  check_status(H5Tset_cset(type.get(), H5T_CSET_UTF8), "string type");
  Handle space(check(H5Screate(H5S_SCALAR), "dataspace"));
  Handle attr(check(H5Acreate2(object, name.c_str(), type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT), "attribute " + name));
  std::string padded = value.empty() ? std::string(1, '\0') : value;
  check_status(H5Awrite(attr.get(), type.get(), padded.data()), "attribute " + name);
}

void set_attribute(hid_t object, const std::string& name, std::int64_t value) {
  Handle space(check(H5Screate(H5S_SCALAR), "dataspace"));
  Handle attr(check(H5Acreate2(object, name.c_str(), H5T_NATIVE_INT64, space.get(), H5P_DEFAULT, H5P_DEFAULT), "attribute " + name));
  check_status(H5Awrite(attr.get(), H5T_NATIVE_INT64, &value), "attribute " + name);
}

void set_attribute(hid_t object, const std::string& name, double value) {
  Handle space(check(H5Screate(H5S_SCALAR), "dataspace"));
  Handle attr(check(H5Acreate2(object, name.c_str(), H5T_NATIVE_DOUBLE, space.get(), H5P_DEFAULT, H5P_DEFAULT), "attribute " + name));
  check_status(H5Awrite(attr.get(), H5T_NATIVE_DOUBLE, &value), "attribute " + name);
}

namespace {
Handle open_attribute(hid_t object, const std::string& name) {
  if (H5Aexists(object, name.c_str()) <= 0) {
    H5Eclear2(H5E_DEFAULT);
    throw ArchiveError("missing attribute '" + name + "'");
  }
  Handle attr(check(H5Aopen(object, name.c_str(), H5P_DEFAULT), "attribute " + name));
  // H5Aread writes every element: one value is read into one value's room.
  Handle space(check(H5Aget_space(attr.get()), "dataspace of attribute " + name));
  if (H5Sget_simple_extent_npoints(space.get()) != 1) throw ArchiveError("attribute '" + name + "': expected one value");
  return attr;
}
}  // namespace

std::string get_string_attribute(hid_t object, const std::string& name) {
  Handle attr = open_attribute(object, name);
  Handle type(check(H5Aget_type(attr.get()), "attribute type"));
  if (H5Tget_class(type.get()) != H5T_STRING || H5Tis_variable_str(type.get()) > 0)
    throw ArchiveError("attribute '" + name + "': expected a fixed-length string");
  const std::size_t size = H5Tget_size(type.get());
  std::string value(size, '\0');
  check_status(H5Aread(attr.get(), type.get(), value.data()), "attribute " + name);
  value.resize(std::strlen(value.c_str()));
  return value;
}

std::int64_t get_integer_attribute(hid_t object, const std::string& name) {
  Handle attr = open_attribute(object, name);
  Handle type(check(H5Aget_type(attr.get()), "attribute type"));
  if (H5Tget_class(type.get()) != H5T_INTEGER) throw ArchiveError("attribute '" + name + "': expected an integer");
  std::int64_t value = 0;
  check_status(H5Aread(attr.get(), H5T_NATIVE_INT64, &value), "attribute " + name);
  return value;
}

double get_double_attribute(hid_t object, const std::string& name) {
  Handle attr = open_attribute(object, name);
  Handle type(check(H5Aget_type(attr.get()), "attribute type"));
  if (H5Tget_class(type.get()) != H5T_FLOAT) throw ArchiveError("attribute '" + name + "': expected a number");
  double value = 0;
  check_status(H5Aread(attr.get(), H5T_NATIVE_DOUBLE, &value), "attribute " + name);
  return value;
}

void describe(hid_t parent, const std::string& dataset, const std::string& description) {
  Handle ds = open_dataset(parent, dataset);
  set_attribute(ds.get(), "description", description);
}

}  // namespace mocapz::archive
