#include <gtest/gtest.h>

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
