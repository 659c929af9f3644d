// Stream 6's entropy coder: adaptive distributions of up to 16 symbols (the AV1 / Daala
// design) coded with two interleaved rANS states (Duda's asymmetric numeral systems in
// Giesen's interleaved form). Why not the range coder of entropy.hpp: decoding a symbol is a
// chain of dependent steps, and rANS's chain (mask, compare, multiply-add) is a third of the
// range coder's (divide, compare, multiply, carry), while two states let the CPU run two
// chains at once (docs/PIPELINE.md "The fix-up stream, format 6").
//
// Integers only, so the same bytes and symbols on every machine. The reader is safe for
// untrusted input: reading past the end yields zeros and sets `overrun()`, and a stream that
// does not end exactly where its states started (`finished()`: a truncated or lengthened
// one) is corrupt. Altered bytes decode as other symbols: the archive's checksums catch them.
#pragma once
#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <vector>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif
#if defined(__x86_64__)
#include <immintrin.h>  // Avx2Lanes
#endif

namespace mocapz::codec {

// An adaptive distribution over `size` symbols (2 to 16): symbol s has the bounds
// [edge[s], edge[s + 1]) of 2^15, at least kMinFrequency wide; edge[size] = 2^15 and the
// entries after it padding (padding(i), ≥ 2^15), so a search over the first 16 never counts
// them. After each symbol every inner bound moves 1/64 of the way towards where that symbol's
// certainty would put it.
struct SymbolCdf {
  static constexpr int kMaxSymbols = 16;
  static constexpr int kTotalBits = 15;
  static constexpr int kTotal = 1 << kTotalBits;
  static constexpr int kMinFrequency = 4;
  static constexpr int kAdaptShift = 6;
  // A stored prior p (0 to kPriorSteps) puts a bound kPriorUnit · p above the symbols'
  // minimum frequencies.
  static constexpr int kPriorUnit = 128, kPriorSteps = 255;

  std::uint16_t edge[kMaxSymbols + 1] = {};
  std::int16_t above = 0;  // kTotal − size·kMinFrequency, adapt()'s pull above the symbol (set by reset)
  int size = 0;

  // Bound i > size: 2^15 + (i − size)·kMinFrequency, exactly where adapt() would move it (bound
  // `size` and bound 0 are where it would move them too), so adapt() needs no mask of the inner
  // bounds: every other bound's step is 0.
  std::uint16_t padding(int i) const { return static_cast<std::uint16_t>(kTotal + (i - size) * kMinFrequency); }

  void reset(int symbols);                                   // even odds
  void reset(int symbols, const std::uint16_t* priors);      // symbols − 1 priors, checked
  void reset_valid(int symbols, const std::uint16_t* priors);  // the same, priors known valid
  // Whether `priors` are symbols − 1 non-decreasing steps of at most kPriorSteps.
  static bool valid_priors(int symbols, const std::uint16_t* priors);
  // find() and adapt() as plain loops over the bounds (what the vector forms must equal).
  int find_portable(std::uint32_t slot) const {
    int s = -1;
    for (int i = 0; i < kMaxSymbols; ++i) s += edge[i] <= slot ? 1 : 0;
    return s;
  }
  void adapt_portable(int symbol);

  // Inner bound i (1 ≤ i < size) moves towards i·kMinFrequency when symbol ≥ i, else towards
  // kTotal − (size − i)·kMinFrequency; the others stay. Integers only (SSE2 and the portable
  // loop give the same bounds: tests/test_rans.cpp).
  void adapt(int symbol);
  // The number of bounds edge[1 … 15] at or below `slot` (< 2^15): the symbol whose
  // interval holds it.
  int find(std::uint32_t slot) const;
};

#if defined(__SSE2__)
inline int SymbolCdf::find(std::uint32_t slot) const {
  const __m128i v = _mm_set1_epi16(static_cast<short>(slot));
  const __m128i zero = _mm_setzero_si128();
  // edge ≤ slot (unsigned) ⟺ edge − slot saturates to 0.
  const __m128i lo = _mm_cmpeq_epi16(_mm_subs_epu16(_mm_loadu_si128(reinterpret_cast<const __m128i*>(edge)), v), zero);
  const __m128i hi = _mm_cmpeq_epi16(_mm_subs_epu16(_mm_loadu_si128(reinterpret_cast<const __m128i*>(edge + 8)), v), zero);
  // The bounds increase, so the lanes at or below are a run from lane 0 (edge[0] = 0 is one).
  // (Counted in 64 bits: the complement is never 0, so no branch for that case.)
  return std::countr_zero(~std::uint64_t(static_cast<unsigned>(_mm_movemask_epi8(_mm_packs_epi16(lo, hi))))) - 1;
}

inline void SymbolCdf::adapt(int symbol) {
  // In int16 lanes the targets wrap as the bounds at and above 2^15 do (padding()), so those
  // lanes' steps are 0, as bound 0's is.
  alignas(16) static constexpr std::int16_t kIndex[16] = {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15};
  const __m128i s = _mm_set1_epi16(static_cast<short>(symbol));
  const __m128i above = _mm_set1_epi16(this->above);
  for (int h = 0; h < 2; ++h) {
    const __m128i index = _mm_load_si128(reinterpret_cast<const __m128i*>(kIndex + 8 * h));
    __m128i* e = reinterpret_cast<__m128i*>(edge + 8 * h);
    const __m128i value = _mm_loadu_si128(e);
    const __m128i floor = _mm_slli_epi16(index, 2);  // i·kMinFrequency
    const __m128i target = _mm_add_epi16(floor, _mm_and_si128(_mm_cmpgt_epi16(index, s), above));
    _mm_storeu_si128(e, _mm_add_epi16(value, _mm_srai_epi16(_mm_sub_epi16(target, value), kAdaptShift)));
  }
}
#else
inline int SymbolCdf::find(std::uint32_t slot) const { return find_portable(slot); }
inline void SymbolCdf::adapt(int symbol) { adapt_portable(symbol); }
#endif

// How a reader searches and adapts a distribution (RansReader::symbol<Lanes>), one per SIMD
// target: the plain loops, the build's own (SSE2 on x86-64), or all 16 bounds in one AVX2
// register, for code compiled for AVX2 (fixup_coding.cpp). Integers only: the same symbols.
struct PortableLanes {
  static int find(const SymbolCdf& c, std::uint32_t slot) { return c.find_portable(slot); }
  static void adapt(SymbolCdf& c, int symbol) { c.adapt_portable(symbol); }
};
struct BuildLanes {
  static int find(const SymbolCdf& c, std::uint32_t slot) { return c.find(slot); }
  static void adapt(SymbolCdf& c, int symbol) { c.adapt(symbol); }
};
#if defined(__x86_64__)
struct Avx2Lanes {
  [[gnu::target("avx2")]] static int find(const SymbolCdf& c, std::uint32_t slot) {
    const __m256i le = _mm256_cmpeq_epi16(
        _mm256_subs_epu16(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(c.edge)), _mm256_set1_epi16(static_cast<short>(slot))),
        _mm256_setzero_si256());
    // Two mask bits a bound; counted in 64 bits, so no branch for all 16 at or below.
    return std::countr_zero(~std::uint64_t(static_cast<unsigned>(_mm256_movemask_epi8(le)))) / 2 - 1;
  }
  [[gnu::target("avx2")]] static void adapt(SymbolCdf& c, int symbol) {
    const __m256i index = _mm256_setr_epi16(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);
    const __m256i above = _mm256_set1_epi16(c.above);
    __m256i* e = reinterpret_cast<__m256i*>(c.edge);
    const __m256i value = _mm256_loadu_si256(e);
    const __m256i target = _mm256_add_epi16(_mm256_slli_epi16(index, 2),
                                            _mm256_and_si256(_mm256_cmpgt_epi16(index, _mm256_set1_epi16(static_cast<short>(symbol))), above));
    _mm256_storeu_si256(e, _mm256_add_epi16(value, _mm256_srai_epi16(_mm256_sub_epi16(target, value), SymbolCdf::kAdaptShift)));
  }
};
#endif

class RansWriter {
 public:
  // Symbols are recorded in order (the distribution adapts now, as the reader's will) and
  // coded backwards by finish(), as rANS needs.
  void symbol(SymbolCdf& cdf, int s) {
    record(cdf.edge[s], static_cast<std::uint32_t>(cdf.edge[s + 1] - cdf.edge[s]));
    cdf.adapt(s);
  }
  void bits(std::uint32_t value, int count);  // equiprobable, any count up to 32
  std::vector<std::uint8_t> finish();          // the writer is then empty

 private:
  void record(std::uint32_t start, std::uint32_t frequency) { pending_.push_back(start | frequency << 16); }
  std::vector<std::uint32_t> pending_;  // start | frequency << 16
};

class RansReader {
 public:
  // Inline, as everything the reader does: an out-of-line member would take its address,
  // and its states would then live in memory for the whole walk, not in registers.
  RansReader(const std::uint8_t* data, std::size_t size)
      : at_(reinterpret_cast<std::uintptr_t>(data)), end_(at_ + size) {
    x_ = next_word();
    x_ |= next_word() << 16;
    y_ = next_word();
    y_ |= next_word() << 16;
  }
  template <typename Lanes = BuildLanes>
  int symbol(SymbolCdf& cdf) {
    // The state due is always x_; after its symbol the two trade places (no indexed state:
    // both stay in registers).
    std::uint32_t x = x_;
    x_ = y_;
    const std::uint32_t slot = x & (SymbolCdf::kTotal - 1);
    const int s = Lanes::find(cdf, slot);
    const std::uint32_t start = cdf.edge[s];
    x = static_cast<std::uint32_t>(cdf.edge[s + 1] - start) * (x >> SymbolCdf::kTotalBits) + slot - start;
    renormalize(x);
    y_ = x;
    Lanes::adapt(cdf, s);
    return s;
  }
  // Inline, as symbol() is: a call that takes the reader's address would keep its states in
  // memory rather than registers, and the two chains would wait on each other's stores.
  std::uint32_t bits(int count) {
    std::uint32_t value = 0;
    for (int left = count; left > 0;) {
      const int n = left < SymbolCdf::kTotalBits ? left : SymbolCdf::kTotalBits;
      left -= n;
      value = (value << n) | uniform(n);
    }
    return value;
  }
  bool overrun() const { return at_ > end_; }
  // Whether the stream ended where it should: every word read and both states back at the
  // start (a corrupt or truncated stream almost never is).
  bool finished() const { return at_ == end_ && x_ == kLow && y_ == kLow; }

 private:
  static constexpr std::uint32_t kLow = 1u << 16;  // states live in [2^16, 2^32)
  // Branch-free (whether a word is due is a coin flip the predictor would lose): the next
  // word is read either way and taken only when due. Past the end the words are 0 and the
  // place still moves on, so a place past the end says the stream ran out (overrun()).
  // (As masks: GCC turns a plain `due ? … : x` into that losing branch.)
  void renormalize(std::uint32_t& x) {
    const std::uint32_t due = 0u - static_cast<std::uint32_t>(x < kLow);  // all ones or 0
    const std::uint32_t w = word();
    x = (x & ~due) | (((x << 16) | w) & due);
    at_ += due & 2;
  }
  std::uint32_t uniform(int count) {  // count ≤ 15: a symbol of 2^count equal intervals
    std::uint32_t x = x_;
    x_ = y_;
    const int shift = SymbolCdf::kTotalBits - count;
    const std::uint32_t slot = x & (SymbolCdf::kTotal - 1);
    x = (x >> SymbolCdf::kTotalBits << shift) + (slot & ((1u << shift) - 1));
    renormalize(x);
    y_ = x;
    return slot >> shift;
  }
  std::uint32_t next_word() {
    const std::uint32_t w = word();
    at_ += 2;
    return w;
  }
  std::uint32_t word() const {  // the 16 bits at the place, 0 past the end
    std::uint16_t w = 0;  // two little-endian bytes, as one 16-bit load
    if (at_ + 2 <= end_) std::memcpy(&w, reinterpret_cast<const void*>(at_), 2);
    if constexpr (std::endian::native == std::endian::big) w = static_cast<std::uint16_t>(w >> 8 | w << 8);
    return w;
  }
  // The place of the next word and the end, as addresses (integers, so a place past the end
  // is no invalid pointer): two registers for the walk, not three.
  std::uintptr_t at_, end_;
  std::uint32_t x_ = 0, y_ = 0;  // the state due next, then the other
};

}  // namespace mocapz::codec
