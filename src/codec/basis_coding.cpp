#include "codec/basis_coding.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cstring>
#include <queue>

#include "mocap/error.hpp"

namespace mocapz::codec {
namespace {

// Why not the motion streams' adaptive range coder: a reader decodes a whole basis (227 k
// entries for cmu's one cluster) before its first clip, and bit by bit that took ≈ 13 ms of
// every extract; a static prefix code read through one table lookup takes well under 1 ms
// for a few % more bytes (docs/CODEC.md "Format 4").
constexpr int kRowContexts = 9;   // row 0; later rows by the size of the value above
int context_of(int row, std::int64_t above) {
  return row == 0 ? 0 : 1 + std::min(7, static_cast<int>(std::bit_width(static_cast<std::uint64_t>(above < 0 ? -above : above))));
}
constexpr int kClasses = 17;      // |v| < 2^17: class n = bit_width(|v|), 1..17
constexpr int kSymbols = 1 + 2 * kClasses;  // 0; +class 1..17; −class 1..17
constexpr int kMaxCodeLength = 12;          // the decoder's table: 2^12 entries
constexpr int kHeaderBytes = (kSymbols + 1) / 2;  // code lengths, a nibble each
// The fast table's window: codes with their extra bits within 10 bits are 96 % of a real
// basis's entries (the ×5 database's 156-component one), and its 9 × 2 KiB stay in the L1
// cache, where an entry's lookup is the step its successor waits on (12 bits: 1.20 ms for
// that basis, 10: 1.01, 9: 1.09).
constexpr int kFastBits = 10;
static_assert(kFastBits <= 11, "a fast entry's change (< 2^(kFastBits − 1)) times 16 fits its int16");

int symbol_of(std::int64_t v, int& extra_bits, std::uint32_t& extra) {
  if (v == 0) return extra_bits = 0, 0;
  const std::uint64_t m = static_cast<std::uint64_t>(v < 0 ? -v : v);
  const int n = std::bit_width(m);
  extra_bits = n - 1;
  extra = static_cast<std::uint32_t>(m & ((std::uint64_t(1) << (n - 1)) - 1));
  return v > 0 ? n : kClasses + n;
}

// Code lengths (≤ kMaxCodeLength) of a Huffman code for these counts; absent symbols 0.
// Counts are halved (present ones kept ≥ 1) until the longest code fits: deterministic.
std::array<std::uint8_t, kSymbols> code_lengths(std::array<std::uint64_t, kSymbols> counts) {
  std::array<std::uint8_t, kSymbols> lengths{};
  for (;;) {
    std::vector<int> present;
    for (int s = 0; s < kSymbols; ++s)
      if (counts[s] > 0) present.push_back(s);
    lengths.fill(0);
    if (present.size() == 1) lengths[present[0]] = 1;
    if (present.size() <= 1) return lengths;
    // Nodes (weight, index): leaves first, then merges; ties broken by index (deterministic).
    std::vector<int> parent;
    using Item = std::pair<std::uint64_t, int>;
    std::priority_queue<Item, std::vector<Item>, std::greater<>> queue;
    for (int s : present) {
      queue.push({counts[s], static_cast<int>(parent.size())});
      parent.push_back(-1);
    }
    while (queue.size() > 1) {
      const Item a = queue.top();
      queue.pop();
      const Item b = queue.top();
      queue.pop();
      const int node = static_cast<int>(parent.size());
      parent.push_back(-1);
      parent[a.second] = parent[b.second] = node;
      queue.push({a.first + b.first, node});
    }
    int longest = 0;
    for (std::size_t i = 0; i < present.size(); ++i) {
      int depth = 0;
      for (int k = static_cast<int>(i); parent[k] >= 0; k = parent[k]) ++depth;
      lengths[present[i]] = static_cast<std::uint8_t>(depth);
      longest = std::max(longest, depth);
    }
    if (longest <= kMaxCodeLength) return lengths;
    for (std::uint64_t& c : counts)
      if (c > 0) c = std::max<std::uint64_t>(1, c / 2);
  }
}

// Canonical codes from lengths (shorter first, then by symbol); false when the lengths are no
// prefix code (their Kraft sum exceeds 1): a corrupt header.
bool canonical_codes(const std::array<std::uint8_t, kSymbols>& lengths, std::array<std::uint32_t, kSymbols>& codes) {
  std::uint32_t code = 0;
  std::uint64_t kraft = 0;
  for (int length = 1; length <= kMaxCodeLength; ++length) {
    for (int s = 0; s < kSymbols; ++s)
      if (lengths[s] == length) {
        codes[s] = code++;
        kraft += std::uint64_t(1) << (kMaxCodeLength - length);
      }
    code <<= 1;
  }
  return kraft <= (std::uint64_t(1) << kMaxCodeLength);
}

class BitWriter {
 public:
  void put(std::uint32_t bits, int count) {  // MSB first
    for (int i = count - 1; i >= 0; --i) {
      current_ = static_cast<std::uint8_t>(current_ << 1 | ((bits >> i) & 1u));
      if (++filled_ == 8) out_.push_back(current_), current_ = 0, filled_ = 0;
    }
  }
  std::vector<std::uint8_t> finish() {
    if (filled_ > 0) out_.push_back(static_cast<std::uint8_t>(current_ << (8 - filled_)));
    return std::move(out_);
  }

 private:
  std::vector<std::uint8_t> out_;
  std::uint8_t current_ = 0;
  int filled_ = 0;
};

// Reads MSB-first bits through one unaligned 64-bit load per entry (the bytes are copied
// with zero bytes after them, at least 16, so neither its load nor BitBuffer's, up to 7 bytes
// ahead of the position, leaves the buffer): ≥ 57 bits in view.
class BitReader {
 public:
  BitReader(const std::uint8_t* data, std::size_t size, std::size_t padding = 16)
      : bytes_(data, data + size), size_bits_(8 * std::uint64_t(size)) {
    bytes_.resize(size + padding, 0);
  }
  // The next bits, left-aligned (zeros past the end); valid while !overrun().
  std::uint64_t window() const {
    std::uint64_t v;
    std::memcpy(&v, bytes_.data() + (position_ >> 3), sizeof v);
    return __builtin_bswap64(v) << (position_ & 7);
  }
  std::uint32_t take(int count) {  // 1..32 bits
    const std::uint32_t v = static_cast<std::uint32_t>(window() >> (64 - count));
    consume(count);
    return v;
  }
  void consume(int count) { position_ += static_cast<std::uint64_t>(count); }
  // Past the end: every later window() would leave the buffer, so callers stop at once.
  bool overrun() const { return position_ > size_bits_; }
  const std::uint8_t* data() const { return bytes_.data(); }
  std::uint64_t size_bits() const { return size_bits_; }
  std::uint64_t position() const { return position_; }

 private:
  std::vector<std::uint8_t> bytes_;
  std::uint64_t size_bits_, position_ = 0;
};

// The entries' reader: the next bits kept in a register, refilled without a branch (whole
// bytes up to 56–63 bits in view; the bits below them are the stream's own, so OR-ing them
// again changes nothing), one refill for two entries: 6.9 → 5.7 ns an entry against
// BitReader's load and byte swap per entry (a 156-component basis of the ×5 database).
class BitBuffer {
 public:
  BitBuffer() = default;
  explicit BitBuffer(const BitReader& from)
      : data_(from.data()), next_(from.data() + (from.position() >> 3)), size_bits_(from.size_bits()) {
    refill();
    consume(static_cast<int>(from.position() & 7));
  }
  void refill() {
    std::uint64_t v;
    std::memcpy(&v, next_, sizeof v);  // next_ ≤ size + 7 while !overrun(): in the padding
    window_ |= __builtin_bswap64(v) >> held_;
    next_ += (63 - held_) >> 3;
    held_ |= 56;
  }
  std::uint64_t peek() const { return window_; }  // the next bits, left-aligned
  void consume(int count) { window_ <<= count, held_ -= count; }
  bool overrun() const { return 8 * std::uint64_t(next_ - data_) - held_ > size_bits_; }

 private:
  const std::uint8_t* data_ = nullptr;
  const std::uint8_t* next_ = nullptr;
  std::uint64_t size_bits_ = 0;
  std::uint64_t window_ = 0;
  int held_ = 0;  // bits of window_ counted as read ahead
};

// The value an entry is coded as: the row's value, or its change from the row above.
template <typename Visit>
void walk_entries(const ClusterModel& m, int dimension, int rows, int first, int step, Visit&& visit) {
  const int width = dimension / rows;
  for (int j = first; j < m.components; j += step) {
    const int shift = m.basis_shift[j];
    const std::int32_t* b = m.basis_q.data() + std::size_t(j) * dimension;
    for (int r = 0; r < rows; ++r)
      for (int i = 0; i < width; ++i) {
        const std::int32_t v = b[r * width + i];
        MOCAPZ_EXPECTS(v % (std::int32_t(1) << shift) == 0, "basis entries that are multiples of 2^shift");
        const std::int32_t above = r > 0 ? b[(r - 1) * width + i] >> shift : 0;
        visit(context_of(r, above), std::int64_t(v >> shift) - above);
      }
  }
}

}  // namespace

std::vector<std::uint8_t> write_basis_stream(const ClusterModel& model, int dimension, int rows_per_clip, int streams) {
  MOCAPZ_EXPECTS(rows_per_clip > 0 && dimension % rows_per_clip == 0, "a dimension of whole rows");
  MOCAPZ_EXPECTS(model.basis_q.size() == std::size_t(model.components) * dimension &&
                     model.basis_shift.size() == std::size_t(model.components),
                 "a basis and a shift per component");
  MOCAPZ_EXPECTS(streams == 1 || streams == kBasisStreams, "one stream (formats 4-6) or format 7's");
  if (model.components == 0 && streams > 1) return {};  // format 7: no header for no entries
  std::array<std::array<std::uint64_t, kSymbols>, kRowContexts> counts{};
  walk_entries(model, dimension, rows_per_clip, 0, 1, [&](int ctx, std::int64_t v) {
    int extra_bits = 0;
    std::uint32_t extra = 0;
    ++counts[ctx][symbol_of(v, extra_bits, extra)];
  });
  std::array<std::array<std::uint8_t, kSymbols>, kRowContexts> lengths;
  std::array<std::array<std::uint32_t, kSymbols>, kRowContexts> codes{};
  BitWriter header;
  for (int c = 0; c < kRowContexts; ++c) {
    lengths[c] = code_lengths(counts[c]);
    canonical_codes(lengths[c], codes[c]);
    for (int s = 0; s < 2 * kHeaderBytes; ++s) header.put(s < kSymbols ? lengths[c][s] : 0, 4);
  }
  std::vector<std::uint8_t> out = header.finish();
  // Stream s: components s, s + streams, …, each byte-aligned after the one before; all but
  // the last stream's byte length first (format 7).
  std::vector<std::vector<std::uint8_t>> coded;
  for (int first = 0; first < streams; ++first) {
    BitWriter bits;
    walk_entries(model, dimension, rows_per_clip, first, streams, [&](int ctx, std::int64_t v) {
      int extra_bits = 0;
      std::uint32_t extra = 0;
      const int s = symbol_of(v, extra_bits, extra);
      bits.put(codes[ctx][s], lengths[ctx][s]);
      bits.put(extra, extra_bits);
    });
    coded.push_back(bits.finish());
  }
  for (int k = 0; k + 1 < streams; ++k) {
    MOCAPZ_EXPECTS(coded[k].size() <= UINT32_MAX, "a stream whose length fits its uint32");
    for (int b = 0; b < 4; ++b) out.push_back(static_cast<std::uint8_t>(coded[k].size() >> (8 * b)));
  }
  for (const std::vector<std::uint8_t>& c : coded) out.insert(out.end(), c.begin(), c.end());
  return out;
}

namespace {

// A header's decoding tables. Per context: for every 12-bit window, what the code that starts
// it says — its length (bits 0–3; 0: no code does, a corrupt stream if met), its extra bits e
// (4–8), sign (9), whether the value is not 0 (10) and the bits it takes in all (11–15) — so
// an entry decodes without a branch on its value. And the fast table, by the first kFastBits
// bits: where a code and its extra bits lie within them, the change itself and the bits it
// takes ((change << 4) | bits: one load an entry, no arithmetic on the class); 0 where they do
// not (the first table then says).
struct CodeTables {
  std::vector<std::uint16_t> table = std::vector<std::uint16_t>(std::size_t(kRowContexts) << kMaxCodeLength, 0);
  std::vector<std::int16_t> fast = std::vector<std::int16_t>(std::size_t(kRowContexts) << kFastBits, 0);
};

CodeTables read_code_tables(BitReader& in) {
  CodeTables tables;
  for (int c = 0; c < kRowContexts; ++c) {
    std::array<std::uint8_t, kSymbols> lengths{};
    for (int s = 0; s < 2 * kHeaderBytes; ++s) {
      const std::uint32_t length = in.take(4);
      if (in.overrun()) throw CorruptStreamError("corrupt basis stream: truncated");
      if (s < kSymbols) lengths[s] = static_cast<std::uint8_t>(length);
      if (length > kMaxCodeLength) throw CorruptStreamError("corrupt basis stream: code length out of range");
    }
    std::array<std::uint32_t, kSymbols> codes{};
    if (!canonical_codes(lengths, codes)) throw CorruptStreamError("corrupt basis stream: not a prefix code");
    std::uint16_t* t = tables.table.data() + (std::size_t(c) << kMaxCodeLength);
    std::int16_t* f = tables.fast.data() + (std::size_t(c) << kFastBits);
    for (int s = 0; s < kSymbols; ++s) {
      if (lengths[s] == 0) continue;
      const int n = s > kClasses ? s - kClasses : s;  // class; 0 for the value 0
      const int extra_bits = n > 0 ? n - 1 : 0;
      const std::uint16_t what = static_cast<std::uint16_t>(lengths[s] | extra_bits << 4 | (s > kClasses ? 1 : 0) << 9 |
                                                            (s != 0 ? 1 : 0) << 10 | (lengths[s] + extra_bits) << 11);
      const int free_bits = kMaxCodeLength - lengths[s];
      const std::uint32_t first = codes[s] << free_bits;
      for (std::uint32_t k = 0; k < (1u << free_bits); ++k) t[first + k] = what;
      if (lengths[s] + extra_bits > kFastBits) continue;
      const int fast_free = kFastBits - lengths[s];
      for (std::uint32_t k = 0; k < (1u << fast_free); ++k) {
        const std::int32_t m = n > 0 ? static_cast<std::int32_t>((1u << extra_bits) | k >> (fast_free - extra_bits)) : 0;
        const std::int32_t change = s > kClasses ? -m : m;
        f[(codes[s] << fast_free) + k] = static_cast<std::int16_t>(change * 16 + lengths[s] + extra_bits);
      }
    }
  }
  return tables;
}

// The next entry's change from the value above; `context` is its context << kFastBits. A
// code no table holds sets `bad` (and takes no bits): the caller throws after the row, so
// the entry loop has no call in it (one kept its bit buffers out of the registers).
inline std::int32_t next_change(BitBuffer& bits, const CodeTables& t, std::uint32_t context, bool& bad) {
  const std::uint64_t w = bits.peek();
  const std::int16_t fast = t.fast[context + static_cast<std::uint32_t>(w >> (64 - kFastBits))];
  std::int32_t change = fast >> 4;
  int used = fast & 15;
  if (used == 0) [[unlikely]] {  // a long code or many extra bits (a large change)
    const std::uint16_t what = t.table[(context >> kFastBits << kMaxCodeLength) + (w >> (64 - kMaxCodeLength))];
    const int length = what & 15, e = (what >> 4) & 31;
    bad |= length == 0;
    const std::uint64_t above_extra = (w << length) >> 32;  // the next 32 bits
    const std::int64_t m = static_cast<std::int64_t>((std::uint64_t((what >> 10) & 1) << e) | above_extra >> (32 - e));
    const std::int64_t negative = (what >> 9) & 1;
    change = static_cast<std::int32_t>((m ^ -negative) + negative);  // |change| < 2^17
    used = what >> 11;
  }
  bits.consume(used);
  return change;
}

// Per column of the N components being read: the previous row's value (unshifted), the
// context it gives the entry below (<< kFastBits; both 0 on a component's first row), and
// the row's changes as read.
struct Columns {
  std::vector<std::int32_t> value;
  std::vector<std::uint32_t> context;
  std::vector<std::int32_t> change;
};

// Components first, first + 1, …, first + N − 1, each from its own stream `bits[k]`, read in
// lockstep: N independent chains of dependent lookups, not one (format 7: docs/FORMAT.md).
// A row's codes are read first (the chains and nothing else), then its values, ranges and
// contexts in loops of their own (vectorised: 55 → 48 instructions an entry in all, the
// chains alone ≈ 24), then each entry handed to store(component, index, value) once its
// row is checked: a corrupt stream throws before the store's caller sees any of it.
template <int N, typename Store>
int read_components(BitBuffer* streams, const CodeTables& t, int first, int rows, int width, const std::uint8_t* shifts,
                    int basis_bits, Columns& columns, Store& store) {
  BitBuffer bits[N];
  int shift[N];
  for (int k = 0; k < N; ++k) {
    bits[k] = streams[k];
    shift[k] = shifts[first + k];
    if (shift[k] >= basis_bits - 1) throw CorruptStreamError("corrupt basis stream: shift out of range");
  }
  const std::size_t n = std::size_t(N) * width;
  columns.value.assign(n, 0);
  columns.context.assign(n, 0);
  columns.change.resize(n);
  std::int32_t* const value = columns.value.data();
  std::uint32_t* const context = columns.context.data();
  std::int32_t* const change = columns.change.data();
  int largest = 0;
  for (int r = 0; r < rows; ++r) {
    bool bad = false;
    for (int i = 0; i < width; ++i) {
      // ≥ 56 bits in view after a refill: two entries' codes (≤ 12 bits) and extra bits (≤ 16).
      if ((i & 1) == 0)
        for (int k = 0; k < N; ++k) bits[k].refill();
      for (int k = 0; k < N; ++k) change[k * width + i] = next_change(bits[k], t, context[k * width + i], bad);
    }
    if (bad) throw CorruptStreamError("corrupt basis stream: no such code");
    for (int k = 0; k < N; ++k) {
      if (bits[k].overrun()) throw CorruptStreamError("corrupt basis stream: truncated");
      std::int32_t* const v = value + k * width;
      const std::int32_t* const d = change + k * width;
      std::uint32_t* const c = context + k * width;
      std::uint32_t top = 0;  // the row's largest |value|: |change| < 2^17 and |value above| < 2^15
      for (int i = 0; i < width; ++i) {
        v[i] += d[i];
        const std::uint32_t magnitude = static_cast<std::uint32_t>(v[i] < 0 ? -v[i] : v[i]);
        top = std::max(top, magnitude);
        // context_of(1, v): 1 + min(7, bit_width(|v|)), counted without a branch or a table
        const std::uint32_t width_to_7 = (magnitude >= 1) + (magnitude >= 2) + (magnitude >= 4) + (magnitude >= 8) +
                                         (magnitude >= 16) + (magnitude >= 32) + (magnitude >= 64);
        c[i] = (1 + width_to_7) << kFastBits;
      }
      // |v · 2^shift| < 2^(basis_bits − 1), the basis range, iff |v| < 2^(basis_bits − 1 − shift).
      if (top >> (basis_bits - 1 - shift[k]) != 0) throw CorruptStreamError("corrupt basis stream: entry out of range");
      largest = std::max(largest, static_cast<int>(top << shift[k]));
    }
    for (int k = 0; k < N; ++k)
      for (int i = 0; i < width; ++i)
        store(first + k, r * width + i, static_cast<std::int16_t>(value[k * width + i] * (std::int32_t(1) << shift[k])));
  }
  for (int k = 0; k < N; ++k) streams[k] = bits[k];
  return largest;
}

// The stream's entries, component after component (in `streams` interleaved streams: format
// 7 has kBasisStreams, formats 4–6 one), each handed to store(component, index, value);
// returns the largest |entry|. Format 7 stores nothing for a cluster without components.
template <typename Store>
int read_entries(const std::uint8_t* bytes, std::size_t size, int components, int dimension, int rows_per_clip,
                 const std::uint8_t* shifts, int basis_bits, int streams, Store&& store) {
  MOCAPZ_EXPECTS(rows_per_clip > 0 && dimension % rows_per_clip == 0, "a dimension of whole rows");
  MOCAPZ_EXPECTS(streams == 1 || streams == kBasisStreams, "one stream (formats 4-6) or format 7's");
  if (components == 0 && streams > 1) {
    if (size != 0) throw CorruptStreamError("corrupt basis stream: bytes for a cluster without components");
    return 0;
  }
  const int width = dimension / rows_per_clip;
  BitReader header(bytes, std::min<std::size_t>(size, kRowContexts * kHeaderBytes));
  const CodeTables tables = read_code_tables(header);
  // Where each stream's bytes lie: after the header, the lengths of all but the last (uint32,
  // little-endian), checked against what is there.
  std::size_t at = kRowContexts * kHeaderBytes + 4 * std::size_t(streams - 1);
  if (size < at) throw CorruptStreamError("corrupt basis stream: truncated");
  std::vector<BitReader> readers;
  for (int k = 0; k < streams; ++k) {
    std::size_t length = size - at;
    if (k + 1 < streams) {
      const std::uint8_t* l = bytes + kRowContexts * kHeaderBytes + 4 * k;
      length = std::size_t(l[0]) | std::size_t(l[1]) << 8 | std::size_t(l[2]) << 16 | std::size_t(l[3]) << 24;
      if (length > size - at) throw CorruptStreamError("corrupt basis stream: a stream longer than the bytes");
    }
    // A row is read before its end is checked: its entries take at most 28 bits each
    // (kMaxCodeLength + 16 extra bits), so that many zero bytes follow each copy.
    readers.emplace_back(bytes + at, length, 4 * std::size_t(width) + 32);
    at += length;
  }
  std::vector<BitBuffer> bits(readers.begin(), readers.end());
  Columns columns;
  int largest = 0;
  static_assert(kBasisStreams == 2, "read_components<1> and <kBasisStreams> are all a group can need");
  for (int first = 0; first < components; first += streams) {
    const int n = std::min(streams, components - first);
    largest = std::max(largest, n == 1 ? read_components<1>(bits.data(), tables, first, rows_per_clip, width, shifts,
                                                            basis_bits, columns, store)
                                       : read_components<kBasisStreams>(bits.data(), tables, first, rows_per_clip, width,
                                                                        shifts, basis_bits, columns, store));
  }
  return largest;
}

}  // namespace

std::vector<std::int16_t> read_basis_stream(const std::uint8_t* bytes, std::size_t size, int components, int dimension,
                                            int rows_per_clip, const std::uint8_t* shifts, int basis_bits, int streams) {
  std::vector<std::int16_t> out(std::size_t(components) * dimension);
  read_entries(bytes, size, components, dimension, rows_per_clip, shifts, basis_bits, streams,
               [&](int j, int d, std::int16_t v) { out[std::size_t(j) * dimension + d] = v; });
  return out;
}

namespace {

// read_basis_panels, compiled for each SIMD target below (flatten: everything it calls with
// it): the integer steps of each row's values, ranges and contexts in wider vectors, the same
// integers on each.
[[gnu::always_inline]] inline BasisPanels read_basis_panels_body(const std::uint8_t* bytes, std::size_t size,
                                                                int components, int dimension, int rows_per_clip,
                                                                const std::uint8_t* shifts, int basis_bits, int streams) {
  BasisPanels panels(dimension, components);
  // Where each entry goes: its column's place plus its component's (an add per entry, not
  // the panel arithmetic and a running maximum: 5.7 → 4.7 ns an entry on the ×5 archive's
  // 156 × 1,716 basis).
  std::vector<std::size_t> at(static_cast<std::size_t>(std::max(dimension, 0)));
  for (int d = 0; d < dimension; ++d) at[d] = panels.offset(d, 0);
  std::int16_t* const entries = panels.entries();
  panels.set_largest(read_entries(bytes, size, components, dimension, rows_per_clip, shifts, basis_bits, streams,
                                  [&](int j, int d, std::int16_t v) { entries[at[d] + panels.offset(0, j)] = v; }));
  return panels;
}

#if defined(__x86_64__) || defined(__i386__)
[[gnu::target("avx2"), gnu::flatten]] BasisPanels read_basis_panels_avx2(const std::uint8_t* bytes, std::size_t size,
                                                                        int components, int dimension, int rows_per_clip,
                                                                        const std::uint8_t* shifts, int basis_bits,
                                                                        int streams) {
  return read_basis_panels_body(bytes, size, components, dimension, rows_per_clip, shifts, basis_bits, streams);
}
[[gnu::target("avx2,avx512f,avx512vl,avx512dq,avx512bw"), gnu::flatten]] BasisPanels read_basis_panels_avx512(
    const std::uint8_t* bytes, std::size_t size, int components, int dimension, int rows_per_clip,
    const std::uint8_t* shifts, int basis_bits, int streams) {
  return read_basis_panels_body(bytes, size, components, dimension, rows_per_clip, shifts, basis_bits, streams);
}
#endif

}  // namespace

BasisPanels read_basis_panels(const std::uint8_t* bytes, std::size_t size, int components, int dimension,
                              int rows_per_clip, const std::uint8_t* shifts, int basis_bits, int streams) {
#if defined(__x86_64__) || defined(__i386__)
  const SimdTarget target = active_simd_target();
  if (target == SimdTarget::Avx512)
    return read_basis_panels_avx512(bytes, size, components, dimension, rows_per_clip, shifts, basis_bits, streams);
  if (target == SimdTarget::Avx2)
    return read_basis_panels_avx2(bytes, size, components, dimension, rows_per_clip, shifts, basis_bits, streams);
#endif
  return read_basis_panels_body(bytes, size, components, dimension, rows_per_clip, shifts, basis_bits, streams);
}

}  // namespace mocapz::codec
