// The malformed ASF/AMC corpus (tests/fixtures/asf_amc/bad/): every file must throw
// mocapz::InputError (nothing else, no crash) at the expected line, with a message that
// says what was expected. Plus truncation and byte-mutation sweeps over small valid files.
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <ostream>
#include <set>
#include <string>
#include <vector>

#include "mocap/amc.hpp"
#include "mocap/asf.hpp"
#include "mocap/error.hpp"
#include "mocap/text_reader.hpp"
#include "test_support.hpp"

namespace fs = std::filesystem;

namespace {

std::string asf_amc_dir() { return mocapz::test::fixtures_dir() + "/asf_amc"; }

struct BadCase {
  const char* file;     // under bad/; .asf is read alone, .amc against micro.asf
  int line;             // expected InputError::line()
  const char* message;  // distinctive substring of the message
};

// clang-format off
const BadCase kCases[] = {
    // ASF
    {"asf_missing_bonedata.asf",       12, "expected a :bonedata section, found end of file"},
    {"asf_missing_hierarchy.asf",      40, "expected a :hierarchy section, found end of file"},
    {"asf_missing_root.asf",           41, "expected a :root section"},
    {"asf_bone_without_name.asf",      39, "expected a 'name' in the bone begun at line 32"},
    {"asf_duplicate_bone.asf",         34, "duplicate bone name 'lfemur' (first defined at line 23)"},
    {"asf_bone_named_root.asf",        23, "'root' is reserved"},
    {"asf_unknown_hierarchy_bone.asf", 45, "unknown bone 'ltibiax' in :hierarchy"},
    {"asf_two_parents.asf",            45, "bone 'ltibia' has two parents: 'root' (line 43) and 'lfemur'"},
    {"asf_cycle.asf",                  45, "hierarchy cycle: lfemur -> ltibia -> lfemur"},
    {"asf_root_as_child.asf",          45, "bone 'root' cannot be a child"},
    {"asf_no_children.asf",            45, "expected at least one child of 'lfemur'"},
    {"asf_unattached.asf",             45, "bone 'ltibia' (defined at line 34) is never attached"},
    {"asf_direction_count.asf",        24, "expected 3 values for direction of bone lfemur, found 2"},
    {"asf_axis_count.asf",             26, "expected 3 axis angles and an axis order"},
    {"asf_bad_axis_order.asf",         26, "expected an axis order (a permutation of XYZ) for bone lfemur, found 'XXY'"},
    {"asf_non_numeric.asf",            36, "expected length of bone ltibia (a finite number), found '7.4x9137'"},
    {"asf_nan_direction.asf",          35, "found 'nan'"},
    {"asf_inf_length.asf",             36, "(a finite number), found 'inf'"},
    {"asf_zero_direction.asf",         23, "bone lfemur has a zero direction but a nonzero length"},
    {"asf_limits_count.asf",           28, "expected 3 limits (one per dof of bone lfemur), found 2"},
    {"asf_too_many_limits.asf",        40, "expected 1 limit (one per dof of bone ltibia), found more"},
    {"asf_limits_before_dof.asf",      27, "expected 'dof' before 'limits' in bone lfemur"},
    {"asf_limits_unclosed.asf",        28, "the rest of the limits pair of bone lfemur"},
    {"asf_limits_nan.asf",             29, "expected a limit value of bone lfemur (a number, inf or -inf), found 'nan'"},
    {"asf_unknown_dof.asf",            27, "expected a dof name (tx ty tz rx ry rz l) for bone lfemur, found 'rw'"},
    {"asf_dof_twice.asf",              27, "dof 'rx' listed twice for bone lfemur"},
    {"asf_root_length_dof.asf",         9, "the root's order lists 'l' (a bone's length change): the root has no length"},
    {"asf_unknown_angle_unit.asf",      7, "expected an angle unit (deg or rad), found 'grad'"},
    {"asf_unknown_unit.asf",            5, "expected a unit (mass, length or angle) in :units, found 'time'"},
    {"asf_bad_length_unit.asf",         6, "expected a positive length unit, found '0'"},
    {"asf_bad_id.asf",                 33, "expected a bone id (an integer), found 'three'"},
    {"asf_missing_end.asf",            31, "expected 'end' of bone lfemur (begun at line 21), found 'begin'"},
    {"asf_truncated.asf",              36, "expected 'end' of bone ltibia (begun at line 32), found end of file"},
    {"asf_crlf_truncated.asf",         30, "expected 'end' of bone lfemur (begun at line 21), found end of file"},
    {"asf_hierarchy_no_end.asf",       45, "expected 'end' of :hierarchy (begun at line 41), found end of file"},
    {"asf_duplicate_section.asf",       8, "section :units appears twice"},
    {"asf_unknown_section.asf",        41, "found ':skin'"},
    {"asf_empty.asf",                   1, "found end of file"},
    {"asf_garbage.asf",                 1, "expected a section keyword"},
    // AMC (against micro.asf: root, lhipjoint (no dofs), lfemur rx ry rz, ltibia rx)
    {"amc_too_few_values.amc",         10, "expected 3 values for lfemur, found 2"},
    {"amc_too_many_values.amc",        11, "expected 1 value for ltibia, found 2"},
    {"amc_crlf_too_few.amc",           11, "expected 1 value for ltibia, found 0"},
    {"amc_truncated_mid_line.amc",     15, "expected 1 value for ltibia, found 0"},
    {"amc_unknown_bone.amc",           10, "unknown bone 'lfemurx'"},
    {"amc_bone_without_dofs.amc",      11, "bone 'lhipjoint' has no dofs in the ASF"},
    {"amc_bone_twice.amc",             11, "bone 'lfemur' listed twice in frame 2 (first at line 10)"},
    {"amc_missing_bone.amc",            7, "frame 1 is missing bone 'ltibia'"},
    {"amc_frame_out_of_sequence.amc",  12, "expected frame number 3, found '4'"},
    {"amc_frame_not_integer.amc",       8, "expected frame number 2 or a bone line, found '2.5'"},
    {"amc_frame_trailing_token.amc",    8, "expected only the frame number on its line, found 'x'"},
    {"amc_non_numeric.amc",             6, "expected a finite number (value 2 of lfemur), found '1.2O472'"},
    {"amc_nan.amc",                     9, "expected a finite number (value 3 of root), found 'nan'"},
    {"amc_inf.amc",                    15, "expected a finite number (value 1 of ltibia), found '-inf'"},
    {"amc_truncated.amc",              13, "remaining bones of the last frame 3 (lfemur, ltibia), found end of file"},
    {"amc_no_frames.amc",               3, "expected at least one frame"},
    {"amc_empty.amc",                   1, "expected at least one frame"},
    {"amc_values_before_frame.amc",     4, "a frame number before the first bone line, found 'root'"},
    {"amc_header_junk.amc",             4, "or the first frame number, found 'hello'"},
    {"amc_unknown_keyword.amc",         2, "found ':FRAMERATE'"},
    {"amc_degrees_and_radians.amc",     4, "both :DEGREES and :RADIANS"},
};
// clang-format on

void PrintTo(const BadCase& c, std::ostream* os) { *os << c.file; }

class MalformedAsfAmc : public testing::TestWithParam<BadCase> {};

std::shared_ptr<const mocapz::Skeleton> micro_skeleton() {
  static auto sk =
      std::make_shared<const mocapz::Skeleton>(mocapz::read_asf(asf_amc_dir() + "/micro.asf"));
  return sk;
}

void parse_file(const std::string& path) {
  if (path.ends_with(".asf"))
    (void)mocapz::read_asf(path);
  else
    (void)mocapz::read_amc(path, micro_skeleton(), 120.0);
}

}  // namespace

TEST_P(MalformedAsfAmc, ThrowsInputErrorAtLineWithMessage) {
  const BadCase& c = GetParam();
  const std::string path = asf_amc_dir() + "/bad/" + c.file;
  ASSERT_TRUE(fs::is_regular_file(path)) << path;
  try {
    parse_file(path);
    FAIL() << path << ": no error thrown";
  } catch (const mocapz::InputError& e) {
    EXPECT_EQ(e.path(), path);
    EXPECT_EQ(e.line(), c.line) << e.what();
    EXPECT_GE(e.column(), 1) << e.what();
    EXPECT_NE(e.detail().find(c.message), std::string::npos)
        << "message: " << e.what() << "\nwanted:  " << c.message;
    const std::string prefix = path + ":" + std::to_string(c.line) + ":";
    EXPECT_EQ(std::string(e.what()).rfind(prefix, 0), 0u) << e.what();
  } catch (const std::exception& e) {
    FAIL() << path << ": threw something other than InputError: " << e.what();
  }
}

INSTANTIATE_TEST_SUITE_P(Corpus, MalformedAsfAmc, testing::ValuesIn(kCases),
                         [](const testing::TestParamInfo<BadCase>& info) {
                           std::string name = info.param.file;
                           for (char& ch : name)
                             if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
                           return name;
                         });

TEST(MalformedAsfAmcCorpus, EveryBadFileHasAnExpectation) {
  std::set<std::string> listed;
  for (const BadCase& c : kCases) EXPECT_TRUE(listed.insert(c.file).second) << c.file;
  std::set<std::string> on_disk;
  for (const auto& e : fs::directory_iterator(asf_amc_dir() + "/bad"))
    on_disk.insert(e.path().filename().string());
  EXPECT_EQ(on_disk, listed);
  EXPECT_GE(on_disk.size(), 20u);
  for (const std::string& f : on_disk)
    EXPECT_LT(fs::file_size(asf_amc_dir() + "/bad/" + f), 4096u) << f << " is not tiny";
}

// The base files of the corpus are valid (so each bad file fails for its one defect).
TEST(MalformedAsfAmcCorpus, BaseFilesAreValid) {
  auto sk = micro_skeleton();
  EXPECT_EQ(sk->bones.size(), 4u);
  const mocapz::Motion m = mocapz::read_amc(asf_amc_dir() + "/micro.amc", sk, 120.0);
  EXPECT_EQ(m.frame_count, 3);
}

namespace {
// Parses text, accepting success or InputError; anything else fails the test.
template <typename Parse>
void expect_clean_outcome(const std::string& what, Parse parse) {
  try {
    parse();
  } catch (const mocapz::InputError& e) {
    EXPECT_GE(e.line(), 1) << what << ": " << e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << what << ": not an InputError: " << e.what();
  }
}
}  // namespace

TEST(MalformedAsfAmcSweep, EveryTruncationIsHandled) {
  const std::string asf = mocapz::read_file(asf_amc_dir() + "/micro.asf");
  const std::string amc = mocapz::read_file(asf_amc_dir() + "/micro.amc");
  auto sk = micro_skeleton();
  int asf_errors = 0, amc_errors = 0;
  // Every prefix short of the final "end" (only its newline may go).
  const std::size_t asf_cuts = asf.size() - 1;
  for (std::size_t n = 0; n < asf_cuts; ++n) {
    try {
      (void)mocapz::parse_asf(std::string_view(asf).substr(0, n), "cut.asf");
    } catch (const mocapz::InputError&) {
      ++asf_errors;
    }
  }
  for (std::size_t n = 0; n < amc.size(); ++n) {
    expect_clean_outcome("amc prefix " + std::to_string(n), [&] {
      try {
        (void)mocapz::parse_amc(std::string_view(amc).substr(0, n), "cut.amc", sk, 120.0);
      } catch (const mocapz::InputError&) {
        ++amc_errors;
        throw;
      }
    });
  }
  // A cut ASF always misses its hierarchy end; a cut AMC parses only when it ends at a
  // frame boundary (or inside the last value, which is then a shorter valid number).
  EXPECT_EQ(asf_errors, static_cast<int>(asf_cuts));
  EXPECT_GT(amc_errors, static_cast<int>(amc.size()) * 3 / 4);
}

TEST(MalformedAsfAmcSweep, ByteMutationsNeverCrash) {
  const std::string asf = mocapz::read_file(asf_amc_dir() + "/micro.asf");
  const std::string amc = mocapz::read_file(asf_amc_dir() + "/micro.amc");
  auto sk = micro_skeleton();
  const char replacements[] = {'\0', '\n', '\r', ' ', '(', ')', ':', '#', '-', 'e', '9', 'x',
                               '.', '\t', '\x7f', '\xff'};
  std::uint64_t state = 12345;
  auto next = [&] {
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<std::size_t>(state >> 33);
  };
  for (int i = 0; i < 3000; ++i) {
    std::string a = asf;
    std::string b = amc;
    a[next() % a.size()] = replacements[next() % sizeof replacements];
    b[next() % b.size()] = replacements[next() % sizeof replacements];
    expect_clean_outcome("asf mutation " + std::to_string(i),
                         [&] { (void)mocapz::parse_asf(a, "mutated.asf"); });
    expect_clean_outcome("amc mutation " + std::to_string(i),
                         [&] { (void)mocapz::parse_amc(b, "mutated.amc", sk, 120.0); });
  }
}
