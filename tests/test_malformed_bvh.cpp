// Malformed BVH: a corpus of small bad files (tests/fixtures/bvh/bad/, each a one-defect
// variant of tiny.bvh unless named otherwise), each with the exact place and a distinctive
// part of the message; plus truncation and mutation sweeps that must never crash and never
// throw anything but InputError.
#include <gtest/gtest.h>

#include <filesystem>
#include <random>
#include <set>
#include <stdexcept>
#include <typeinfo>

#include "mocap/bvh.hpp"
#include "mocap/error.hpp"
#include "mocap/text_reader.hpp"
#include "test_support.hpp"

namespace mocapz {
namespace {

std::string bad_dir() { return test::fixtures_dir() + "/bvh/bad"; }

struct BadCase {
  const char* file;  // in bad/, without ".bvh"
  int line;
  int column;
  const char* message;  // a distinctive substring of InputError::detail()
};

const BadCase kCases[] = {
    {"empty", 1, 1, "expected HIERARCHY, found end of file"},
    {"whitespace_only", 3, 1, "expected HIERARCHY, found end of file"},
    {"binary_garbage", 1, 1, "expected HIERARCHY, found '?PNG'"},
    {"no_hierarchy", 1, 1, "expected HIERARCHY, found 'ROOT'"},
    {"no_root", 2, 1, "expected ROOT, found 'MOTION'"},
    {"root_is_joint", 2, 1, "expected ROOT, found 'JOINT'"},
    {"root_without_name", 2, 5, "expected a joint name after ROOT, found end of line"},
    {"two_roots", 21, 1, "more than one ROOT"},
    {"no_motion", 20, 2, "expected MOTION, found end of file"},
    {"motion_junk_after_root", 21, 1, "expected MOTION, found 'JOINT'"},
    {"missing_brace_open", 7, 5, "expected '{' opening JOINT 'abdomen', found 'OFFSET'"},
    {"missing_brace_close", 20, 1, "closing 'hip' opened at line 2, found 'MOTION' (unbalanced braces)"},
    {"extra_brace_close", 21, 1, "found '}' (unbalanced braces"},
    {"offset_missing", 8, 5, "expected OFFSET of 'abdomen', found 'CHANNELS'"},
    {"offset_two_numbers", 8, 21, "OFFSET x y z (3 numbers), found only 2 numbers"},
    {"offset_four_numbers", 8, 31, "found '7' (a 4th number)"},
    {"offset_not_number", 12, 24, "expected OFFSET z (a finite number"},
    {"channels_missing", 9, 5, "expected CHANNELS of 'abdomen', found 'JOINT'"},
    {"channels_bad_count", 5, 12, "a channel count from 0 to 6 after CHANNELS, found 'six'"},
    {"channels_fewer_names", 9, 35, "CHANNELS 3 to list 3 channel names, found only 2"},
    {"channels_more_names", 9, 36, "CHANNELS 2 to list 2 channel names, found more: 'Yrotation'"},
    {"channels_duplicate", 13, 38, "channel 'Zrotation' listed twice"},
    {"unknown_channel", 13, 28, "found unknown channel 'Wrotation'"},
    {"end_site_with_channels", 17, 9, "an End Site has no channels"},
    {"end_site_with_child", 17, 9, "an End Site has no children"},
    {"end_without_site", 14, 11, "expected 'Site' after 'End', found 'Point'"},
    {"duplicate_joint", 10, 11, "duplicate joint name 'abdomen' (first at line 6)"},
    {"no_channels_at_all", 23, 1, "the hierarchy declares no channels"},
    {"frames_missing", 22, 1, "expected 'Frames:' (the frame count), found 'Frame'"},
    {"frames_no_colon", 22, 1, "expected 'Frames:' (with the colon), found 'Frames'"},
    {"frames_no_value", 22, 8, "expected Frames (a non-negative integer), found end of line"},
    {"frames_negative", 22, 9, "expected Frames (a non-negative integer), found '-4'"},
    {"frames_not_integer", 22, 9, "expected Frames (a non-negative integer), found '3.5'"},
    {"frame_time_missing", 23, 1, "expected 'Frame Time:' (seconds per frame), found '57.4159'"},
    {"frame_time_zero", 23, 13, "positive finite number of seconds), found '0'"},
    {"frame_time_negative", 23, 13, "positive finite number of seconds), found '-0.00833333'"},
    {"frame_time_nan", 23, 13, "positive finite number of seconds), found 'nan'"},
    {"frame_time_inf", 23, 13, "positive finite number of seconds), found 'inf'"},
    {"frame_time_trailing", 23, 24, "expected end of line after Frame Time, found 's'"},
    {"value_count_short", 25, 94, "expected 12 values, found 11"},
    {"value_count_short_crlf", 25, 94, "expected 12 values, found 11"},
    {"value_count_long", 25, 104, "expected 12 values, found 13"},
    {"blank_line_in_motion", 26, 1, "expected 12 values, found 0"},
    {"value_nan", 26, 25, "a finite number for value 4 of 12 (hip Zrotation), found 'nan'"},
    {"value_inf", 26, 25, "a finite number for value 4 of 12 (hip Zrotation), found '-inf'"},
    {"value_not_number", 27, 9, "value 2 of 12 (hip Yposition), found '84.75.52'"},
    {"frames_truncated", 26, 1, "truncated: expected 4 frames (Frames: at line 22), found 2"},
    {"frames_truncated_blank", 26, 1, "truncated: expected 4 frames (Frames: at line 22), found 2"},
    {"frames_extra_line", 29, 1, "more motion lines than Frames: expected 4 frames"},
};

TEST(BvhMalformed, CorpusGivesExactPlaceAndMessage) {
  std::set<std::string> covered;
  for (const BadCase& c : kCases) {
    const std::string path = bad_dir() + "/" + c.file + ".bvh";
    SCOPED_TRACE(path);
    ASSERT_TRUE(std::filesystem::exists(path));
    covered.insert(c.file);
    try {
      read_bvh(path);
      ADD_FAILURE() << "no error for " << c.file;
    } catch (const InputError& e) {
      EXPECT_EQ(e.path(), path);
      EXPECT_EQ(e.line(), c.line) << e.what();
      EXPECT_EQ(e.column(), c.column) << e.what();
      EXPECT_NE(e.detail().find(c.message), std::string::npos)
          << "message: " << e.detail() << "\nwanted: " << c.message;
      const std::string where =
          path + ":" + std::to_string(c.line) + ":" + std::to_string(c.column) + ": ";
      EXPECT_EQ(std::string(e.what()).rfind(where, 0), 0u) << e.what();
    } catch (const std::exception& e) {
      ADD_FAILURE() << "wrong exception type for " << c.file << ": " << e.what();
    }
  }
  // Every file of the corpus has a row (a new bad file without expectations fails here).
  for (const auto& entry : std::filesystem::directory_iterator(bad_dir()))
    if (entry.path().extension() == ".bvh") {
      EXPECT_TRUE(covered.count(entry.path().stem().string())) << entry.path() << " has no row";
    }
  EXPECT_GE(covered.size(), 15u);
}

// Parses and, on success, checks the result writes and reads back; anything but InputError
// (or a crash) fails the test.
void expect_clean_outcome(const std::string& text, const std::string& what) {
  try {
    Motion m = parse_bvh(text, "fuzz.bvh");
    std::string written = write_bvh(m);
    Motion back = parse_bvh(written, "fuzz.bvh");
    EXPECT_EQ(back.values, m.values) << what;
    EXPECT_EQ(back.skeleton->bones.size(), m.skeleton->bones.size()) << what;
  } catch (const InputError& e) {
    EXPECT_GE(e.line(), 1) << what << ": " << e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << what << ": unexpected " << typeid(e).name() << ": " << e.what();
  }
}

TEST(BvhMalformed, EveryTruncationIsCleanAndMostFail) {
  for (const char* name : {"tiny.bvh", "tiny_crlf.bvh", "unusual.bvh"}) {
    const std::string full = read_file(test::fixtures_dir() + "/bvh/" + name);
    const std::size_t last_line_start = full.find_last_of('\n', full.find_last_not_of(" \t\r\n"));
    int failures = 0;
    for (std::size_t n = 0; n < full.size(); ++n) {
      std::string cut = full.substr(0, n);
      try {
        parse_bvh(cut, "cut.bvh");
      } catch (const InputError&) {
        ++failures;
        continue;
      } catch (const std::exception& e) {
        ADD_FAILURE() << name << " cut at " << n << ": " << e.what();
        continue;
      }
      // A prefix may only parse when just the last number was shortened or the final line
      // end is missing, i.e. the cut is inside the last motion line.
      EXPECT_GT(n, last_line_start) << name << " cut at " << n;
    }
    EXPECT_GT(failures, static_cast<int>(full.size()) * 3 / 4) << name;
  }
}

TEST(BvhMalformed, RandomMutationsNeverCrash) {
  const std::string base = read_file(test::fixtures_dir() + "/bvh/unusual.bvh");
  const std::string tiny = read_file(test::fixtures_dir() + "/bvh/tiny.bvh");
  std::mt19937 rng(20240611);
  const char alphabet[] = "0123456789.-+eE {}\t\r\n\x00\xff:ABCDEFGHIJKLMNOPQRSTUVWXYZnaif";
  for (int iter = 0; iter < 4000; ++iter) {
    std::string text = (iter % 2) ? base : tiny;
    const int edits = 1 + static_cast<int>(rng() % 4);
    for (int k = 0; k < edits && !text.empty(); ++k) {
      std::size_t at = rng() % text.size();
      char c = alphabet[rng() % (sizeof alphabet - 1)];
      switch (rng() % 4) {
        case 0: text[at] = c; break;
        case 1: text.erase(at, 1 + rng() % 8); break;
        case 2: text.insert(at, 1, c); break;
        default: {  // duplicate a chunk (repeats lines, braces, keywords)
          std::size_t len = std::min<std::size_t>(1 + rng() % 64, text.size() - at);
          text.insert(at, text.substr(at, len));
        }
      }
    }
    expect_clean_outcome(text, "mutation " + std::to_string(iter));
    if (HasFailure()) break;
  }
}

TEST(BvhMalformed, HugeFrameCountDoesNotAllocateItsClaim) {
  std::string text = read_file(test::fixtures_dir() + "/bvh/tiny.bvh");
  std::string claim = "Frames:\t2000000000";
  text.replace(text.find("Frames:\t4"), 9, claim);
  try {
    parse_bvh(text, "huge.bvh");
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    EXPECT_NE(e.detail().find("truncated: expected 2000000000 frames"), std::string::npos)
        << e.what();
  }
  text.replace(text.find(claim), claim.size(), "Frames:\t99999999999999999999");
  EXPECT_THROW(parse_bvh(text, "huge.bvh"), InputError);
}

std::string nested_bvh(int depth) {
  std::string text = "HIERARCHY\nROOT r\n{\nOFFSET 0 0 0\nCHANNELS 1 Xrotation\n";
  for (int i = 0; i < depth; ++i)
    text += "JOINT j" + std::to_string(i) + "\n{\nOFFSET 0 0 1\nCHANNELS 0\n";
  for (int i = 0; i <= depth; ++i) text += "}\n";
  text += "MOTION\nFrames: 1\nFrame Time: 0.01\n5\n";
  return text;
}

TEST(BvhMalformed, DeepNestingIsNoStackOverflow) {
  // 100k nested joints: the parser keeps its own stack, so this cannot overflow the C++ one.
  std::string text = nested_bvh(100000);
  Motion m = parse_bvh(text, "deep.bvh");
  EXPECT_EQ(m.skeleton->bones.size(), 100001u);
  // Unclosed at the end: an error, not a crash.
  text.erase(text.find("}\nMOTION"), 2);
  EXPECT_THROW(parse_bvh(text, "deep.bvh"), InputError);
  // The writer is iterative too (kept small: indentation grows with depth).
  Motion m2 = parse_bvh(nested_bvh(1000), "deep.bvh");
  EXPECT_EQ(parse_bvh(write_bvh(m2), "deep.bvh").skeleton->bones.size(), 1001u);
}

}  // namespace
}  // namespace mocapz
