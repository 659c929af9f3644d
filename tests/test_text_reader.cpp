#include <gtest/gtest.h>

#include <charconv>
#include <cmath>
#include <cstring>
#include <random>
#include <string>
#include <tuple>
#include <vector>

#include "mocap/error.hpp"
#include "mocap/simd_target.hpp"
#include "mocap/text_reader.hpp"

using namespace mocapz;

TEST(TextReader, SplitsLfAndCrlfLinesAndTracksColumns) {
  TextReader r("t.txt", "a b\r\n  c 1.5\nlast");
  ASSERT_TRUE(r.next_line());
  EXPECT_EQ(r.line(), "a b");
  std::string_view tok;
  ASSERT_TRUE(r.next_token(tok));
  EXPECT_EQ(tok, "a");
  ASSERT_TRUE(r.next_line());
  EXPECT_EQ(r.line_number(), 2);
  ASSERT_TRUE(r.next_token(tok));
  EXPECT_EQ(r.token_column(), 3);
  EXPECT_DOUBLE_EQ(r.read_double("a value"), 1.5);
  EXPECT_TRUE(r.at_line_end());
  ASSERT_TRUE(r.next_line());
  EXPECT_EQ(r.line(), "last");
  EXPECT_FALSE(r.next_line());
}

TEST(TextReader, NumbersAreStrictAndFinite) {
  double v = 0;
  EXPECT_TRUE(parse_double("-1e-3", v));
  EXPECT_TRUE(parse_double("+2", v));
  EXPECT_DOUBLE_EQ(v, 2);
  EXPECT_FALSE(parse_double("1.5x", v));
  EXPECT_FALSE(parse_double("", v));
  for (const char* bad : {"nan", "inf", "1.5x", "--1"}) {
    TextReader r("t.txt", bad);
    r.next_line();
    try {
      r.read_double("an angle");
      FAIL() << bad;
    } catch (const InputError& e) {
      EXPECT_EQ(e.line(), 1);
      EXPECT_NE(std::string(e.what()).find("expected an angle (a finite number), found '"), std::string::npos)
          << e.what();
    }
  }
}

TEST(TextReader, MissingTokenNamesEndOfLine) {
  TextReader r("f.amc", "root 1 2");
  r.next_line();
  r.require_token("name");
  r.read_double("x");
  r.read_double("y");
  try {
    r.read_double("z");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "f.amc:1:9: expected z, found end of line");
  }
}

TEST(TextReader, SignificantDigitsOfAFile) {
  EXPECT_EQ(significant_digits_of("1\nroot 9.37216 17.8693 -17.3198\nrclavicle 6.33626e-015 1.59028e-014\n"), 6);
  EXPECT_EQ(significant_digits_of("0.000123 -0.5 12.25"), 4);   // leading zeros do not count
  EXPECT_EQ(significant_digits_of("1 2 3"), 1);
  EXPECT_EQ(significant_digits_of("0.1000000000000000055511151231257827"), 0);  // not a double's: exact
  // Only the last 64 KB (the frames, not a header of long offsets) is read.
  EXPECT_EQ(significant_digits_of("OFFSET 1.23456789012\n" + std::string(70000, ' ') + "1.5 2.25"), 3);
}

TEST(TextReader, NumbersWithSignificantDigits) {
  for (const auto& [value, digits, text] : std::vector<std::tuple<double, int, std::string>>{
           {9.372161234, 6, "9.37216"}, {6.33626e-15, 6, "6.33626e-15"}, {-180.0, 6, "-180"}, {0.1, 0, "0.1"},
           {1.0 / 3.0, 0, "0.3333333333333333"}, {123456.7, 3, "1.23e+05"}}) {
    std::string out;
    append_number(out, value, digits);
    EXPECT_EQ(out, text) << value << " " << digits;
  }
}

// The writers' fast path for significant digits writes what std::to_chars(general) writes:
// random values over every exponent the fast path takes and past it, and the hard cases
// (ties and near-ties of short decimals, powers of ten, 9.99…9 rounding up, integers).
TEST(TextReader, NumbersWithSignificantDigitsAreToCharsText) {
  std::mt19937_64 random(11);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::uniform_int_distribution<int> exponent(-26, 20), digit_count(1, 17), short_digits(1, 7);
  auto expect_same = [](double v, int digits) {
    char buf[64];
    const std::string text(buf, std::to_chars(buf, buf + sizeof buf, v, std::chars_format::general, digits).ptr);
    std::string out;
    append_number(out, v, digits);
    ASSERT_EQ(out, text) << v << " at " << digits << " digits";
  };
  for (int i = 0; i < 300000; ++i) {
    ASSERT_NO_FATAL_FAILURE(expect_same(unit(random) * std::pow(10.0, exponent(random)), digit_count(random)));
    // A short decimal (a tie or a near-tie at one digit fewer) and its neighbours.
    const int digits = short_digits(random);
    const double decimal = std::round(unit(random) * std::pow(10.0, digits + 1)) * std::pow(10.0, exponent(random) / 4);
    for (double v : {decimal, std::nextafter(decimal, 0.0), std::nextafter(decimal, HUGE_VAL)})
      ASSERT_NO_FATAL_FAILURE(expect_same(v, digits));
  }
  for (int digits = 1; digits <= 17; ++digits)
    for (double v : {1.0, 10.0, 1e-4, 9.9999996, 0.00099999996, 999999.5, 123456.0, 1e15, 0.5, -2.5, 1e-5, 5e-324, 1e300,
                     0.0, -0.0})
      ASSERT_NO_FATAL_FAILURE(expect_same(v, digits));
}

TEST(TextReader, NumbersFitTheRoomTheWritersGiveThem) {
  // number_chars(digits) is what the AMC and BVH writers leave a number: the longest texts
  // (negative, "-0.000…", the largest exponents, subnormals, infinities) fit, for every count.
  std::mt19937_64 random(5);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::uniform_int_distribution<int> exponent(-330, 308);
  for (int digits = 0; digits <= 17; ++digits) {
    int longest = 0;
    auto measure = [&](double v) {
      char buf[kNumberChars + 16];
      longest = std::max(longest, static_cast<int>(write_number(buf, v, digits) - buf));
    };
    for (double v : {-1.2345678901234567e-308, -4.9406564584124654e-324, -1.7976931348623157e308, -0.00012345678901234567,
                     -0.0, -HUGE_VAL, std::nan(""), -1e-5, -123456789012345678.0})
      measure(v);
    for (int i = 0; i < 20000; ++i) measure(unit(random) * std::pow(10.0, exponent(random)));
    EXPECT_LE(longest, number_chars(digits)) << digits << " digits";
    if (digits > 0) {
      EXPECT_GE(longest, number_chars(digits) - 2) << digits << " digits: the bound is near";
    }
  }
}


// write_numbers (eight at a time on AVX2) writes what write_number writes, each followed by
// its separator, and reports each number's end: on every SIMD target, for every digit count,
// over rows of every length around the vector width — random values over the exponents the
// fixed forms take and past them, random bit patterns (subnormals, infinities, NaN), short
// decimals and their neighbours (ties), and the edges (±0, 10^k and beside it, 9.99…9).
TEST(TextReader, RowsOfNumbersAreWriteNumberText) {
  std::mt19937_64 random(17);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::uniform_int_distribution<int> exponent(-9, 10), short_digits(1, 8), length(0, 40);
  std::uniform_int_distribution<std::uint64_t> bits;
  std::vector<double> edges = {0.0, -0.0, HUGE_VAL, -HUGE_VAL, std::nan(""), 5e-324, -2.2250738585072014e-308,
                               1.7976931348623157e308, 9.9999996, -0.00099999996, 999999.5, 0.5, -2.5, 99999999.5};
  for (int k = -7; k <= 9; ++k)
    for (double v : {std::pow(10.0, k), -std::pow(10.0, k)})
      for (double w : {v, std::nextafter(v, 0.0), std::nextafter(v, HUGE_VAL), std::nextafter(v, -HUGE_VAL)})
        edges.push_back(w);
  auto row_of = [&](int n) {
    std::vector<double> row(static_cast<std::size_t>(n));
    for (double& v : row) {
      switch (random() % 4) {
        case 0: v = unit(random) * std::pow(10.0, exponent(random)); break;
        case 1: {
          const std::uint64_t b = bits(random);
          std::memcpy(&v, &b, sizeof v);
          break;
        }
        case 2: {  // a short decimal, a tie or a near-tie at `digits`
          const double decimal = std::round(unit(random) * std::pow(10.0, short_digits(random))) * std::pow(10.0, exponent(random) / 3);
          const int which = static_cast<int>(random() % 3);
          v = which == 0 ? decimal : std::nextafter(decimal, which == 1 ? 0.0 : HUGE_VAL);
          break;
        }
        default: v = edges[random() % edges.size()];
      }
    }
    return row;
  };
  for (SimdTarget target : available_simd_targets()) {
    const ForcedSimdTarget forced(target);
    for (int digits = 0; digits <= 17; ++digits)
      for (int round = 0; round < 400; ++round) {
        const std::vector<double> row = row_of(round < 40 ? round : length(random));
        std::string expected;
        std::vector<std::uint32_t> expected_ends;
        for (double v : row) {
          append_number(expected, v, digits);
          expected_ends.push_back(static_cast<std::uint32_t>(expected.size()));
          expected += ',';
        }
        std::vector<char> out(row.size() * (number_chars(digits) + 1) + kNumberChars);
        std::vector<std::uint32_t> ends(row.size());
        const char* end = write_numbers(out.data(), row.data(), row.size(), digits, ',', ends.data());
        ASSERT_EQ(std::string(static_cast<const char*>(out.data()), end), expected) << simd_target_name(target) << ", " << digits << " digits";
        ASSERT_EQ(ends, expected_ends) << simd_target_name(target) << ", " << digits << " digits";
        ASSERT_EQ(write_numbers(out.data(), row.data(), row.size(), digits, ','), end);  // the same without ends
      }
  }
}
