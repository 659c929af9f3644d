// The archive file as an ArchiveSource: each call is the matching read of archive/hdf5.hpp
// on the path from the root.
#include <filesystem>
#include <map>

#include "source.hpp"

namespace mocapz::archive {
namespace {

class Hdf5Source final : public ArchiveSource {
 public:
  explicit Hdf5Source(const std::string& path) : path_(path), file_(open_file(path)) {}

  bool exists(const std::string& path) override { return archive::exists(file_.get(), path); }
  std::uint64_t length(const std::string& dataset) override {
    if (const auto [table, column] = table_column(dataset); !column.empty()) return numbers(table).length;
    open(dataset);
    const auto it = strings_.find(dataset);
    return it != strings_.end() ? it->second.length : open_.at(dataset).length;
  }
  std::uint64_t storage_bytes(const std::string& dataset) override {
    return dataset_storage_bytes(file_.get(), dataset);
  }
  std::uint64_t file_bytes() override { return std::filesystem::file_size(path_); }

  void read(const std::string& dataset, Element type, std::uint64_t first, std::uint64_t count, void* out) override {
    const hid_t native = type == Element::U8    ? H5T_NATIVE_UINT8
                         : type == Element::I16 ? H5T_NATIVE_INT16
                         : type == Element::I32 ? H5T_NATIVE_INT32
                         : type == Element::U64 ? H5T_NATIVE_UINT64
                                                : H5T_NATIVE_DOUBLE;
    if (const auto [table, column] = table_column(dataset); !column.empty())
      return read_column_into(rows_of(table), table, column, native, first, count, out);
    read_range_into(numbers(dataset), dataset, native, first, count, out);
  }
  std::vector<std::string> read_strings(const std::string& dataset, std::uint64_t first, std::uint64_t count) override {
    return archive::read_strings(strings(dataset), dataset, first, count, memory_limit());
  }

  std::string string_attribute(const std::string& object, const std::string& name) override {
    return get_string_attribute(open_object(object).get(), name);
  }
  std::int64_t integer_attribute(const std::string& object, const std::string& name) override {
    return get_integer_attribute(open_object(object).get(), name);
  }
  double double_attribute(const std::string& object, const std::string& name) override {
    return get_double_attribute(open_object(object).get(), name);
  }

 private:
  // "motions/table.frames": the member `frames` of the table (compound) dataset
  // "motions/table" (format 8); {name, ""} for a dataset of its own.
  static std::pair<std::string, std::string> table_column(const std::string& dataset) {
    const std::size_t dot = dataset.find('.', dataset.rfind('/') + 1);
    if (dot == std::string::npos) return {dataset, ""};
    return {dataset.substr(0, dot), dataset.substr(dot + 1)};
  }
  // A table's rows, read at its first column's read.
  const StoredTable& rows_of(const std::string& table) {
    if (const auto it = tables_.find(table); it != tables_.end()) return it->second;
    const StoredDataset& stored = numbers(table);
    Handle type(H5Dget_type(stored.dataset.get()));
    check_allocation(table, stored.length, type ? H5Tget_size(type.get()) : 1);
    return tables_.emplace(table, read_stored_table(stored, table)).first->second;
  }
  // Each dataset opened (and its storage checked) once, as numbers or as strings by its
  // stored type: the reader asks for a dataset's length, then reads it, often several ranges
  // of it (a string dataset too: a motion's layout is one of them, read per motion).
  void open(const std::string& dataset) {
    if (open_.contains(dataset) || strings_.contains(dataset)) return;
    Handle ds = open_in_group(dataset);
    if (stores_strings(ds.get(), dataset))
      strings_.emplace(dataset, open_stored_strings(std::move(ds), dataset));
    else
      open_.emplace(dataset, open_stored_dataset(std::move(ds), dataset));
  }
  const StoredDataset& numbers(const std::string& dataset) {
    open(dataset);
    const auto it = open_.find(dataset);
    if (it == open_.end()) throw ArchiveError("dataset '" + dataset + "': unexpected element type (strings)");
    return it->second;
  }
  const StoredStrings& strings(const std::string& dataset) {
    open(dataset);
    const auto it = strings_.find(dataset);
    if (it == strings_.end()) throw ArchiveError("dataset '" + dataset + "': expected fixed-length strings");
    return it->second;
  }

  // A dataset from its group's handle (the group opened and its links checked once): one
  // link resolved and checked a dataset, not each of its path's (a one-motion extract
  // checked 55 links for its 24 datasets). Anything unexpected goes the whole path's way
  // (open_dataset), which says what is wrong in the same words as before.
  Handle open_in_group(const std::string& dataset) {
    const std::size_t slash = dataset.rfind('/');
    if (slash == std::string::npos) return open_dataset(file_.get(), dataset);
    const hid_t group = group_handle(dataset.substr(0, slash));
    const std::string leaf = dataset.substr(slash + 1);
    H5L_info_t info{};
    if (group >= 0 && H5Lget_info(group, leaf.c_str(), &info, H5P_DEFAULT) >= 0 && info.type == H5L_TYPE_HARD) {
      Handle ds(H5Dopen2(group, leaf.c_str(), H5P_DEFAULT));
      if (ds) return ds;
    }
    H5Eclear2(H5E_DEFAULT);
    return open_dataset(file_.get(), dataset);
  }
  // The group at `path` (every link on the way a hard one), or -1.
  hid_t group_handle(const std::string& path) {
    auto it = groups_.find(path);
    if (it == groups_.end()) {
      Handle g;
      if (archive::exists(file_.get(), path)) g = Handle(H5Gopen2(file_.get(), path.c_str(), H5P_DEFAULT));
      H5Eclear2(H5E_DEFAULT);
      it = groups_.emplace(path, std::move(g)).first;
    }
    return it->second ? it->second.get() : -1;
  }
  // The object whose attributes are read, opened once.
  const Handle& open_object(const std::string& object) {
    if (const auto it = objects_.find(object); it != objects_.end()) return it->second;
    if (object != "." && !archive::exists(file_.get(), object)) throw ArchiveError("missing '" + object + "'");
    Handle h(H5Oopen(file_.get(), object.c_str(), H5P_DEFAULT));
    if (!h) {
      H5Eclear2(H5E_DEFAULT);
      throw ArchiveError("cannot open '" + object + "'");
    }
    return objects_.emplace(object, std::move(h)).first->second;
  }

  std::string path_;
  Handle file_;
  std::map<std::string, StoredDataset> open_;  // closed before file_ (declared after it)
  std::map<std::string, StoredStrings> strings_;
  std::map<std::string, Handle> groups_;   // (a handle of none: not a group reached by hard links)
  std::map<std::string, Handle> objects_;
  std::map<std::string, StoredTable> tables_;
};

}  // namespace

std::unique_ptr<ArchiveSource> open_hdf5_source(const std::string& path) { return std::make_unique<Hdf5Source>(path); }

}  // namespace mocapz::archive
