// Fuzz target for the archive file through HDF5: fuzz_archive's mutations (the same input
// grammar, see fuzz_archive.cpp) applied to a real file (a copy of
// tests/fuzz/seed_archive.mcz.h5) through the HDF5 API — the file stays valid HDF5 with its
// checksums recomputed, so our code, not the HDF5 library, sees bad data — then the file
// opened with ArchiveReader and used as the CLI does (archive_fuzz.hpp). What it adds to
// fuzz_archive: the HDF5 layer (archive/hdf5.cpp, hdf5_source.cpp: type classes, ranks,
// unstored chunks, strings, attributes as HDF5 reports them), and a sixth property (the
// fifth, no write outside extract's folder, is fuzz_archive's too): no HDF5 object (file,
// group, dataset, attribute) is left open afterwards. An HDF5 round trip per
// input makes it ~150 executions/s (fuzz_archive: thousands), see docs/RELIABILITY.md.
#include <fcntl.h>
#include <hdf5.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include <tbb/global_control.h>

#include "archive/archive.hpp"
#include "archive/hdf5.hpp"
#include "codec/markers.hpp"
#include "archive_fuzz.hpp"

#ifndef MOCAPZ_FUZZ_SEED_ARCHIVE
#define MOCAPZ_FUZZ_SEED_ARCHIVE "tests/fuzz/seed_archive.mcz.h5"
#endif

using namespace mocapz_fuzz;

namespace {

// ---- the seed, loaded once ------------------------------------------------------------

struct Object {
  std::string path;  // from the root, e.g. "motions/stream"
  bool dataset = false;
  std::vector<std::string> attributes;
};

struct Seed {
  std::string bytes;
  std::vector<Object> objects;   // every group and dataset but the root (index 0 is the root)
  std::vector<int> datasets;     // indices into objects
  std::vector<int> groups;
  std::string path;              // the scratch file every input is written to
};

herr_t collect_attribute(hid_t, const char* name, const H5A_info_t*, void* data) {
  static_cast<std::vector<std::string>*>(data)->push_back(name);
  return 0;
}

herr_t collect_object(hid_t, const char* name, const H5O_info_t* info, void* data) {
  auto* seed = static_cast<Seed*>(data);
  Object o;
  o.path = name;
  o.dataset = info->type == H5O_TYPE_DATASET;
  if (info->type != H5O_TYPE_DATASET && info->type != H5O_TYPE_GROUP) return 0;
  seed->objects.push_back(o);
  return 0;
}

std::string read_file(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) {
    std::fprintf(stderr, "fuzz_archive: cannot read the seed archive %s (set MOCAPZ_FUZZ_ARCHIVE_SEED)\n", path.c_str());
    std::exit(1);
  }
  std::string out;
  char buffer[65536];
  for (std::size_t n; (n = std::fread(buffer, 1, sizeof buffer, f)) > 0;) out.append(buffer, n);
  std::fclose(f);
  return out;
}

void write_scratch(const std::string& path, const std::string& bytes) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
  if (fd < 0 || ::write(fd, bytes.data(), bytes.size()) != static_cast<ssize_t>(bytes.size()) || ::close(fd) != 0) {
    std::fprintf(stderr, "fuzz_archive: cannot write %s\n", path.c_str());
    std::abort();
  }
}

const Seed& seed() {
  static const Seed s = [] {
    Seed s;
    const char* env = std::getenv("MOCAPZ_FUZZ_ARCHIVE_SEED");
    s.bytes = read_file(env && *env ? env : MOCAPZ_FUZZ_SEED_ARCHIVE);
    const char* dir = std::getenv("MOCAPZ_FUZZ_SCRATCH");
    s.path = std::string(dir && *dir ? dir : "/dev/shm") + "/mocapz-fuzz-archive-" + std::to_string(::getpid()) + ".h5";
    write_scratch(s.path, s.bytes);
    archive::quiet_hdf5_errors();
    const hid_t f = H5Fopen(s.path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    if (f < 0) {
      std::fprintf(stderr, "fuzz_archive: the seed archive is not an HDF5 file\n");
      std::exit(1);
    }
    s.objects.push_back({".", false, {}});
    H5Ovisit2(f, H5_INDEX_NAME, H5_ITER_INC, collect_object, &s, H5O_INFO_BASIC);
    // H5Ovisit reports the root as "." first: keep one.
    s.objects.erase(std::remove_if(s.objects.begin() + 1, s.objects.end(), [](const Object& o) { return o.path == "."; }),
                    s.objects.end());
    for (std::size_t i = 0; i < s.objects.size(); ++i) {
      Object& o = s.objects[i];
      const hid_t obj = H5Oopen(f, o.path.c_str(), H5P_DEFAULT);
      H5Aiterate2(obj, H5_INDEX_NAME, H5_ITER_INC, nullptr, collect_attribute, &o.attributes);
      H5Oclose(obj);
      if (i > 0) (o.dataset ? s.datasets : s.groups).push_back(static_cast<int>(i));
    }
    H5Fclose(f);
    std::remove(s.path.c_str());  // libFuzzer leaves with _Exit: no atexit clean-up
    if (std::getenv("MOCAPZ_FUZZ_VERBOSE")) {
      for (const Object& o : s.objects) {
        std::fprintf(stderr, "%s %s:", o.dataset ? "dataset" : "group", o.path.c_str());
        for (const std::string& a : o.attributes) std::fprintf(stderr, " %s", a.c_str());
        std::fprintf(stderr, "\n");
      }
    }
    return s;
  }();
  return s;
}
// ---- HDF5 helpers for the mutations (failures just skip the operation) ----------------

struct H {  // a minimal owner, closing with H5Idec_ref like archive::Handle
  hid_t id = -1;
  H() = default;
  explicit H(hid_t i) : id(i) {}
  H(const H&) = delete;
  H& operator=(const H&) = delete;
  H& operator=(H&& o) noexcept {
    std::swap(id, o.id);
    return *this;
  }
  ~H() {
    if (id >= 0) H5Idec_ref(id);
  }
  explicit operator bool() const { return id >= 0; }
};

// A dataset's elements as raw bytes in its native memory type.
struct Raw {
  H mem_type;
  std::size_t element = 0;
  hsize_t n = 0;
  int rank = 0;
  H5T_class_t cls = H5T_NO_CLASS;
  bool variable_string = false;
  std::string bytes;
  H dcpl;
};

bool read_raw(hid_t file, const std::string& path, Raw& raw, hsize_t limit = 1 << 16) {
  H ds(H5Dopen2(file, path.c_str(), H5P_DEFAULT));
  if (!ds) return false;
  H space(H5Dget_space(ds.id));
  H file_type(H5Dget_type(ds.id));
  if (!space || !file_type) return false;
  raw.rank = H5Sget_simple_extent_ndims(space.id);
  const hssize_t points = H5Sget_simple_extent_npoints(space.id);
  if (points < 0) return false;
  raw.n = static_cast<hsize_t>(points);
  raw.cls = H5Tget_class(file_type.id);
  raw.variable_string = raw.cls == H5T_STRING && H5Tis_variable_str(file_type.id) > 0;
  if (raw.variable_string) return false;  // only made by retype; not worth editing
  raw.mem_type = H(raw.cls == H5T_STRING ? H5Tcopy(file_type.id) : H5Tget_native_type(file_type.id, H5T_DIR_ASCEND));
  if (!raw.mem_type) return false;
  raw.element = H5Tget_size(raw.mem_type.id);
  raw.dcpl = H(H5Dget_create_plist(ds.id));
  if (raw.element == 0 || raw.n > limit) return false;
  raw.bytes.assign(raw.n * raw.element, '\0');
  if (raw.n > 0 && H5Dread(ds.id, raw.mem_type.id, H5S_ALL, H5S_ALL, H5P_DEFAULT, raw.bytes.data()) < 0) return false;
  return true;
}

bool write_raw(hid_t file, const std::string& path, const Raw& raw) {
  H ds(H5Dopen2(file, path.c_str(), H5P_DEFAULT));
  if (!ds) return false;
  return raw.n == 0 || H5Dwrite(ds.id, raw.mem_type.id, H5S_ALL, H5S_ALL, H5P_DEFAULT, raw.bytes.data()) >= 0;
}

// Recreates `path` with `type`, `n` elements (rank 1, or n x 1 for rank 2, or scalar for
// rank 0), the filters of `dcpl` when chunked, and the first `written` elements from `data`.
bool recreate(hid_t file, const std::string& path, hid_t type, hsize_t n, int rank, hid_t old_dcpl, const void* data,
              hsize_t written) {
  if (H5Ldelete(file, path.c_str(), H5P_DEFAULT) < 0) return false;
  H dcpl(H5Pcreate(H5P_DATASET_CREATE));
  H5Pset_obj_track_times(dcpl.id, false);
  hsize_t dims[2] = {n, 1}, chunk[2] = {1, 1};
  // Past what is written, an extensible chunk index: a fixed one would allocate an entry
  // for every (absent) chunk of a 2^40-element dataset.
  const hsize_t unlimited[2] = {H5S_UNLIMITED, H5S_UNLIMITED};
  H space(rank == 0 ? H5Screate(H5S_SCALAR) : H5Screate_simple(rank, dims, written < n ? unlimited : nullptr));
  if (!space) return false;
  if (rank > 0 && n > 0) {
    hsize_t old_chunk = 65536;
    if (old_dcpl >= 0 && H5Pget_layout(old_dcpl) == H5D_CHUNKED) {
      hsize_t c[2] = {0, 0};
      if (H5Pget_chunk(old_dcpl, 2, c) >= 1 && c[0] > 0) old_chunk = c[0];
      // The same filters (shuffle, deflate, Fletcher-32) as the original.
      const int filters = H5Pget_nfilters(old_dcpl);
      for (int i = 0; i < filters; ++i) {
        unsigned flags = 0, values[8];
        std::size_t count = 8;
        const H5Z_filter_t id = H5Pget_filter2(old_dcpl, i, &flags, &count, values, 0, nullptr, nullptr);
        if (id >= 0) H5Pset_filter(dcpl.id, id, flags, count, values);
      }
    }
    chunk[0] = std::min<hsize_t>(n, std::max<hsize_t>(old_chunk, kMaxWritten));  // few chunks: quick to write
    if (H5Pset_chunk(dcpl.id, rank, chunk) < 0) return false;
  }
  H ds(H5Dcreate2(file, path.c_str(), type, space.id, H5P_DEFAULT, dcpl.id, H5P_DEFAULT));
  if (!ds) return false;
  written = std::min(written, n);
  if (rank == 0) written = 1;
  if (written == 0 || !data) return true;
  if (rank == 0) return H5Dwrite(ds.id, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) >= 0;
  const hsize_t start[2] = {0, 0}, count[2] = {written, 1};
  H memory(H5Screate_simple(rank, count, nullptr));
  if (H5Sselect_hyperslab(space.id, H5S_SELECT_SET, start, nullptr, count, nullptr) < 0) return false;
  return H5Dwrite(ds.id, type, memory.id, space.id, H5P_DEFAULT, data) >= 0;
}

// Edge values.// ---- the operations -------------------------------------------------------------------

const Object& choose(const std::vector<int>& among, std::uint8_t k) { return seed().objects[among[k % among.size()]]; }

void op_overwrite(hid_t f, Input& in) {
  const Object& o = choose(seed().datasets, in.u8());
  const std::uint16_t at = in.u16();
  const std::string bytes = in.bytes(in.u8() % 16 + 1);
  Raw raw;
  if (!read_raw(f, o.path, raw) || raw.bytes.empty()) return;
  for (std::size_t i = 0; i < bytes.size(); ++i) raw.bytes[(at + i) % raw.bytes.size()] = bytes[i];
  write_raw(f, o.path, raw);
}

void op_element(hid_t f, Input& in) {
  const Object& o = choose(seed().datasets, in.u8());
  const std::uint16_t index = in.u16();
  Raw raw;
  if (!read_raw(f, o.path, raw) || raw.n == 0) return;
  const hsize_t i = (index & 0x8000) ? raw.n - 1 - (index & 0x7fff) % raw.n : index % raw.n;  // from either end
  H ds(H5Dopen2(f, o.path.c_str(), H5P_DEFAULT));
  H space(H5Dget_space(ds.id));
  const hsize_t start[2] = {i, 0}, one[2] = {1, 1};
  if (raw.rank < 1 || H5Sselect_hyperslab(space.id, H5S_SELECT_SET, start, nullptr, one, nullptr) < 0) return;
  H memory(H5Screate_simple(1, one, nullptr));
  char* element = raw.bytes.data() + i * raw.element;
  if (raw.cls == H5T_INTEGER) {
    std::int64_t current = 0;
    H5Dread(ds.id, H5T_NATIVE_INT64, memory.id, space.id, H5P_DEFAULT, &current);
    const std::int64_t v = integer_value(in, current, raw.n);
    // Out-of-range values saturate in HDF5's conversion (e.g. 2^40 into an int32 is 2^31-1).
    H5Dwrite(ds.id, H5T_NATIVE_INT64, memory.id, space.id, H5P_DEFAULT, &v);
  } else if (raw.cls == H5T_FLOAT) {
    double current = 0;
    H5Dread(ds.id, H5T_NATIVE_DOUBLE, memory.id, space.id, H5P_DEFAULT, &current);
    const double v = double_value(in, current);
    H5Dwrite(ds.id, H5T_NATIVE_DOUBLE, memory.id, space.id, H5P_DEFAULT, &v);
  } else if (raw.cls == H5T_STRING) {
    std::string v = string_value(in);
    v.resize(raw.element, '\0');  // fixed length: cut or NUL-padded
    std::memcpy(element, v.data(), raw.element);
    H5Dwrite(ds.id, raw.mem_type.id, memory.id, space.id, H5P_DEFAULT, element);
  }
}

void op_resize(hid_t f, Input& in) {
  const Object& o = choose(seed().datasets, in.u8());
  const std::uint8_t mode = in.u8();
  const std::uint32_t v = in.u32();
  Raw raw;
  if (!read_raw(f, o.path, raw) || raw.rank != 1) return;
  hsize_t n = raw.n;
  switch (mode % 10) {
    case 0: n = raw.n > 0 ? raw.n - 1 : 0; break;
    case 1: n = raw.n + 1; break;
    case 2: n = 0; break;
    case 3: n = 1; break;
    case 4: n = 2 * raw.n; break;
    case 5: n = raw.n + v % 1024; break;
    case 6: n = v % 65536; break;
    case 7: {
      const hsize_t huge[] = {hsize_t(1) << 31, (hsize_t(1) << 31) + 1, (hsize_t(1) << 32) + 1, hsize_t(1) << 40,
                              hsize_t(v) << 16};
      n = huge[v % 5];
      break;
    }
    default: n = raw.n > v % 16 ? raw.n - v % 16 : 0; break;
  }
  // New elements: zeros (up to kMaxWritten); beyond that nothing is written.
  const hsize_t written = std::min<hsize_t>(n, kMaxWritten);
  raw.bytes.resize(written * raw.element, '\0');
  recreate(f, o.path, raw.mem_type.id, n, 1, raw.dcpl.id, raw.bytes.data(), written);
}

void op_delete(hid_t f, Input& in) {
  const std::uint8_t k = in.u8();
  const auto& objects = seed().objects;
  const Object& o = objects[1 + k % (objects.size() - 1)];
  H5Ldelete(f, o.path.c_str(), H5P_DEFAULT);
}

void op_retype(hid_t f, Input& in) {
  const Object& o = choose(seed().datasets, in.u8());
  const std::uint8_t t = in.u8();
  Raw raw;
  if (!read_raw(f, o.path, raw)) return;
  const hid_t numeric[] = {H5T_NATIVE_UINT8, H5T_NATIVE_INT16, H5T_NATIVE_INT32,  H5T_NATIVE_INT64,
                           H5T_NATIVE_UINT64, H5T_NATIVE_FLOAT, H5T_NATIVE_DOUBLE, H5T_NATIVE_UINT32};
  H type;
  int rank = 1;
  switch (t % 12) {
    case 8:  // fixed-length strings
      type = H(H5Tcopy(H5T_C_S1));
      H5Tset_size(type.id, 1 + t / 12 % 16);
      break;
    case 9:
      type = H(H5Tcopy(H5T_C_S1));
      H5Tset_size(type.id, H5T_VARIABLE);
      break;
    case 10:  // n x 1
      type = H(H5Tcopy(raw.mem_type.id));
      rank = 2;
      break;
    case 11:  // scalar
      type = H(H5Tcopy(raw.mem_type.id));
      rank = 0;
      break;
    default: type = H(H5Tcopy(numeric[t % 12])); break;
  }
  if (!type) return;
  if (H5Tis_variable_str(type.id) > 0) {
    std::vector<std::string> texts(std::min<hsize_t>(raw.n, 64));
    std::vector<const char*> pointers;
    for (std::size_t i = 0; i < texts.size(); ++i) {
      texts[i] = archive::fixed_string_value(raw.bytes.data() + i * raw.element, raw.element);
      pointers.push_back(texts[i].c_str());
    }
    recreate(f, o.path, type.id, texts.size(), 1, raw.dcpl.id, pointers.data(), pointers.size());
    return;
  }
  const std::size_t size = H5Tget_size(type.id);
  const hsize_t n = rank == 0 ? 1 : std::max<hsize_t>(1, raw.bytes.size() / std::max<std::size_t>(1, size));
  std::string bytes = raw.bytes;  // the same bytes, reinterpreted
  bytes.resize(n * size, '\0');
  recreate(f, o.path, type.id, n, rank, raw.dcpl.id, bytes.data(), n);
}

void op_splice(hid_t f, Input& in) {
  const Object& o = choose(seed().datasets, in.u8());
  const std::uint16_t element = in.u16();
  const std::uint16_t at = in.u16();
  const std::uint8_t del = in.u8();
  const std::string ins = in.u8() % 2 ? in.bytes(in.u8() % 64) : std::string(pick(kStrings, in.u8()));
  Raw raw;
  if (!read_raw(f, o.path, raw) || raw.rank != 1) return;
  if (raw.cls == H5T_STRING) {
    // One element's text; the element size grows if it must.
    if (raw.n == 0) return;
    const hsize_t k = element % raw.n;
    std::vector<std::string> texts(raw.n);
    std::size_t size = 1;
    for (hsize_t i = 0; i < raw.n; ++i) {
      const char* p = raw.bytes.data() + i * raw.element;
      texts[i] = archive::fixed_string_value(p, raw.element);
    }
    splice(texts[k], at, del, ins);
    for (const std::string& t : texts) size = std::max(size, t.size());
    H type(H5Tcopy(raw.mem_type.id));
    H5Tset_size(type.id, size);
    std::string buffer(size * raw.n, '\0');
    for (hsize_t i = 0; i < raw.n; ++i) std::memcpy(buffer.data() + i * size, texts[i].data(), texts[i].size());
    recreate(f, o.path, type.id, raw.n, 1, raw.dcpl.id, buffer.data(), raw.n);
    return;
  }
  // Bytes (texts, the stream) or whole elements of a numeric dataset.
  splice(raw.bytes, static_cast<std::size_t>(at) * (raw.element > 1 ? raw.element : 1), del * raw.element,
         ins.substr(0, ins.size() / raw.element * raw.element));
  const hsize_t n = raw.bytes.size() / raw.element;
  recreate(f, o.path, raw.mem_type.id, n, 1, raw.dcpl.id, raw.bytes.data(), n);
}

void set_string_attribute(hid_t obj, const std::string& name, const std::string& value) {
  H5Adelete(obj, name.c_str());
  H type(H5Tcopy(H5T_C_S1));
  H5Tset_size(type.id, std::max<std::size_t>(1, value.size()));
  H space(H5Screate(H5S_SCALAR));
  H attr(H5Acreate2(obj, name.c_str(), type.id, space.id, H5P_DEFAULT, H5P_DEFAULT));
  std::string padded = value.empty() ? std::string(1, '\0') : value;
  if (attr) H5Awrite(attr.id, type.id, padded.data());
}

template <typename T>
void set_number_attribute(hid_t obj, const std::string& name, hid_t type, T value) {
  H5Adelete(obj, name.c_str());
  H space(H5Screate(H5S_SCALAR));
  H attr(H5Acreate2(obj, name.c_str(), type, space.id, H5P_DEFAULT, H5P_DEFAULT));
  if (attr) H5Awrite(attr.id, type, &value);
}

// The current value of a numeric attribute as `type` (0 unless it holds exactly one value).
template <typename T>
T number_attribute(hid_t obj, const std::string& name, hid_t type) {
  T value = 0;
  H attr(H5Aopen(obj, name.c_str(), H5P_DEFAULT));
  H space(H5Aget_space(attr.id));
  if (attr && space && H5Sget_simple_extent_npoints(space.id) == 1) H5Aread(attr.id, type, &value);
  return value;
}

// The current value of a string attribute ("" if it is not one).
std::string string_attribute(hid_t obj, const std::string& name) {
  try {
    return archive::get_string_attribute(obj, name);
  } catch (const archive::ArchiveError&) {
    return {};
  }
}

void op_attribute(hid_t f, Input& in) {
  const std::uint8_t k = in.u8();
  const Object& o = seed().objects[k % seed().objects.size()];
  const std::uint8_t a = in.u8();
  const std::uint8_t kind = in.u8();
  std::string name;
  if (o.attributes.empty() || a % (o.attributes.size() + 1) == o.attributes.size())
    name = pick(kStrings, a);  // a new attribute
  else
    name = o.attributes[a % (o.attributes.size() + 1)];
  H obj(H5Oopen(f, o.path.c_str(), H5P_DEFAULT));
  if (!obj || name.empty()) return;
  H5T_class_t cls = H5T_NO_CLASS;
  if (H5Aexists(obj.id, name.c_str()) > 0) {
    H attr(H5Aopen(obj.id, name.c_str(), H5P_DEFAULT));
    H type(H5Aget_type(attr.id));
    cls = H5Tget_class(type.id);
  }
  switch (kind % 6) {
    case 0: {  // an edge integer (or a change of the current one)
      const std::int64_t current = cls == H5T_INTEGER ? number_attribute<std::int64_t>(obj.id, name, H5T_NATIVE_INT64) : 0;
      set_number_attribute(obj.id, name, H5T_NATIVE_INT64, integer_value(in, current, 0));
      break;
    }
    case 1: {
      const double current = cls == H5T_FLOAT ? number_attribute<double>(obj.id, name, H5T_NATIVE_DOUBLE) : 0;
      set_number_attribute(obj.id, name, H5T_NATIVE_DOUBLE, double_value(in, current));
      break;
    }
    case 2: set_string_attribute(obj.id, name, string_value(in)); break;
    case 3: {  // splice the string value
      std::string s = string_attribute(obj.id, name);
      const std::uint16_t at = in.u16();
      const std::uint8_t del = in.u8();
      splice(s, at, del % 32, in.bytes(in.u8() % 32));
      set_string_attribute(obj.id, name, s);
      break;
    }
    case 4: H5Adelete(obj.id, name.c_str()); break;
    default: {  // same value, another type: a 32-bit unsigned, a float, a 1-element array
      const std::int64_t current =
          cls == H5T_INTEGER || cls == H5T_FLOAT ? number_attribute<std::int64_t>(obj.id, name, H5T_NATIVE_INT64) : 0;
      const std::uint8_t t = in.u8();
      if (t % 3 == 0) {
        set_number_attribute(obj.id, name, H5T_NATIVE_UINT32, static_cast<std::uint32_t>(current));
      } else if (t % 3 == 1) {
        set_number_attribute(obj.id, name, H5T_NATIVE_FLOAT, static_cast<float>(current));
      } else {
        H5Adelete(obj.id, name.c_str());
        const hsize_t two = 2;
        H space(H5Screate_simple(1, &two, nullptr));
        H attr(H5Acreate2(obj.id, name.c_str(), H5T_NATIVE_INT64, space.id, H5P_DEFAULT, H5P_DEFAULT));
        const std::int64_t values[2] = {current, current};
        if (attr) H5Awrite(attr.id, H5T_NATIVE_INT64, values);
      }
      break;
    }
  }
}

void op_setting(hid_t f, Input& in) {
  const std::string settings = edit_settings(in, string_attribute(f, "settings"));
  set_string_attribute(f, "settings", settings);
}

void op_swap(hid_t f, Input& in) {
  const bool groups = in.u8() % 2;
  const std::vector<int>& among = groups ? seed().groups : seed().datasets;
  const Object& a = choose(among, in.u8());
  const Object& b = choose(among, in.u8());
  if (a.path == b.path) return;
  if (H5Lmove(f, a.path.c_str(), f, "fuzz_swap", H5P_DEFAULT, H5P_DEFAULT) < 0) return;
  if (H5Lmove(f, b.path.c_str(), f, a.path.c_str(), H5P_DEFAULT, H5P_DEFAULT) < 0) return;
  H5Lmove(f, "fuzz_swap", f, b.path.c_str(), H5P_DEFAULT, H5P_DEFAULT);
}

void mutate(const std::uint8_t* data, std::size_t size, const std::string& path) {
  Input in(data, size);
  H f(H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT));
  if (!f) fail("cannot open the scratch copy of the seed archive");
  for (int i = 0; i < kMaxOperations && !in.empty(); ++i) {
    switch (in.u8() % 9) {
      case 0: op_overwrite(f.id, in); break;
      case 1: op_element(f.id, in); break;
      case 2: op_resize(f.id, in); break;
      case 3: op_delete(f.id, in); break;
      case 4: op_retype(f.id, in); break;
      case 5: op_splice(f.id, in); break;
      case 6: op_attribute(f.id, in); break;
      case 7: op_setting(f.id, in); break;
      default: op_swap(f.id, in); break;
    }
    H5Eclear2(H5E_DEFAULT);
  }
}
}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  // One thread: a fuzzing process is one core's work (see fuzz_stream.cpp).
  static tbb::global_control one_thread(tbb::global_control::max_allowed_parallelism, 1);
  setenv("HDF5_USE_FILE_LOCKING", "FALSE", 0);
  // HDF5 keeps what it frees on its own free lists instead of returning big blocks (its
  // metadata cache takes 512 KB per open file) to malloc: under ASan each of those would be
  // fresh pages every time (the freed block sits in quarantine), a third of the run time.
  H5set_free_list_limits(-1, -1, -1, -1, -1, -1);
  seed();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const Seed& s = seed();
  write_scratch(s.path, s.bytes);
  if (size > 0) mutate(data, size, s.path);
  FUZZ_CHECK(H5Fget_obj_count(H5F_OBJ_ALL, H5F_OBJ_ALL) == 0, "the mutations left an HDF5 object open");
  use_archive([&] { return std::make_unique<archive::ArchiveReader>(s.path); });
  const ssize_t open = H5Fget_obj_count(H5F_OBJ_ALL, H5F_OBJ_ALL);
  FUZZ_CHECK(open == 0, std::to_string(open) + " HDF5 object(s) left open after reading the archive");
  std::remove(s.path.c_str());  // each input's file goes with it (a crash leaves the one it hit)
  return 0;
}
