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
  explicit BitBuffer(const BitReader& from)
      : data_(from.data()), size_bits_(from.size_bits()), next_(from.position() >> 3) {
    refill();
    consume(static_cast<int>(from.position() & 7));
  }
  void refill() {
    std::uint64_t v;
    std::memcpy(&v, data_ + next_, sizeof v);  // next_ ≤ size + 7 while !overrun(): in the padding
    window_ |= __builtin_bswap64(v) >> held_;
    next_ += (63 - held_) >> 3;
    held_ |= 56;
  }
  std::uint64_t peek() const { return window_; }  // the next bits, left-aligned
  void consume(int count) { window_ <<= count, held_ -= count; }
  bool overrun() const { return 8 * next_ - held_ > size_bits_; }

 private:
  const std::uint8_t* data_;
  std::uint64_t size_bits_, next_;
  std::uint64_t window_ = 0;
  int held_ = 0;  // bits of window_ counted as read ahead
};

// The value an entry is coded as: the row's value, or its change from the row above.
template <typename Visit>
void walk_entries(const ClusterModel& m, int dimension, int rows, Visit&& visit) {
  const int width = dimension / rows;
  for (int j = 0; j < m.components; ++j) {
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

std::vector<std::uint8_t> write_basis_stream(const ClusterModel& model, int dimension, int rows_per_clip) {
  MOCAPZ_EXPECTS(rows_per_clip > 0 && dimension % rows_per_clip == 0, "a dimension of whole rows");
  MOCAPZ_EXPECTS(model.basis_q.size() == std::size_t(model.components) * dimension &&
                     model.basis_shift.size() == std::size_t(model.components),
                 "a basis and a shift per component");
  std::array<std::array<std::uint64_t, kSymbols>, kRowContexts> counts{};
  walk_entries(model, dimension, rows_per_clip, [&](int ctx, std::int64_t v) {
    int extra_bits = 0;
    std::uint32_t extra = 0;
    ++counts[ctx][symbol_of(v, extra_bits, extra)];
  });
  std::array<std::array<std::uint8_t, kSymbols>, kRowContexts> lengths;
  std::array<std::array<std::uint32_t, kSymbols>, kRowContexts> codes{};
  BitWriter out;
  for (int c = 0; c < kRowContexts; ++c) {
    lengths[c] = code_lengths(counts[c]);
    canonical_codes(lengths[c], codes[c]);
    for (int s = 0; s < 2 * kHeaderBytes; ++s) out.put(s < kSymbols ? lengths[c][s] : 0, 4);
  }
  walk_entries(model, dimension, rows_per_clip, [&](int ctx, std::int64_t v) {
    int extra_bits = 0;
    std::uint32_t extra = 0;
    const int s = symbol_of(v, extra_bits, extra);
    out.put(codes[ctx][s], lengths[ctx][s]);
    out.put(extra, extra_bits);
  });
  return out.finish();
}

namespace {

// The stream's entries in order, each handed to store(component, index, value); a row's
// values are checked once the row is read (a corrupt stream throws before the store's
// caller sees any of it).
template <typename Store>
void read_entries(const std::uint8_t* bytes, std::size_t size, int components, int dimension, int rows_per_clip,
                  const std::uint8_t* shifts, int basis_bits, Store&& store) {
  MOCAPZ_EXPECTS(rows_per_clip > 0 && dimension % rows_per_clip == 0, "a dimension of whole rows");
  const int width = dimension / rows_per_clip;
  // A row is read before its end is checked: its entries take at most 28 bits each
  // (kMaxCodeLength + 16 extra bits), so that many zero bytes follow the copy.
  BitReader in(bytes, size, 4 * std::size_t(width) + 32);
  // Per context: for every 12-bit window, what the code that starts it says — its length
  // (bits 0–3; 0: no code does, a corrupt stream if met), its extra bits e (4–8), sign (9)
  // whether the value is not 0 (10) and the bits it takes in all (11–15) — so an entry
  // decodes without a branch on its value. And the fast table, by the first kFastBits bits:
  // where a code and its extra bits lie within them, the change itself and the bits it takes
  // ((change << 4) | bits: one load an entry, no arithmetic on the class); 0 where they do
  // not (the first table then says).
  std::vector<std::uint16_t> table(std::size_t(kRowContexts) << kMaxCodeLength, 0);
  std::vector<std::int16_t> fast(std::size_t(kRowContexts) << kFastBits, 0);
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
    std::uint16_t* t = table.data() + (std::size_t(c) << kMaxCodeLength);
    std::int16_t* f = fast.data() + (std::size_t(c) << kFastBits);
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
  // Per column: the previous row's value (unshifted) and the table of its context; both 0
  // on a component's first row (no prediction, context 0).
  std::vector<std::int64_t> row(width);
  std::vector<std::uint32_t> row_table(width);
  std::array<std::uint32_t, 129> table_of_above{};  // context_of(1, v) << kFastBits by min(|v|, 128)
  for (int v = 0; v <= 128; ++v) table_of_above[v] = static_cast<std::uint32_t>(context_of(1, v)) << kFastBits;
  BitBuffer bits(in);
  std::uint64_t entry = 0;
  for (int j = 0; j < components; ++j) {
    const int shift = shifts[j];
    if (shift >= basis_bits - 1) throw CorruptStreamError("corrupt basis stream: shift out of range");
    std::fill(row.begin(), row.end(), 0);
    std::fill(row_table.begin(), row_table.end(), 0);
    for (int r = 0; r < rows_per_clip; ++r) {
      const int row_start = r * width;
      std::uint64_t magnitudes = 0;  // the row's |values| OR-ed: each < 2^k iff this is
      for (int i = 0; i < width; ++i) {
        // ≥ 56 bits in view after a refill: two entries' codes (≤ 12 bits) and extra bits (≤ 16).
        if ((entry++ & 1) == 0) bits.refill();
        const std::uint64_t w = bits.peek();
        const std::uint32_t at = row_table[i] + static_cast<std::uint32_t>(w >> (64 - kFastBits));
        std::int64_t change = fast[at] >> 4;
        int used = fast[at] & 15;
        if (used == 0) [[unlikely]] {  // a long code or many extra bits (a large change)
          const std::uint16_t what = table[(row_table[i] >> kFastBits << kMaxCodeLength) + (w >> (64 - kMaxCodeLength))];
          const int length = what & 15, e = (what >> 4) & 31;
          if (length == 0) throw CorruptStreamError("corrupt basis stream: no such code");
          const std::uint64_t above_extra = (w << length) >> 32;  // the next 32 bits
          const std::int64_t m =
              static_cast<std::int64_t>((std::uint64_t((what >> 10) & 1) << e) | above_extra >> (32 - e));
          const std::int64_t negative = (what >> 9) & 1;
          change = (m ^ -negative) + negative;
          used = what >> 11;
        }
        bits.consume(used);
        const std::int64_t v = row[i] + change;  // |change| < 2^17 and |row| < 2^15 (the row above checked)
        const std::uint64_t magnitude = static_cast<std::uint64_t>(v < 0 ? -v : v);
        magnitudes |= magnitude;
        row[i] = v;
        row_table[i] = table_of_above[std::min<std::uint64_t>(magnitude, 128)];
        store(j, row_start + i, static_cast<std::int16_t>(v * (std::int64_t(1) << shift)));
      }
      if (bits.overrun()) throw CorruptStreamError("corrupt basis stream: truncated");
      // |v · 2^shift| < 2^(basis_bits − 1), the basis range, iff |v| < 2^(basis_bits − 1 − shift).
      if (magnitudes >> (basis_bits - 1 - shift) != 0) throw CorruptStreamError("corrupt basis stream: entry out of range");
    }
  }
}

}  // namespace

std::vector<std::int16_t> read_basis_stream(const std::uint8_t* bytes, std::size_t size, int components, int dimension,
                                            int rows_per_clip, const std::uint8_t* shifts, int basis_bits) {
  std::vector<std::int16_t> out(std::size_t(components) * dimension);
  read_entries(bytes, size, components, dimension, rows_per_clip, shifts, basis_bits,
               [&](int j, int d, std::int16_t v) { out[std::size_t(j) * dimension + d] = v; });
  return out;
}

BasisPanels read_basis_panels(const std::uint8_t* bytes, std::size_t size, int components, int dimension,
                              int rows_per_clip, const std::uint8_t* shifts, int basis_bits) {
  BasisPanels panels(dimension, components);
  // Where each entry goes: its column's place plus its component's (an add per entry, not
  // the panel arithmetic and a running maximum: 5.7 → 4.7 ns an entry on the ×5 archive's
  // 156 × 1,716 basis).
  std::vector<std::size_t> at(static_cast<std::size_t>(std::max(dimension, 0)));
  for (int d = 0; d < dimension; ++d) at[d] = panels.offset(d, 0);
  std::int16_t* const entries = panels.entries();
  read_entries(bytes, size, components, dimension, rows_per_clip, shifts, basis_bits,
               [&](int j, int d, std::int16_t v) { entries[at[d] + panels.offset(0, j)] = v; });
  panels.found_largest();
  return panels;
}

}  // namespace mocapz::codec
