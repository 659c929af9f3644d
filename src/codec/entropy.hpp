// Entropy coding of the quantised streams: an adaptive binary range coder (the LZMA
// design: 11-bit probabilities, shift-5 adaptation, carry propagation through a cache
// byte) with signed integers binarised as adaptive Exp-Golomb codes. Sizes reported by the
// codec are the bytes this produces, never estimates.
//
// The decoder is safe for untrusted input: reading past the end yields zeros and sets
// `overrun()`, so a truncated stream decodes to garbage that the caller rejects, never to
// an out-of-bounds read.
#pragma once
#include <cstdint>
#include <vector>

namespace mocapz::codec {

namespace range_coder {
inline constexpr int kProbabilityBits = 11;
inline constexpr std::uint32_t kOne = 1u << kProbabilityBits;
inline constexpr int kAdaptShift = 5;
inline constexpr std::uint32_t kTop = 1u << 24;
}  // namespace range_coder

// Probabilities of one family of binary decisions (an integer's context).
struct IntegerContext {
  static constexpr int kPrefixBits = 24;
  std::uint16_t zero = 1024;                  // is the value 0?
  std::uint16_t sign = 1024;                  // is it negative?
  std::uint16_t prefix[kPrefixBits] = {};     // unary prefix: floor(log2 |v|)
  std::uint16_t suffix[kPrefixBits] = {};     // top suffix bit, by prefix length
  IntegerContext();
};

// The adaptive decisions that code `value` in `c`, in order: bit(probability, b) for each
// (zero flag, sign, unary prefix, top suffix bit); the n−1 direct bits that follow are not
// modelled. encode_integer is these decisions plus the direct bits; the fix-up priors count them.
template <typename Bit>
int integer_decisions(IntegerContext& c, std::int64_t value, Bit&& bit) {
  bit(c.zero, value == 0 ? 0 : 1);
  if (value == 0) return 0;
  bit(c.sign, value < 0 ? 1 : 0);
  const std::uint64_t m = static_cast<std::uint64_t>(value < 0 ? -value : value);
  int n = 0;
  while ((m >> (n + 1)) != 0) ++n;
  for (int i = 0; i < n; ++i) bit(c.prefix[i], 1);
  bit(c.prefix[n], 0);
  if (n > 0) bit(c.suffix[n], static_cast<int>((m >> (n - 1)) & 1u));
  return n;  // the direct bits: n − 1 when n > 1
}

class RangeEncoder {
 public:
  void encode_bit(std::uint16_t& probability, int bit);
  void encode_direct(std::uint32_t value, int bits);  // equiprobable bits, MSB first
  void encode_integer(IntegerContext& context, std::int64_t value);
  std::vector<std::uint8_t> finish();  // flushes; the encoder is then empty

 private:
  void shift_low();
  std::uint64_t low_ = 0;
  std::uint32_t range_ = 0xFFFFFFFFu;
  std::uint8_t cache_ = 0;
  std::uint64_t cache_size_ = 1;
  std::vector<std::uint8_t> out_;
};

class RangeDecoder {
 public:
  RangeDecoder(const std::uint8_t* data, std::size_t size);
  int decode_bit(std::uint16_t& probability);
  std::uint32_t decode_direct(int bits);
  std::int64_t decode_integer(IntegerContext& context);
  bool overrun() const { return overrun_; }

 private:
  std::uint8_t next_byte();
  const std::uint8_t* data_;
  std::size_t size_, pos_ = 0;
  std::uint32_t range_ = 0xFFFFFFFFu, code_ = 0;
  bool overrun_ = false;
};

// The decoder's steps are inline: reading a motion's fix-ups is most of a decode's stream
// work (docs/PIPELINE.md).
inline std::uint8_t RangeDecoder::next_byte() {
  if (pos_ >= size_) {
    overrun_ = true;
    return 0;
  }
  return data_[pos_++];
}

inline int RangeDecoder::decode_bit(std::uint16_t& probability) {
  using namespace range_coder;
  const std::uint32_t bound = (range_ >> kProbabilityBits) * probability;
  int bit;
  if (code_ < bound) {
    range_ = bound;
    probability = static_cast<std::uint16_t>(probability + ((kOne - probability) >> kAdaptShift));
    bit = 0;
  } else {
    code_ -= bound;
    range_ -= bound;
    probability = static_cast<std::uint16_t>(probability - (probability >> kAdaptShift));
    bit = 1;
  }
  while (range_ < kTop) {
    range_ <<= 8;
    code_ = (code_ << 8) | next_byte();
  }
  return bit;
}

inline std::uint32_t RangeDecoder::decode_direct(int bits) {
  std::uint32_t value = 0;
  for (int i = 0; i < bits; ++i) {
    range_ >>= 1;
    std::uint32_t bit = 0;
    if (code_ >= range_) {
      code_ -= range_;
      bit = 1;
    }
    value = (value << 1) | bit;
    while (range_ < range_coder::kTop) {
      range_ <<= 8;
      code_ = (code_ << 8) | next_byte();
    }
  }
  return value;
}

inline std::int64_t RangeDecoder::decode_integer(IntegerContext& c) {
  if (decode_bit(c.zero) == 0) return 0;
  const bool negative = decode_bit(c.sign) == 1;
  // The encoder writes |v| < 2^(kPrefixBits - 1), so a prefix of kPrefixBits - 1 ones
  // (|v| >= 2^23) is never written: corrupt, like reading past the end.
  int n = 0;
  while (decode_bit(c.prefix[n]) == 1) {
    if (++n >= IntegerContext::kPrefixBits - 1) {
      overrun_ = true;
      return 0;
    }
  }
  std::uint64_t magnitude = 1;
  if (n > 0) {
    magnitude = (magnitude << 1) | static_cast<std::uint64_t>(decode_bit(c.suffix[n]));
    if (n > 1) magnitude = (magnitude << (n - 1)) | decode_direct(n - 1);
  }
  const std::int64_t v = static_cast<std::int64_t>(magnitude);
  return negative ? -v : v;
}

}  // namespace mocapz::codec
