#include "entropy.hpp"

#include <stdexcept>

#include "mocap/error.hpp"

namespace mocapz::codec {
using namespace range_coder;

IntegerContext::IntegerContext() {
  for (auto& p : prefix) p = kOne / 2;
  for (auto& s : suffix) s = kOne / 2;
}

void RangeEncoder::shift_low() {
  if (static_cast<std::uint32_t>(low_) < 0xFF000000u || (low_ >> 32) != 0) {
    const std::uint8_t carry = static_cast<std::uint8_t>(low_ >> 32);
    std::uint8_t byte = cache_;
    do {
      out_.push_back(static_cast<std::uint8_t>(byte + carry));
      byte = 0xFF;
    } while (--cache_size_ != 0);
    cache_ = static_cast<std::uint8_t>(low_ >> 24);
  }
  ++cache_size_;
  low_ = (low_ & 0x00FFFFFFu) << 8;
}

void RangeEncoder::encode_bit(std::uint16_t& probability, int bit) {
  const std::uint32_t bound = (range_ >> kProbabilityBits) * probability;
  if (bit == 0) {
    range_ = bound;
    probability = static_cast<std::uint16_t>(probability + ((kOne - probability) >> kAdaptShift));
  } else {
    low_ += bound;
    range_ -= bound;
    probability = static_cast<std::uint16_t>(probability - (probability >> kAdaptShift));
  }
  while (range_ < kTop) {
    range_ <<= 8;
    shift_low();
  }
}

void RangeEncoder::encode_direct(std::uint32_t value, int bits) {
  for (int i = bits - 1; i >= 0; --i) {
    range_ >>= 1;
    if ((value >> i) & 1u) low_ += range_;
    while (range_ < kTop) {
      range_ <<= 8;
      shift_low();
    }
  }
}

// Elias-gamma style: a zero flag, a sign, then m = |v| >= 1 as n = floor(log2 m) in unary
// (adaptive, one context per position), the top suffix bit (adaptive, by n) and the
// remaining n−1 bits direct.
void RangeEncoder::encode_integer(IntegerContext& c, std::int64_t value) {
  constexpr std::int64_t kLimit = std::int64_t(1) << (IntegerContext::kPrefixBits - 1);
  MOCAPZ_EXPECTS(value > -kLimit && value < kLimit, "an integer within the coder's range");
  const int n = integer_decisions(c, value, [this](std::uint16_t& p, int bit) { encode_bit(p, bit); });
  const std::uint64_t m = static_cast<std::uint64_t>(value < 0 ? -value : value);
  if (n > 1) encode_direct(static_cast<std::uint32_t>(m & ((std::uint64_t(1) << (n - 1)) - 1)), n - 1);
}

std::vector<std::uint8_t> RangeEncoder::finish() {
  for (int i = 0; i < 5; ++i) shift_low();
  std::vector<std::uint8_t> out = std::move(out_);
  *this = RangeEncoder();
  return out;
}

RangeDecoder::RangeDecoder(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {
  for (int i = 0; i < 5; ++i) code_ = (code_ << 8) | next_byte();
}

}  // namespace mocapz::codec
