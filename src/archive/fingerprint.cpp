#include "archive/fingerprint.hpp"

#include <cstring>

namespace mocapz::archive {
namespace {

constexpr std::uint64_t kPrime1 = 0x9E3779B185EBCA87ull, kPrime2 = 0xC2B2AE3D27D4EB4Full,
                        kPrime3 = 0x165667B19E3779F9ull;

inline std::uint64_t rotl(std::uint64_t x, int r) { return (x << r) | (x >> (64 - r)); }
inline std::uint64_t round(std::uint64_t acc, std::uint64_t input) { return rotl(acc + input * kPrime2, 31) * kPrime1; }
inline std::uint64_t load64(const unsigned char* p) {
  std::uint64_t v;
  std::memcpy(&v, p, 8);
  return v;
}
inline std::uint64_t avalanche(std::uint64_t h) {
  h ^= h >> 33;
  h *= kPrime2;
  h ^= h >> 29;
  h *= kPrime3;
  return h ^ (h >> 32);
}

std::uint64_t hash(const unsigned char* p, std::size_t n, std::uint64_t seed) {
  std::uint64_t lane[4] = {seed + kPrime1 + kPrime2, seed + kPrime2, seed, seed - kPrime1};
  std::size_t i = 0;
  for (; i + 32 <= n; i += 32)
    for (int q = 0; q < 4; ++q) lane[q] = round(lane[q], load64(p + i + 8 * q));
  std::uint64_t h = rotl(lane[0], 1) + rotl(lane[1], 7) + rotl(lane[2], 12) + rotl(lane[3], 18) + n;
  for (; i + 8 <= n; i += 8) h = rotl(h ^ round(0, load64(p + i)), 27) * kPrime1 + kPrime3;
  for (; i < n; ++i) h = rotl(h ^ (p[i] * kPrime3), 11) * kPrime1;
  return avalanche(h);
}

}  // namespace

Fingerprint fingerprint(std::string_view data) {
  const auto* p = reinterpret_cast<const unsigned char*>(data.data());
  return {hash(p, data.size(), 0), hash(p, data.size(), kPrime3)};
}

}  // namespace mocapz::archive
