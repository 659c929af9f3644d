#include "rans.hpp"

#include <algorithm>

#include "mocap/error.hpp"

namespace mocapz::codec {
namespace {
constexpr std::uint32_t kLow = 1u << 16;
constexpr int kChunkBits = SymbolCdf::kTotalBits;  // equiprobable bits go kChunkBits at a time
}  // namespace

void SymbolCdf::reset(int symbols) {
  MOCAPZ_EXPECTS(symbols >= 2 && symbols <= kMaxSymbols, "2 to 16 symbols");
  size = symbols;
  above = static_cast<std::int16_t>(kTotal - symbols * kMinFrequency);
  const int spread = kTotal - symbols * kMinFrequency;
  for (int i = 0; i <= kMaxSymbols; ++i)
    edge[i] = i < symbols ? static_cast<std::uint16_t>(i * kMinFrequency + spread * i / symbols) : padding(i);
}

bool SymbolCdf::valid_priors(int symbols, const std::uint16_t* priors) {
  for (int i = 0; i + 1 < symbols; ++i)
    if (priors[i] > kPriorSteps || (i > 0 && priors[i] < priors[i - 1])) return false;
  return true;
}

void SymbolCdf::reset(int symbols, const std::uint16_t* priors) {
  MOCAPZ_EXPECTS(symbols >= 2 && symbols <= kMaxSymbols && valid_priors(symbols, priors),
                 "2 to 16 symbols, priors non-decreasing, each at most kPriorSteps");
  reset_valid(symbols, priors);
}

void SymbolCdf::reset_valid(int symbols, const std::uint16_t* priors) {
  size = symbols;
  above = static_cast<std::int16_t>(kTotal - symbols * kMinFrequency);
  edge[0] = 0;
  // The largest bound is (size − 1)·4 + 128·255 ≤ 32700: every symbol keeps ≥ 4 of 2^15.
  for (int i = 1; i < symbols; ++i) edge[i] = static_cast<std::uint16_t>(i * kMinFrequency + kPriorUnit * priors[i - 1]);
  for (int i = symbols; i <= kMaxSymbols; ++i) edge[i] = padding(i);
}

void SymbolCdf::adapt_portable(int symbol) {
  const int above = kTotal - size * kMinFrequency;
  for (int i = 1; i < size; ++i) {
    const int target = i * kMinFrequency + (i > symbol ? above : 0);
    edge[i] = static_cast<std::uint16_t>(edge[i] + ((target - edge[i]) >> kAdaptShift));
  }
}

void RansWriter::bits(std::uint32_t value, int count) {
  MOCAPZ_EXPECTS(count >= 0 && count <= 32, "at most 32 bits");
  for (int left = count; left > 0;) {
    const int n = std::min(left, kChunkBits);
    left -= n;
    const std::uint32_t chunk = (value >> left) & ((1u << n) - 1);
    record(chunk << (kChunkBits - n), 1u << (kChunkBits - n));
  }
}

std::vector<std::uint8_t> RansWriter::finish() {
  std::uint32_t state[2] = {kLow, kLow};
  std::vector<std::uint16_t> words;  // in the order written: the reader takes them reversed
  for (std::size_t i = pending_.size(); i-- > 0;) {
    std::uint32_t& x = state[i & 1];
    const std::uint32_t start = pending_[i] & 0xFFFF, frequency = pending_[i] >> 16;
    // Keep x below the largest state that coding this symbol may grow to 2^32.
    if (x >= frequency << (32 - SymbolCdf::kTotalBits)) {
      words.push_back(static_cast<std::uint16_t>(x));
      x >>= 16;
    }
    x = ((x / frequency) << SymbolCdf::kTotalBits) + x % frequency + start;
  }
  std::vector<std::uint8_t> out;
  out.reserve(8 + 2 * words.size());
  for (const std::uint32_t x : state)
    for (int b = 0; b < 4; ++b) out.push_back(static_cast<std::uint8_t>(x >> (8 * b)));
  for (std::size_t i = words.size(); i-- > 0;) {
    out.push_back(static_cast<std::uint8_t>(words[i]));
    out.push_back(static_cast<std::uint8_t>(words[i] >> 8));
  }
  pending_.clear();
  return out;
}

}  // namespace mocapz::codec
