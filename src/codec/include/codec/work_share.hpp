// The core stages' work (K-means, PCA) split between the processes of a job (docs/PIPELINE.md
// "Across machines"): each part does a contiguous run of fixed units — row blocks, clusters —
// and the collective calls combine what the parts did. The units never depend on the part
// count, and what is combined is either exact (integer sums, maxima) or each unit's own result
// (copied), so every result is the same bits at any part count.
#pragma once
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <functional>
#include <utility>
#include <vector>

#include "mocap/error.hpp"

namespace mocapz::codec {

struct WorkShare {
  int part = 0, parts = 1;
  // Collective calls, made by every part in the same order from the thread that runs the stage.
  std::function<void(std::vector<std::uint64_t>&)> max;  // element-wise maxima over the parts
  std::function<void(std::vector<std::int64_t>&)> sum;   // element-wise sums over the parts
  std::function<std::vector<std::vector<std::uint8_t>>(std::vector<std::uint8_t>&&)> gather_to_all;  // by part

  // Part p's run of `units` units: [units·p/parts, units·(p+1)/parts).
  std::pair<std::size_t, std::size_t> run(std::size_t units, int p) const {
    return {units * static_cast<std::size_t>(p) / static_cast<std::size_t>(parts),
            units * static_cast<std::size_t>(p + 1) / static_cast<std::size_t>(parts)};
  }
  std::pair<std::size_t, std::size_t> mine(std::size_t units) const { return run(units, part); }
};

// The units of `units` that this process works on: all without a share.
inline std::pair<std::size_t, std::size_t> my_units(const WorkShare* share, std::size_t units) {
  return share ? share->mine(units) : std::pair<std::size_t, std::size_t>{0, units};
}

// Collective: `data` (count values, unit u holding [u·per_unit, (u+1)·per_unit)) computed by
// each part for its run of units, copied to every part.
template <typename T>
void share_units(const WorkShare& share, std::size_t units, std::size_t per_unit, std::size_t count, T* data) {
  static_assert(std::is_trivially_copyable_v<T>);
  const auto span = [&](int p) {
    const auto [first, last] = share.run(units, p);
    return std::pair<std::size_t, std::size_t>{std::min(count, first * per_unit), std::min(count, last * per_unit)};
  };
  const auto [begin, end] = span(share.part);
  std::vector<std::uint8_t> mine((end - begin) * sizeof(T));
  if (!mine.empty()) std::memcpy(mine.data(), data + begin, mine.size());
  const std::vector<std::vector<std::uint8_t>> all = share.gather_to_all(std::move(mine));
  for (int p = 0; p < share.parts; ++p) {
    if (p == share.part) continue;
    const auto [from, to] = span(p);
    MOCAPZ_EXPECTS(all.at(p).size() == (to - from) * sizeof(T), "each part's run of units");
    if (to > from) std::memcpy(data + from, all[p].data(), all[p].size());
  }
}

}  // namespace mocapz::codec
