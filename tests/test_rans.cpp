// Stream 6's coder (src/codec/rans.hpp): adaptive distributions and two interleaved rANS
// states. What it writes must read back exactly; its SSE2 adaptation must give the bounds of
// the plain loop (archives are the same bytes on every machine); and a truncated segment must
// be seen as corrupt, an altered one never read out of bounds.
#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include "codec/rans.hpp"

using namespace mocapz::codec;

namespace {

struct Lcg {
  std::uint64_t state;
  std::uint32_t next() { return static_cast<std::uint32_t>((state = state * 6364136223846793005ull + 1442695040888963407ull) >> 33); }
};

// A skewed symbol of `size`: mostly the low ones, as fix-up classes are.
int skewed(Lcg& r, int size) {
  int s = 0;
  while (s + 1 < size && r.next() % 3 != 0) ++s;
  return s;
}

void expect_valid(const SymbolCdf& c) {
  ASSERT_EQ(c.edge[0], 0);
  ASSERT_EQ(c.edge[c.size], SymbolCdf::kTotal);
  for (int i = 0; i < c.size; ++i) ASSERT_GE(c.edge[i + 1] - c.edge[i], SymbolCdf::kMinFrequency) << i;
  for (int i = c.size + 1; i <= SymbolCdf::kMaxSymbols; ++i) ASSERT_EQ(c.edge[i], c.padding(i));
}

struct Coded {
  std::vector<int> size, symbol, bits;
  std::vector<std::uint32_t> value;
};

Coded random_symbols(std::uint64_t seed, int count) {
  Lcg r{seed};
  Coded c;
  for (int i = 0; i < count; ++i) {
    c.size.push_back(2 + static_cast<int>(r.next() % 15));
    c.symbol.push_back(skewed(r, c.size.back()));
    c.bits.push_back(r.next() % 4 == 0 ? static_cast<int>(r.next() % 33) : 0);
    c.value.push_back(c.bits.back() == 0 ? 0 : c.bits.back() == 32 ? r.next() * 2 + 1 : r.next() & ((1u << c.bits.back()) - 1));
  }
  return c;
}

// Distributions by size (one per size: each adapts across the run).
std::vector<SymbolCdf> fresh() {
  std::vector<SymbolCdf> cdf(SymbolCdf::kMaxSymbols + 1);
  for (int n = 2; n <= SymbolCdf::kMaxSymbols; ++n) cdf[n].reset(n);
  return cdf;
}

std::vector<std::uint8_t> write(const Coded& c) {
  std::vector<SymbolCdf> cdf = fresh();
  RansWriter w;
  for (std::size_t i = 0; i < c.symbol.size(); ++i) {
    w.symbol(cdf[c.size[i]], c.symbol[i]);
    w.bits(c.value[i], c.bits[i]);
  }
  return w.finish();
}

}  // namespace

TEST(Rans, SymbolsAndBitsReadBackExactly) {
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    const Coded c = random_symbols(seed, 50000);
    const std::vector<std::uint8_t> bytes = write(c);
    std::vector<SymbolCdf> cdf = fresh();
    RansReader r(bytes.data(), bytes.size());
    for (std::size_t i = 0; i < c.symbol.size(); ++i) {
      ASSERT_EQ(r.symbol(cdf[c.size[i]]), c.symbol[i]) << i;
      ASSERT_EQ(r.bits(c.bits[i]), c.value[i]) << i;
    }
    EXPECT_TRUE(r.finished());
    for (int n = 2; n <= SymbolCdf::kMaxSymbols; ++n) expect_valid(cdf[n]);
  }
  RansWriter empty;
  const std::vector<std::uint8_t> nothing = empty.finish();
  EXPECT_EQ(nothing.size(), 8u);  // the two states
  EXPECT_TRUE(RansReader(nothing.data(), nothing.size()).finished());
}

TEST(Rans, AdaptationIsThePlainLoopsAndKeepsEverySymbolCodable) {
  Lcg r{99};
  for (int n = 2; n <= SymbolCdf::kMaxSymbols; ++n) {
    SymbolCdf vector_form, plain;
    vector_form.reset(n);
    plain.reset(n);
    for (int step = 0; step < 5000; ++step) {
      // Long runs of one symbol drive the bounds to their limits.
      const int s = step % 1000 < 500 ? static_cast<int>(r.next() % n) : (step / 1000) % n;
      vector_form.adapt(s);
      plain.adapt_portable(s);
      for (int i = 0; i <= SymbolCdf::kMaxSymbols; ++i) ASSERT_EQ(vector_form.edge[i], plain.edge[i]) << n << " " << step;
      expect_valid(vector_form);
    }
  }
}

TEST(Rans, PriorsPlaceTheBoundsAndBadOnesAreRefused) {
  const std::uint16_t priors[3] = {100, 100, SymbolCdf::kPriorSteps};
  ASSERT_TRUE(SymbolCdf::valid_priors(4, priors));
  SymbolCdf c;
  c.reset(4, priors);
  EXPECT_EQ(c.edge[1], 4 + SymbolCdf::kPriorUnit * 100);
  EXPECT_EQ(c.edge[2], 8 + SymbolCdf::kPriorUnit * 100);  // an unseen symbol keeps its minimum
  EXPECT_EQ(c.edge[3], 12 + SymbolCdf::kPriorUnit * SymbolCdf::kPriorSteps);
  expect_valid(c);
  const std::uint16_t falling[2] = {200, 100}, too_big[2] = {0, SymbolCdf::kPriorSteps + 1};
  EXPECT_FALSE(SymbolCdf::valid_priors(3, falling));
  EXPECT_FALSE(SymbolCdf::valid_priors(3, too_big));
}

TEST(Rans, TruncatedSegmentsAreNotFinishedAndAlteredOnesStayInBounds) {
  const Coded c = random_symbols(7, 2000);
  const std::vector<std::uint8_t> bytes = write(c);
  auto read_all = [&c](const std::vector<std::uint8_t>& b) {
    std::vector<SymbolCdf> cdf = fresh();
    RansReader r(b.data(), b.size());
    for (std::size_t i = 0; i < c.symbol.size(); ++i) {
      r.symbol(cdf[c.size[i]]);
      r.bits(c.bits[i]);
    }
    return r;
  };
  EXPECT_TRUE(read_all(bytes).finished());
  for (std::size_t cut : {bytes.size() - 2, bytes.size() / 2, std::size_t(9), std::size_t(3), std::size_t(0)}) {
    const RansReader r = read_all(std::vector<std::uint8_t>(bytes.begin(), bytes.begin() + static_cast<std::ptrdiff_t>(cut)));
    EXPECT_FALSE(r.finished()) << cut;
    EXPECT_TRUE(r.overrun()) << cut;
  }
  // An altered word is decoded as other symbols (rANS gives no check of its own: the
  // archive's checksums do that), within bounds; the walk over it must simply end.
  for (std::size_t at = 0; at < bytes.size(); at += 7) {
    std::vector<std::uint8_t> altered = bytes;
    altered[at] ^= 0x24;
    read_all(altered);
  }
}
