#include <gtest/gtest.h>
#include <string>
#include <tuple>
#include <vector>

#include "mocap/error.hpp"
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
