#include "codec/basis_product.hpp"

#include <algorithm>
#include <cstdlib>
#include <limits>

#if defined(__x86_64__) || defined(_M_X64)
#include <immintrin.h>
#define MOCAPZ_X86 1
#endif

namespace mocapz::codec {

BasisPanels::BasisPanels(int dimension, int components)
    : dimension_(dimension), components_(components), pairs_((components + 1) / 2) {
  const int panels = (dimension + kPanelRows - 1) / kPanelRows;
  data_.assign(std::size_t(panels) * pairs_ * kPanelRows * 2, 0);
}

void BasisPanels::found_largest() {
  largest_ = 0;
  for (const std::int16_t b : data_) largest_ = std::max(largest_, b < 0 ? -int(b) : int(b));
}

BasisPanels::BasisPanels(const std::int16_t* basis_q, int dimension, int components) : BasisPanels(dimension, components) {
  for (int j = 0; j < components; ++j)
    for (int d = 0; d < dimension; ++d) data_[offset(d, j)] = basis_q[std::size_t(j) * dimension + d];
  found_largest();
}

namespace {

constexpr int R = BasisPanels::kPanelRows;

// Per clip, its coefficients as int16 pairs packed in an int32 (low: even component), the form
// pmaddwd takes; odd counts padded with 0.
void pack_pairs(const std::int32_t* q, int components, std::int32_t* packed) {
  for (int k = 0; k < (components + 1) / 2; ++k) {
    const std::uint16_t lo = static_cast<std::uint16_t>(q[2 * k]);
    const std::uint16_t hi = 2 * k + 1 < components ? static_cast<std::uint16_t>(q[2 * k + 1]) : 0;
    packed[k] = static_cast<std::int32_t>(lo | (std::uint32_t(hi) << 16));
  }
}

// One panel, `count` clips, int32 sums: acc[c][i] for the panel's R rows.
void panel_scalar(const std::int16_t* panel, int pairs, const std::int32_t* const* packed, int count,
                  std::int32_t (*acc)[R]) {
  for (int c = 0; c < count; ++c) {
    for (int i = 0; i < R; ++i) acc[c][i] = 0;
    for (int k = 0; k < pairs; ++k) {
      const std::int32_t lo = static_cast<std::int16_t>(packed[c][k] & 0xffff), hi = static_cast<std::int16_t>(packed[c][k] >> 16);
      const std::int16_t* b = panel + std::size_t(k) * R * 2;
      for (int i = 0; i < R; ++i) acc[c][i] += b[2 * i] * lo + b[2 * i + 1] * hi;
    }
  }
}

#ifdef MOCAPZ_X86
void panel_sse2(const std::int16_t* panel, int pairs, const std::int32_t* const* packed, int count,
                std::int32_t (*acc)[R]) {
  __m128i a[4][2];
  for (int c = 0; c < 4; ++c) a[c][0] = a[c][1] = _mm_setzero_si128();
  for (int k = 0; k < pairs; ++k) {
    const __m128i* b = reinterpret_cast<const __m128i*>(panel + std::size_t(k) * R * 2);
    const __m128i b0 = _mm_loadu_si128(b), b1 = _mm_loadu_si128(b + 1);
    for (int c = 0; c < count; ++c) {
      const __m128i w = _mm_set1_epi32(packed[c][k]);
      a[c][0] = _mm_add_epi32(a[c][0], _mm_madd_epi16(b0, w));
      a[c][1] = _mm_add_epi32(a[c][1], _mm_madd_epi16(b1, w));
    }
  }
  for (int c = 0; c < count; ++c) {
    _mm_storeu_si128(reinterpret_cast<__m128i*>(acc[c]), a[c][0]);
    _mm_storeu_si128(reinterpret_cast<__m128i*>(acc[c] + 4), a[c][1]);
  }
}

// The pair's multiply-add and its sum in the accumulator: pmaddwd then paddd, or (AVX-512
// VNNI) one vpdpwssd — the same int32 sums (neither saturates). The VNNI instruction as
// assembly: an intrinsic needs its target on the shared kernel below, which would let the
// compiler put AVX-512 instructions in the AVX2 kernel too.
struct MaddAdd {
  [[gnu::target("avx2"), gnu::always_inline]] static inline __m256i step(__m256i acc, __m256i b, __m256i w) {
    return _mm256_add_epi32(acc, _mm256_madd_epi16(b, w));
  }
};
struct FusedMaddAdd {
  [[gnu::target("avx2"), gnu::always_inline]] static inline __m256i step(__m256i acc, __m256i b, __m256i w) {
    asm("vpdpwssd %2, %1, %0" : "+v"(acc) : "v"(b), "v"(w));
    return acc;
  }
};

// `Panels` consecutive panels at once (each `panel_size` entries after the one before): each
// clip's pair broadcast once for all of them, the loop shared — two while there are two (a
// 546-frame BVH motion of the ×5 archive, 156 components: its decode 2.95 → 2.72 ms against
// one a pass). The same integer sums in the same order per row.
template <int Panels, typename Step>
[[gnu::target("avx2"), gnu::always_inline]] inline void panels_simd(const std::int16_t* panel, std::size_t panel_size,
                                                                    int pairs, const std::int32_t* const* packed,
                                                                    int count, std::int32_t (*acc)[4][R]) {
  __m256i a[Panels][4];
  for (int p = 0; p < Panels; ++p)
    for (int c = 0; c < 4; ++c) a[p][c] = _mm256_setzero_si256();
  for (int k = 0; k < pairs; ++k) {
    __m256i b[Panels];
    for (int p = 0; p < Panels; ++p)
      b[p] = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(panel + p * panel_size + std::size_t(k) * R * 2));
    for (int c = 0; c < count; ++c) {
      const __m256i w = _mm256_set1_epi32(packed[c][k]);
      for (int p = 0; p < Panels; ++p) a[p][c] = Step::step(a[p][c], b[p], w);
    }
  }
  for (int p = 0; p < Panels; ++p)
    for (int c = 0; c < count; ++c) _mm256_storeu_si256(reinterpret_cast<__m256i*>(acc[p][c]), a[p][c]);
}

template <int Panels>
[[gnu::target("avx2")]] void panels_avx2(const std::int16_t* panel, std::size_t panel_size, int pairs,
                                         const std::int32_t* const* packed, int count, std::int32_t (*acc)[4][R]) {
  panels_simd<Panels, MaddAdd>(panel, panel_size, pairs, packed, count, acc);
}
template <int Panels>
[[gnu::target("avx2,avx512f,avx512vl,avx512vnni")]] void panels_avx512(const std::int16_t* panel, std::size_t panel_size,
                                                                        int pairs, const std::int32_t* const* packed,
                                                                        int count, std::int32_t (*acc)[4][R]) {
  panels_simd<Panels, FusedMaddAdd>(panel, panel_size, pairs, packed, count, acc);
}
#endif

}  // namespace

void BasisPanels::multiply(const std::int32_t* const* coefficients, int count, std::int64_t* const* out,
                           std::vector<std::int32_t>& scratch) const {
  const SimdTarget target = active_simd_target();
  // int32 sums are exact when Σ|q|·max|b| < 2^31 (each pmaddwd pair included): then every
  // target and order gives the same integers. Clips beyond that take the int64 loop, which
  // gives them too (on the shared data, every 5th motion: Σ|q|·max|b| ≤ 1.2e7, |q| ≤ 2,354).
  bool narrow = count <= 4;
  std::vector<std::int32_t>& packed_storage = scratch;
  packed_storage.resize(std::size_t(std::max(count, 0)) * std::max(pairs_, 1));
  const std::int32_t* packed[4] = {};
  for (int c = 0; c < count && narrow; ++c) {
    std::int64_t total = 0;
    for (int j = 0; j < components_; ++j) {
      const std::int32_t q = coefficients[c][j];
      narrow = narrow && q >= std::numeric_limits<std::int16_t>::min() && q <= std::numeric_limits<std::int16_t>::max();
      total += std::abs(std::int64_t(q));
    }
    narrow = narrow && total * largest_ < (std::int64_t(1) << 31);
    if (narrow) {
      pack_pairs(coefficients[c], components_, packed_storage.data() + std::size_t(c) * pairs_);
      packed[c] = packed_storage.data() + std::size_t(c) * pairs_;
    }
  }
  if (!narrow) {
    for (int c = 0; c < count; ++c)
      for (int d = 0; d < dimension_; ++d) {
        std::int64_t sum = 0;
        for (int j = 0; j < components_; ++j)
          sum += std::int64_t(data_[((std::size_t(d / R) * pairs_ + j / 2) * R + d % R) * 2 + j % 2]) * coefficients[c][j];
        out[c][d] = sum;
      }
    return;
  }
  std::int32_t acc[2][4][R];
  auto store = [&](int d0, const std::int32_t (*sums)[R]) {
    for (int c = 0; c < count; ++c)
      for (int i = 0; i < R && d0 + i < dimension_; ++i) out[c][d0 + i] = sums[c][i];
  };
  const std::size_t panel_size = std::size_t(pairs_) * R * 2;
  int d0 = 0;
#ifdef MOCAPZ_X86
  if (has_avx2(target)) {
    for (; d0 + R < dimension_; d0 += 2 * R) {  // two panels while there are two
      const std::int16_t* panel = data_.data() + std::size_t(d0 / R) * panel_size;
      if (target == SimdTarget::Avx512)
        panels_avx512<2>(panel, panel_size, pairs_, packed, count, acc);
      else
        panels_avx2<2>(panel, panel_size, pairs_, packed, count, acc);
      store(d0, acc[0]);
      store(d0 + R, acc[1]);
    }
  }
#endif
  for (; d0 < dimension_; d0 += R) {
    const std::int16_t* panel = data_.data() + std::size_t(d0 / R) * panel_size;
    switch (target) {
#ifdef MOCAPZ_X86
      case SimdTarget::Avx512: panels_avx512<1>(panel, panel_size, pairs_, packed, count, acc); break;
      case SimdTarget::Avx2: panels_avx2<1>(panel, panel_size, pairs_, packed, count, acc); break;
      case SimdTarget::Sse2: panel_sse2(panel, pairs_, packed, count, acc[0]); break;
#endif
      default: panel_scalar(panel, pairs_, packed, count, acc[0]); break;
    }
    store(d0, acc[0]);
  }
}

}  // namespace mocapz::codec
