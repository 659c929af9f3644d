// Archive contents in memory for fuzz_archive: every group, dataset and attribute of an
// archive, typed as HDF5 stores them, served to ArchiveReader through the ArchiveSource
// interface with the HDF5 source's semantics, and the structured mutations of the fuzz
// input grammar (fuzz_archive.cpp) applied to them.
#pragma once
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "archive/source.hpp"

namespace mocapz_fuzz {

class Input;

// Stored element types (those the archive writes, and those a retype makes).
enum class Stored { U8, I16, I32, I64, U32, U64, F32, F64, FixedString, VariableString };

struct MemoryDataset {
  Stored type = Stored::U8;
  int rank = 1;                       // 1; 2 (n x 1) or 0 (scalar) after a retype
  std::vector<long double> numbers;   // the stored elements of a numeric dataset (exact for 64-bit integers)
  std::vector<std::string> strings;   // of a string dataset (fixed: at most string_size bytes, no NUL)
  std::size_t string_size = 1;        // fixed-length strings: bytes per element
  std::uint64_t length = 0;           // elements it claims: more than are stored = absent chunks
  std::uint64_t stored() const;
};

struct MemoryAttribute {
  Stored type = Stored::I64;
  std::uint64_t count = 1;  // values (the reader wants exactly one)
  long double number = 0;
  std::string text;
};

struct MemoryNode {
  bool dataset = false;
  MemoryDataset data;
  std::map<std::string, MemoryAttribute> attributes;
};

struct MemoryArchive {
  std::map<std::string, MemoryNode> nodes;  // by path from the root; "." is the root
  // The seed's objects, for the mutations to choose from (by index, stable across inputs).
  std::vector<std::string> objects, datasets, groups;
};

// Reads every object of the HDF5 archive at `path` (exits the process if it cannot).
MemoryArchive load_memory_archive(const std::string& path);

// Applies one operation of the input grammar to `archive` (objects chosen among `seed`'s).
void mutate_once(MemoryArchive& archive, const MemoryArchive& seed, Input& in);

class MemorySource final : public mocapz::archive::ArchiveSource {
 public:
  explicit MemorySource(std::shared_ptr<const MemoryArchive> archive) : archive_(std::move(archive)) {}
  bool exists(const std::string& path) override;
  std::uint64_t length(const std::string& dataset) override;
  std::uint64_t storage_bytes(const std::string& dataset) override;
  std::uint64_t file_bytes() override;
  void read(const std::string& dataset, mocapz::archive::Element type, std::uint64_t first, std::uint64_t count,
            void* out) override;
  std::vector<std::string> read_strings(const std::string& dataset, std::uint64_t first, std::uint64_t count) override;
  std::string string_attribute(const std::string& object, const std::string& name) override;
  std::int64_t integer_attribute(const std::string& object, const std::string& name) override;
  double double_attribute(const std::string& object, const std::string& name) override;

 private:
  const MemoryDataset& dataset(const std::string& path) const;
  const MemoryAttribute& attribute(const std::string& object, const std::string& name) const;
  std::shared_ptr<const MemoryArchive> archive_;
};

}  // namespace mocapz_fuzz
