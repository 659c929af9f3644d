#include "memory_source.hpp"

#include <hdf5.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>

#include "archive_fuzz.hpp"

namespace mocapz_fuzz {
namespace {

using mocapz::archive::ArchiveError;
using mocapz::archive::Element;

bool is_string(Stored t) { return t == Stored::FixedString || t == Stored::VariableString; }
bool is_float(Stored t) { return t == Stored::F32 || t == Stored::F64; }
bool is_integer(Stored t) { return !is_string(t) && !is_float(t); }

std::size_t element_size(Stored t) {
  switch (t) {
    case Stored::U8: return 1;
    case Stored::I16: return 2;
    case Stored::I32: case Stored::U32: case Stored::F32: return 4;
    default: return 8;
  }
}

// The range of an integer type, as long doubles (exact for 64-bit values).
void integer_range(Stored t, long double& lo, long double& hi) {
  switch (t) {
    case Stored::U8: lo = 0, hi = 255; break;
    case Stored::I16: lo = -32768, hi = 32767; break;
    case Stored::I32: lo = -2147483648.0L, hi = 2147483647; break;
    case Stored::U32: lo = 0, hi = 4294967295.0L; break;
    case Stored::U64: lo = 0, hi = 18446744073709551615.0L; break;
    default: lo = -9223372036854775808.0L, hi = 9223372036854775807.0L; break;
  }
}

// A value as the type stores it: integers saturate (as HDF5's conversion does), floats round.
long double store_as(Stored t, long double v) {
  if (t == Stored::F32) return static_cast<float>(v);
  if (t == Stored::F64) return static_cast<double>(v);
  long double lo, hi;
  integer_range(t, lo, hi);
  if (std::isnan(v)) return 0;
  return std::clamp(std::trunc(v), lo, hi);
}

Stored of(Element e) {
  switch (e) {
    case Element::U8: return Stored::U8;
    case Element::I16: return Stored::I16;
    case Element::I32: return Stored::I32;
    case Element::U64: return Stored::U64;
    default: return Stored::F64;
  }
}

// ---- the elements as raw bytes (for overwrite, splice and retype) -----------------------

std::string to_bytes(const MemoryDataset& d) {
  std::string out;
  if (is_string(d.type)) {
    for (const std::string& s : d.strings) {
      std::string e = s;
      e.resize(d.string_size, '\0');
      out += e;
    }
    return out;
  }
  const std::size_t size = element_size(d.type);
  out.resize(d.numbers.size() * size);
  for (std::size_t i = 0; i < d.numbers.size(); ++i) {
    char* p = out.data() + i * size;
    const long double v = d.numbers[i];
    switch (d.type) {
      case Stored::U8: { const auto x = static_cast<std::uint8_t>(v); std::memcpy(p, &x, size); break; }
      case Stored::I16: { const auto x = static_cast<std::int16_t>(v); std::memcpy(p, &x, size); break; }
      case Stored::I32: { const auto x = static_cast<std::int32_t>(v); std::memcpy(p, &x, size); break; }
      case Stored::U32: { const auto x = static_cast<std::uint32_t>(v); std::memcpy(p, &x, size); break; }
      case Stored::I64: { const auto x = static_cast<std::int64_t>(v); std::memcpy(p, &x, size); break; }
      case Stored::U64: { const auto x = static_cast<std::uint64_t>(v); std::memcpy(p, &x, size); break; }
      case Stored::F32: { const auto x = static_cast<float>(v); std::memcpy(p, &x, size); break; }
      default: { const auto x = static_cast<double>(v); std::memcpy(p, &x, size); break; }
    }
  }
  return out;
}

// Sets the stored elements from raw bytes of `type` (whole elements only).
void from_bytes(MemoryDataset& d, Stored type, std::size_t string_size, const std::string& bytes) {
  d.type = type;
  d.numbers.clear();
  d.strings.clear();
  if (is_string(type)) {
    d.string_size = std::max<std::size_t>(1, string_size);
    for (std::size_t at = 0; at + d.string_size <= bytes.size(); at += d.string_size)
      d.strings.push_back(archive::fixed_string_value(bytes.data() + at, d.string_size));  // as HDF5 reads it
  } else {
    const std::size_t size = element_size(type);
    for (std::size_t at = 0; at + size <= bytes.size(); at += size) {
      const char* p = bytes.data() + at;
      long double v = 0;
      switch (type) {
        case Stored::U8: { std::uint8_t x; std::memcpy(&x, p, size); v = x; break; }
        case Stored::I16: { std::int16_t x; std::memcpy(&x, p, size); v = x; break; }
        case Stored::I32: { std::int32_t x; std::memcpy(&x, p, size); v = x; break; }
        case Stored::U32: { std::uint32_t x; std::memcpy(&x, p, size); v = x; break; }
        case Stored::I64: { std::int64_t x; std::memcpy(&x, p, size); v = x; break; }
        case Stored::U64: { std::uint64_t x; std::memcpy(&x, p, size); v = x; break; }
        case Stored::F32: { float x; std::memcpy(&x, p, size); v = x; break; }
        default: { double x; std::memcpy(&x, p, size); v = x; break; }
      }
      d.numbers.push_back(v);
    }
  }
  d.length = d.stored();
}

// ---- loading the seed through HDF5 ------------------------------------------------------

Stored stored_type(hid_t type) {
  const H5T_class_t cls = H5Tget_class(type);
  const std::size_t size = H5Tget_size(type);
  if (cls == H5T_STRING) return H5Tis_variable_str(type) > 0 ? Stored::VariableString : Stored::FixedString;
  if (cls == H5T_FLOAT) return size == 4 ? Stored::F32 : Stored::F64;
  const bool is_signed = H5Tget_sign(type) == H5T_SGN_2;
  if (size == 1) return Stored::U8;
  if (size == 2) return Stored::I16;
  if (size == 4) return is_signed ? Stored::I32 : Stored::U32;
  return is_signed ? Stored::I64 : Stored::U64;
}

[[noreturn]] void cannot_load(const std::string& what) {
  std::fprintf(stderr, "fuzz_archive: cannot load the seed archive: %s\n", what.c_str());
  std::exit(1);
}

// A numeric dataset's elements, or (`member` given) one member of a table's rows.
void load_numbers(hid_t ds, Stored t, std::size_t n, std::vector<long double>& out, const char* member = nullptr) {
  out.resize(n);
  if (n == 0) return;
  auto read = [&](hid_t native, void* into) {
    hid_t wanted = native;
    if (member) {  // the member alone, as `native`
      wanted = H5Tcreate(H5T_COMPOUND, H5Tget_size(native));
      H5Tinsert(wanted, member, 0, native);
    }
    const herr_t r = H5Dread(ds, wanted, H5S_ALL, H5S_ALL, H5P_DEFAULT, into);
    if (member) H5Tclose(wanted);
    if (r < 0) cannot_load("a numeric dataset");
  };
  if (is_float(t)) {
    std::vector<double> v(n);
    read(H5T_NATIVE_DOUBLE, v.data());
    std::copy(v.begin(), v.end(), out.begin());
  } else if (t == Stored::U64) {
    std::vector<std::uint64_t> v(n);
    read(H5T_NATIVE_UINT64, v.data());
    std::copy(v.begin(), v.end(), out.begin());
  } else {
    std::vector<std::int64_t> v(n);
    read(H5T_NATIVE_INT64, v.data());
    std::copy(v.begin(), v.end(), out.begin());
  }
}

herr_t load_attribute(hid_t object, const char* name, const H5A_info_t*, void* data) {
  auto& node = *static_cast<MemoryNode*>(data);
  const hid_t attr = H5Aopen(object, name, H5P_DEFAULT);
  const hid_t type = H5Aget_type(attr);
  MemoryAttribute a;
  a.type = stored_type(type);
  if (a.type == Stored::FixedString) {
    std::string value(H5Tget_size(type), '\0');
    H5Aread(attr, type, value.data());
    a.text = value.c_str();
  } else if (is_float(a.type)) {
    double v = 0;
    H5Aread(attr, H5T_NATIVE_DOUBLE, &v);
    a.number = v;
  } else if (is_integer(a.type)) {
    std::int64_t v = 0;
    H5Aread(attr, H5T_NATIVE_INT64, &v);
    a.number = v;
  }
  node.attributes[name] = a;
  H5Tclose(type);
  H5Aclose(attr);
  return 0;
}

herr_t load_object(hid_t file, const char* name, const H5O_info_t* info, void* data) {
  auto& archive = *static_cast<MemoryArchive*>(data);
  if (info->type != H5O_TYPE_DATASET && info->type != H5O_TYPE_GROUP) return 0;
  const std::string path = name;
  MemoryNode node;
  node.dataset = info->type == H5O_TYPE_DATASET;
  const hid_t object = H5Oopen(file, name, H5P_DEFAULT);
  if (object < 0) cannot_load(path);
  H5Aiterate2(object, H5_INDEX_NAME, H5_ITER_INC, nullptr, load_attribute, &node);
  bool table = false;
  if (node.dataset) {
    const hid_t t = H5Dget_type(object);
    table = H5Tget_class(t) == H5T_COMPOUND;
    H5Tclose(t);
  }
  if (table) {
    // Format 8's tables: each member a dataset of its own, "motions/table.frames" (as the
    // reader names them, ArchiveSource): mutated like any dataset.
    const hid_t type = H5Dget_type(object), space = H5Dget_space(object);
    const std::size_t n = static_cast<std::size_t>(H5Sget_simple_extent_npoints(space));
    for (int i = 0; i < H5Tget_nmembers(type); ++i) {
      char* name = H5Tget_member_name(type, static_cast<unsigned>(i));
      const hid_t member = H5Tget_member_type(type, static_cast<unsigned>(i));
      MemoryNode column;
      column.dataset = true;
      column.data.type = stored_type(member);
      column.data.rank = H5Sget_simple_extent_ndims(space);
      if (is_string(column.data.type)) cannot_load(path + "." + name + ": a string column");
      load_numbers(object, column.data.type, n, column.data.numbers, name);
      column.data.length = n;
      const std::string column_path = path + "." + name;
      archive.datasets.push_back(column_path);
      archive.objects.push_back(column_path);
      archive.nodes[column_path] = std::move(column);
      H5Tclose(member);
      H5free_memory(name);
    }
    H5Sclose(space);
    H5Tclose(type);
    H5Oclose(object);
    return 0;
  }
  if (node.dataset) {
    const hid_t type = H5Dget_type(object), space = H5Dget_space(object);
    MemoryDataset& d = node.data;
    d.type = stored_type(type);
    d.rank = H5Sget_simple_extent_ndims(space);
    const std::size_t n = static_cast<std::size_t>(H5Sget_simple_extent_npoints(space));
    if (d.type == Stored::FixedString) {
      d.string_size = H5Tget_size(type);
      std::string buffer(n * d.string_size, '\0');
      if (n > 0 && H5Dread(object, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, buffer.data()) < 0) cannot_load(path);
      from_bytes(d, d.type, d.string_size, buffer);
    } else if (d.type == Stored::VariableString) {
      cannot_load(path + ": variable-length strings");
    } else {
      load_numbers(object, d.type, n, d.numbers);
    }
    d.length = n;
    H5Sclose(space);
    H5Tclose(type);
  }
  H5Oclose(object);
  if (path != ".") (node.dataset ? archive.datasets : archive.groups).push_back(path);
  archive.objects.push_back(path);
  archive.nodes[path] = std::move(node);
  return 0;
}

// ---- the operations ---------------------------------------------------------------------

MemoryDataset* find_dataset(MemoryArchive& a, const std::string& path) {
  auto it = a.nodes.find(path);
  return it != a.nodes.end() && it->second.dataset ? &it->second.data : nullptr;
}

const std::string& choose(const std::vector<std::string>& among, std::uint8_t k) { return among[k % among.size()]; }

void op_overwrite(MemoryArchive& a, const MemoryArchive& seed, Input& in) {
  MemoryDataset* d = find_dataset(a, choose(seed.datasets, in.u8()));
  const std::uint16_t at = in.u16();
  const std::string bytes = in.bytes(in.u8() % 16 + 1);
  if (!d || d->type == Stored::VariableString) return;
  std::string raw = to_bytes(*d);
  if (raw.empty()) return;
  for (std::size_t i = 0; i < bytes.size(); ++i) raw[(at + i) % raw.size()] = bytes[i];
  const std::uint64_t length = d->length;
  from_bytes(*d, d->type, d->string_size, raw);
  d->length = length;
}

void op_element(MemoryArchive& a, const MemoryArchive& seed, Input& in) {
  MemoryDataset* d = find_dataset(a, choose(seed.datasets, in.u8()));
  const std::uint16_t index = in.u16();
  if (!d || d->rank < 1 || d->stored() == 0 || d->type == Stored::VariableString) return;
  const std::uint64_t n = d->stored();
  const std::uint64_t i = (index & 0x8000) ? n - 1 - (index & 0x7fff) % n : index % n;  // from either end
  if (is_integer(d->type)) {
    const auto current = static_cast<std::int64_t>(std::clamp(d->numbers[i], -9.2e18L, 9.2e18L));
    d->numbers[i] = store_as(d->type, static_cast<long double>(integer_value(in, current, d->length)));
  } else if (is_float(d->type)) {
    d->numbers[i] = store_as(d->type, double_value(in, static_cast<double>(d->numbers[i])));
  } else {
    std::string v = string_value(in);
    v.resize(d->string_size, '\0');  // fixed length: cut or NUL-padded
    d->strings[i] = archive::fixed_string_value(v.data(), v.size());
  }
}

void op_resize(MemoryArchive& a, const MemoryArchive& seed, Input& in) {
  MemoryDataset* d = find_dataset(a, choose(seed.datasets, in.u8()));
  const std::uint8_t mode = in.u8();
  const std::uint32_t v = in.u32();
  if (!d || d->rank != 1 || d->type == Stored::VariableString) return;
  const std::uint64_t was = d->length;
  std::uint64_t n = was;
  switch (mode % 10) {
    case 0: n = was > 0 ? was - 1 : 0; break;
    case 1: n = was + 1; break;
    case 2: n = 0; break;
    case 3: n = 1; break;
    case 4: n = 2 * was; break;
    case 5: n = was + v % 1024; break;
    case 6: n = v % 65536; break;
    case 7: {
      const std::uint64_t huge[] = {std::uint64_t(1) << 31, (std::uint64_t(1) << 31) + 1, (std::uint64_t(1) << 32) + 1,
                                    std::uint64_t(1) << 40, std::uint64_t(v) << 16};
      n = huge[v % 5];
      break;
    }
    default: n = was > v % 16 ? was - v % 16 : 0; break;
  }
  // New elements are zeros, stored up to kMaxWritten; beyond that they are absent.
  const std::uint64_t kept = std::min(n, kMaxWritten);
  if (is_string(d->type))
    d->strings.resize(kept);
  else
    d->numbers.resize(kept, 0);
  d->length = n;
}

void op_delete(MemoryArchive& a, const MemoryArchive& seed, Input& in) {
  const std::string path = seed.objects[1 + in.u8() % (seed.objects.size() - 1)];
  const std::string prefix = path + "/";
  for (auto it = a.nodes.begin(); it != a.nodes.end();)
    it = it->first == path || it->first.rfind(prefix, 0) == 0 ? a.nodes.erase(it) : std::next(it);
}

void op_retype(MemoryArchive& a, const MemoryArchive& seed, Input& in) {
  MemoryDataset* d = find_dataset(a, choose(seed.datasets, in.u8()));
  const std::uint8_t t = in.u8();
  if (!d || d->type == Stored::VariableString) return;
  const Stored numeric[] = {Stored::U8, Stored::I16, Stored::I32, Stored::I64, Stored::U64, Stored::F32, Stored::F64, Stored::U32};
  const std::string raw = to_bytes(*d);
  switch (t % 12) {
    case 8: from_bytes(*d, Stored::FixedString, 1 + t / 12 % 16, raw); break;  // fixed-length strings
    case 9: {  // variable-length strings: the reader must refuse them
      if (!is_string(d->type)) from_bytes(*d, Stored::FixedString, 1, raw);
      d->type = Stored::VariableString;
      break;
    }
    case 10: d->rank = 2; break;  // n x 1
    case 11: d->rank = 0; break;  // scalar
    default: from_bytes(*d, numeric[t % 12], 1, raw); break;
  }
}

void op_splice(MemoryArchive& a, const MemoryArchive& seed, Input& in) {
  MemoryDataset* d = find_dataset(a, choose(seed.datasets, in.u8()));
  const std::uint16_t element = in.u16();
  const std::uint16_t at = in.u16();
  const std::uint8_t del = in.u8();
  const std::string ins = in.u8() % 2 ? in.bytes(in.u8() % 64) : std::string(pick(kStrings, in.u8()));
  if (!d || d->rank != 1 || d->type == Stored::VariableString) return;
  if (d->type == Stored::FixedString) {  // one element's text; the element size grows if it must
    if (d->strings.empty()) return;
    std::string& text = d->strings[element % d->strings.size()];
    splice(text, at, del, ins);
    text = text.c_str();
    for (const std::string& s : d->strings) d->string_size = std::max(d->string_size, s.size());
    return;
  }
  // Bytes (texts, the stream) or whole elements of a numeric dataset.
  const std::size_t size = element_size(d->type);
  std::string raw = to_bytes(*d);
  splice(raw, static_cast<std::size_t>(at) * size, del * size, ins.substr(0, ins.size() / size * size));
  from_bytes(*d, d->type, 1, raw);
}

void op_attribute(MemoryArchive& a, const MemoryArchive& seed, Input& in) {
  const std::string& path = seed.objects[in.u8() % seed.objects.size()];
  const std::uint8_t k = in.u8();
  const std::uint8_t kind = in.u8();
  auto it = a.nodes.find(path);
  if (it == a.nodes.end()) return;
  auto& attributes = it->second.attributes;
  const auto seed_node = seed.nodes.find(path);
  const auto& names = seed_node->second.attributes;
  std::string name;
  if (names.empty() || k % (names.size() + 1) == names.size())
    name = pick(kStrings, k);  // a new attribute
  else
    name = std::next(names.begin(), k % (names.size() + 1))->first;
  if (name.empty()) return;
  const auto current = attributes.find(name);
  const bool has = current != attributes.end();
  MemoryAttribute value;
  switch (kind % 6) {
    case 0: {  // an edge integer (or a change of the current one)
      const long double now = has && is_integer(current->second.type) ? current->second.number : 0;
      value.type = Stored::I64;
      value.number = static_cast<long double>(integer_value(in, static_cast<std::int64_t>(now), 0));
      break;
    }
    case 1: {
      const long double now = has && is_float(current->second.type) ? current->second.number : 0;
      value.type = Stored::F64;
      value.number = double_value(in, static_cast<double>(now));
      break;
    }
    case 2: value.type = Stored::FixedString, value.text = string_value(in).c_str(); break;
    case 3: {  // splice the string value
      std::string s = has && current->second.type == Stored::FixedString ? current->second.text : std::string();
      const std::uint16_t at = in.u16();
      const std::uint8_t del = in.u8();
      splice(s, at, del % 32, in.bytes(in.u8() % 32));
      value.type = Stored::FixedString, value.text = s.c_str();
      break;
    }
    case 4: attributes.erase(name); return;
    default: {  // same value, another type: a 32-bit unsigned, a float, a 2-element array
      const long double now = has && !is_string(current->second.type) ? std::trunc(current->second.number) : 0;
      const std::uint8_t t = in.u8();
      value.type = t % 3 == 0 ? Stored::U32 : t % 3 == 1 ? Stored::F32 : Stored::I64;
      value.number = store_as(value.type, t % 3 == 0 ? static_cast<long double>(static_cast<std::uint32_t>(
                                                           static_cast<std::int64_t>(std::clamp(now, -9.2e18L, 9.2e18L))))
                                                     : now);
      if (t % 3 == 2) value.count = 2;
      break;
    }
  }
  attributes[name] = value;
}

void op_setting(MemoryArchive& a, Input& in) {
  auto& attributes = a.nodes["."].attributes;
  const auto it = attributes.find("settings");
  const std::string settings =
      edit_settings(in, it != attributes.end() && it->second.type == Stored::FixedString ? it->second.text : "");
  MemoryAttribute s;
  s.type = Stored::FixedString;
  s.text = settings.c_str();
  attributes["settings"] = s;
}

// Renames `from` (and what is under it) to `to`.
void move(std::map<std::string, MemoryNode>& nodes, const std::string& from, const std::string& to) {
  std::vector<std::pair<std::string, MemoryNode>> moved;
  for (auto it = nodes.begin(); it != nodes.end();) {
    if (it->first == from || it->first.rfind(from + "/", 0) == 0) {
      moved.emplace_back(to + it->first.substr(from.size()), std::move(it->second));
      it = nodes.erase(it);
    } else {
      ++it;
    }
  }
  for (auto& [path, node] : moved) nodes[path] = std::move(node);
}

void op_swap(MemoryArchive& a, const MemoryArchive& seed, Input& in) {
  const bool groups = in.u8() % 2;
  const std::vector<std::string>& among = groups ? seed.groups : seed.datasets;
  const std::string& x = choose(among, in.u8());
  const std::string& y = choose(among, in.u8());
  // As HDF5's H5Lmove: both must exist, and neither may be inside the other.
  if (x == y || !a.nodes.count(x) || !a.nodes.count(y) || x.rfind(y + "/", 0) == 0 || y.rfind(x + "/", 0) == 0) return;
  move(a.nodes, x, "fuzz_swap");
  move(a.nodes, y, x);
  move(a.nodes, "fuzz_swap", y);
}

}  // namespace

std::uint64_t MemoryDataset::stored() const { return is_string(type) ? strings.size() : numbers.size(); }

MemoryArchive load_memory_archive(const std::string& path) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (f < 0) cannot_load(path + " is not an HDF5 file (set MOCAPZ_FUZZ_ARCHIVE_SEED)");
  MemoryArchive a;
  H5Ovisit2(f, H5_INDEX_NAME, H5_ITER_INC, load_object, &a, H5O_INFO_BASIC);
  H5Fclose(f);
  if (!a.nodes.count(".") || a.datasets.empty() || a.groups.empty()) cannot_load(path + " holds no archive");
  return a;
}

void mutate_once(MemoryArchive& a, const MemoryArchive& seed, Input& in) {
  switch (in.u8() % 9) {
    case 0: op_overwrite(a, seed, in); break;
    case 1: op_element(a, seed, in); break;
    case 2: op_resize(a, seed, in); break;
    case 3: op_delete(a, seed, in); break;
    case 4: op_retype(a, seed, in); break;
    case 5: op_splice(a, seed, in); break;
    case 6: op_attribute(a, seed, in); break;
    case 7: op_setting(a, in); break;
    default: op_swap(a, seed, in); break;
  }
}

// ---- the source ---------------------------------------------------------------------------

const MemoryDataset& MemorySource::dataset(const std::string& path) const {
  const auto it = archive_->nodes.find(path);
  if (it == archive_->nodes.end() || !it->second.dataset) throw ArchiveError("cannot open dataset '" + path + "'");
  return it->second.data;
}

bool MemorySource::exists(const std::string& path) { return archive_->nodes.count(path) > 0; }

std::uint64_t MemorySource::length(const std::string& path) {
  const MemoryDataset& d = dataset(path);
  if (d.rank != 1) throw ArchiveError("dataset '" + path + "': expected one dimension");
  if (d.stored() < d.length) throw ArchiveError("dataset '" + path + "': not all stored (corrupt?)");
  return d.length;
}

std::uint64_t MemorySource::storage_bytes(const std::string& path) {
  if (!archive_->nodes.count(path)) {  // a format-8 table: its columns, as loaded ("path.column")
    std::uint64_t total = 0;
    bool any = false;
    for (auto it = archive_->nodes.lower_bound(path + "."); it != archive_->nodes.end() && it->first.rfind(path + ".", 0) == 0; ++it)
      if (it->second.dataset) total += storage_bytes(it->first), any = true;
    if (any) return total;
  }
  const MemoryDataset& d = dataset(path);
  return d.stored() * (is_string(d.type) ? d.string_size : element_size(d.type));
}

std::uint64_t MemorySource::file_bytes() {
  std::uint64_t total = 0;
  for (const auto& [path, node] : archive_->nodes)
    if (node.dataset) total += storage_bytes(path);
  return total;
}

void MemorySource::read(const std::string& path, Element type, std::uint64_t first, std::uint64_t count, void* out) {
  const MemoryDataset& d = dataset(path);
  const std::uint64_t n = length(path);
  if (first > n || count > n - first) throw ArchiveError("dataset '" + path + "': range outside its elements");
  const Stored want = of(type);
  if (is_string(d.type) || is_float(d.type) != is_float(want)) throw ArchiveError("dataset '" + path + "': unexpected element type");
  const bool same = d.type == want;  // values already in range (most reads)
  for (std::uint64_t i = 0; i < count; ++i) {
    const long double v = same ? d.numbers[first + i] : store_as(want, d.numbers[first + i]);
    switch (type) {
      case Element::U8: static_cast<std::uint8_t*>(out)[i] = static_cast<std::uint8_t>(v); break;
      case Element::I16: static_cast<std::int16_t*>(out)[i] = static_cast<std::int16_t>(v); break;
      case Element::I32: static_cast<std::int32_t*>(out)[i] = static_cast<std::int32_t>(v); break;
      case Element::U64: static_cast<std::uint64_t*>(out)[i] = static_cast<std::uint64_t>(v); break;
      case Element::F64: static_cast<double*>(out)[i] = static_cast<double>(v); break;
    }
  }
}

std::vector<std::string> MemorySource::read_strings(const std::string& path, std::uint64_t first, std::uint64_t count) {
  const MemoryDataset& d = dataset(path);
  if (d.type != Stored::FixedString) throw ArchiveError("dataset '" + path + "': expected fixed-length strings");
  const std::uint64_t n = length(path);
  if (first > n || count > n - first) throw ArchiveError("dataset '" + path + "': strings outside its elements");
  check_allocation(path, count, d.string_size);
  return std::vector<std::string>(d.strings.begin() + first, d.strings.begin() + first + count);
}

const MemoryAttribute& MemorySource::attribute(const std::string& object, const std::string& name) const {
  const auto it = archive_->nodes.find(object);
  if (it == archive_->nodes.end()) throw ArchiveError("missing '" + object + "'");
  const auto a = it->second.attributes.find(name);
  if (a == it->second.attributes.end()) throw ArchiveError("missing attribute '" + name + "'");
  if (a->second.count != 1) throw ArchiveError("attribute '" + name + "': expected one value");
  return a->second;
}

std::string MemorySource::string_attribute(const std::string& object, const std::string& name) {
  const MemoryAttribute& a = attribute(object, name);
  if (a.type != Stored::FixedString) throw ArchiveError("attribute '" + name + "': expected a fixed-length string");
  return a.text;
}

std::int64_t MemorySource::integer_attribute(const std::string& object, const std::string& name) {
  const MemoryAttribute& a = attribute(object, name);
  if (!is_integer(a.type)) throw ArchiveError("attribute '" + name + "': expected an integer");
  return static_cast<std::int64_t>(store_as(Stored::I64, a.number));
}

double MemorySource::double_attribute(const std::string& object, const std::string& name) {
  const MemoryAttribute& a = attribute(object, name);
  if (!is_float(a.type)) throw ArchiveError("attribute '" + name + "': expected a number");
  return static_cast<double>(a.number);
}

}  // namespace mocapz_fuzz
