// Plain values, strings and arrays of trivially copyable values to and from a byte buffer, in
// this machine's layout: for bytes the same build reads back (the scratch file of a memory
// bound, an MPI job's messages between its processes), never for archives (docs/FORMAT.md
// fixes those).
#pragma once
#include <cstdint>
#include <cstring>
#include <string>
#include <type_traits>
#include <vector>

#include "mocap/error.hpp"

namespace mocapz::bytes {

template <typename T>
void put_array(std::vector<std::uint8_t>& out, const T* values, std::size_t count) {
  static_assert(std::is_trivially_copyable_v<T>);
  const std::size_t at = out.size();
  out.resize(at + count * sizeof(T));
  if (count > 0) std::memcpy(out.data() + at, values, count * sizeof(T));
}
template <typename T>
void put(std::vector<std::uint8_t>& out, const std::vector<T>& v) {
  put_array(out, v.data(), v.size());
}
template <typename T>
void put_value(std::vector<std::uint8_t>& out, const T& value) {
  put_array(out, &value, 1);
}
// A vector with its length first.
template <typename T>
void put_sized(std::vector<std::uint8_t>& out, const std::vector<T>& v) {
  put_value(out, static_cast<std::uint64_t>(v.size()));
  put(out, v);
}

inline void put_string(std::vector<std::uint8_t>& out, const std::string& s) {
  put_value(out, static_cast<std::uint64_t>(s.size()));
  put_array(out, s.data(), s.size());
}
inline void put_strings(std::vector<std::uint8_t>& out, const std::vector<std::string>& v) {
  put_value(out, static_cast<std::uint64_t>(v.size()));
  for (const std::string& s : v) put_string(out, s);
}

// Readers from [in, end): each checks there are enough bytes left (a short buffer is a bug).
template <typename T>
void take(const std::uint8_t*& in, const std::uint8_t* end, std::size_t count, std::vector<T>& v) {
  static_assert(std::is_trivially_copyable_v<T>);
  MOCAPZ_EXPECTS(count <= static_cast<std::size_t>(end - in) / sizeof(T), "a buffer holding the values it is read for");
  v.resize(count);
  if (count > 0) std::memcpy(v.data(), in, count * sizeof(T));
  in += count * sizeof(T);
}
template <typename T>
T take_value(const std::uint8_t*& in, const std::uint8_t* end) {
  static_assert(std::is_trivially_copyable_v<T>);
  MOCAPZ_EXPECTS(sizeof(T) <= static_cast<std::size_t>(end - in), "a buffer holding the value it is read for");
  T value;
  std::memcpy(&value, in, sizeof(T));
  in += sizeof(T);
  return value;
}
template <typename T>
void take_sized(const std::uint8_t*& in, const std::uint8_t* end, std::vector<T>& v) {
  take(in, end, take_value<std::uint64_t>(in, end), v);
}

inline std::string take_string(const std::uint8_t*& in, const std::uint8_t* end) {
  std::vector<char> chars;
  take_sized(in, end, chars);
  return std::string(chars.begin(), chars.end());
}
inline std::vector<std::string> take_strings(const std::uint8_t*& in, const std::uint8_t* end) {
  const auto n = take_value<std::uint64_t>(in, end);
  MOCAPZ_EXPECTS(n <= static_cast<std::uint64_t>(end - in) / sizeof(std::uint64_t), "a buffer holding the strings");
  std::vector<std::string> v(n);
  for (std::string& s : v) s = take_string(in, end);
  return v;
}

}  // namespace mocapz::bytes
