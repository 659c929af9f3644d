#include <gtest/gtest.h>

#include <random>

#include "codec/entropy.hpp"
#include "mocap/error.hpp"

using namespace mocapz::codec;
using mocapz::ContractViolation;

TEST(Entropy, IntegersRoundTripAcrossContexts) {
  std::mt19937_64 rng(3);
  std::vector<std::int64_t> values;
  for (int i = 0; i < 20000; ++i) {
    const int scale = static_cast<int>(rng() % 23);
    std::int64_t v = static_cast<std::int64_t>(rng() % (std::uint64_t(1) << scale));
    values.push_back(rng() & 1 ? -v : v);
  }
  values.push_back((std::int64_t(1) << 23) - 1);
  values.push_back(-((std::int64_t(1) << 23) - 1));
  IntegerContext a, b;
  RangeEncoder enc;
  for (std::size_t i = 0; i < values.size(); ++i) enc.encode_integer(i % 3 ? a : b, values[i]);
  enc.encode_direct(0xABCDE, 20);
  const std::vector<std::uint8_t> bytes = enc.finish();
  IntegerContext da, db;
  RangeDecoder dec(bytes.data(), bytes.size());
  for (std::size_t i = 0; i < values.size(); ++i) ASSERT_EQ(dec.decode_integer(i % 3 ? da : db), values[i]) << i;
  EXPECT_EQ(dec.decode_direct(20), 0xABCDEu);
  EXPECT_FALSE(dec.overrun());
  EXPECT_THROW(RangeEncoder().encode_integer(a, std::int64_t(1) << 23), ContractViolation);
}

TEST(Entropy, SkewedSmallValuesCostFewBits) {
  // Mostly zeros and ±1: an adaptive coder must get well under one byte each.
  std::mt19937_64 rng(5);
  IntegerContext c;
  RangeEncoder enc;
  const int n = 100000;
  for (int i = 0; i < n; ++i) {
    const auto r = rng() % 100;
    enc.encode_integer(c, r < 80 ? 0 : r < 90 ? 1 : r < 99 ? -1 : 5);
  }
  const std::size_t bytes = enc.finish().size();
  EXPECT_LT(bytes * 8.0 / n, 1.2);  // entropy of this source is ~1.0 bit
  EXPECT_GT(bytes * 8.0 / n, 0.9);
}

TEST(Entropy, TruncatedStreamIsDetectedNotOverread) {
  IntegerContext c;
  RangeEncoder enc;
  for (int i = 0; i < 1000; ++i) enc.encode_integer(c, i * 37 % 1001 - 500);
  std::vector<std::uint8_t> bytes = enc.finish();
  bytes.resize(bytes.size() / 2);
  IntegerContext d;
  RangeDecoder dec(bytes.data(), bytes.size());
  for (int i = 0; i < 1000; ++i) dec.decode_integer(d);
  EXPECT_TRUE(dec.overrun());
}

TEST(Entropy, MagnitudesTheEncoderNeverWritesAreCorrupt) {
  // The encoder refuses |v| >= 2^23; a stream whose unary prefix says 2^23 (23 ones, as a
  // corrupt or hand-made stream can) must not decode to a value the encoder cannot write.
  IntegerContext c;
  RangeEncoder enc;
  enc.encode_bit(c.zero, 1);
  enc.encode_bit(c.sign, 0);
  for (int i = 0; i < 23; ++i) enc.encode_bit(c.prefix[i], 1);
  enc.encode_bit(c.prefix[23], 0);
  enc.encode_bit(c.suffix[23], 0);
  enc.encode_direct(0, 22);
  const std::vector<std::uint8_t> bytes = enc.finish();
  IntegerContext d;
  RangeDecoder dec(bytes.data(), bytes.size());
  EXPECT_EQ(dec.decode_integer(d), 0);
  EXPECT_TRUE(dec.overrun());
}
