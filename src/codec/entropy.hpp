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

// Probabilities of one family of binary decisions (an integer's context).
struct IntegerContext {
  static constexpr int kPrefixBits = 24;
  std::uint16_t zero = 1024;                  // is the value 0?
  std::uint16_t sign = 1024;                  // is it negative?
  std::uint16_t prefix[kPrefixBits] = {};     // unary prefix: floor(log2 |v|)
  std::uint16_t suffix[kPrefixBits] = {};     // top suffix bit, by prefix length
  IntegerContext();
};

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

}  // namespace mocapz::codec
