// Fuzz target for the ASF reader (see docs/RELIABILITY.md, "Fuzzing").
// Properties, for any input bytes:
//  1. parse_asf either returns a skeleton or throws mocapz::InputError: no crash, hang,
//     leak, UB, or other exception type (anything else escapes and libFuzzer reports it);
//  2. when it parses, write_asf -> parse_asf succeeds and gives the same skeleton, every
//     field compared (bone names, parents, dofs, ids, lengths, directions, axes and limits
//     bit for bit, header text);
//  3. the writer is deterministic and a fixed point: writing the re-read skeleton gives the
//     same bytes.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "fuzz_support.hpp"
#include "mocap/asf.hpp"
#include "mocap/error.hpp"

using namespace mocapz_fuzz;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  mocapz::Skeleton skeleton;
  try {
    skeleton = mocapz::parse_asf(text, "fuzz.asf");
  } catch (const mocapz::InputError& e) {
    note("rejected", e.what());
    return 0;  // bad data, reported the documented way
  }
  FUZZ_CHECK(!skeleton.bones.empty() && skeleton.bones[0].name == "root", "bones[0] is not root");
  for (std::size_t i = 1; i < skeleton.bones.size(); ++i)
    FUZZ_CHECK(skeleton.bones[i].parent >= 0 && skeleton.bones[i].parent < static_cast<int>(i),
          "bone " + std::to_string(i) + " does not come after its parent");

  const std::string written = mocapz::write_asf(skeleton);
  mocapz::Skeleton again;
  try {
    again = mocapz::parse_asf(written, "rewritten.asf");
  } catch (const mocapz::InputError& e) {
    fail(std::string("write_asf output does not read back: ") + e.what() + "\n--- written:\n" +
         written);
  }
  check_same(skeleton, again);
  FUZZ_CHECK(mocapz::write_asf(again) == written, "write_asf is not a fixed point");
  note("accepted", "round trip ok");
  return 0;
}
