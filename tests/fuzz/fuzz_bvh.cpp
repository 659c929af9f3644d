// Fuzz target for the BVH reader (see docs/RELIABILITY.md, "Fuzzing").
// Properties, for any input bytes:
//  1. parse_bvh either returns a motion or throws mocapz::InputError: no crash, hang, leak,
//     UB, or other exception type (ContractViolation is for bad options only, and the
//     options here are the defaults);
//  2. when it parses, the model is well formed (bones[0] is the only root, parents come
//     first, End Sites have no dofs, values = frame_count x channel_count, all finite);
//  3. write_bvh accepts it (no exception for a model the reader produced), and
//     write_bvh -> parse_bvh gives the same bone structure (names, parents, channels,
//     offsets, End Sites), the same fps and Frame Time text and bit-identical values;
//  4. the writer is deterministic and a fixed point (writing the re-read motion gives the
//     same bytes).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "fuzz_support.hpp"
#include "mocap/bvh.hpp"
#include "mocap/error.hpp"

using namespace mocapz_fuzz;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  mocapz::Motion motion;
  try {
    motion = mocapz::parse_bvh(text, "fuzz.bvh");
  } catch (const mocapz::InputError& e) {
    note("rejected", e.what());
    return 0;  // bad data, reported the documented way
  }
  FUZZ_CHECK(motion.skeleton != nullptr, "no skeleton");
  const mocapz::Skeleton& sk = *motion.skeleton;
  FUZZ_CHECK(!sk.bones.empty() && sk.bones[0].parent == -1 && !sk.bones[0].end_site, "bad root");
  for (std::size_t i = 1; i < sk.bones.size(); ++i) {
    FUZZ_CHECK(sk.bones[i].parent >= 0 && sk.bones[i].parent < static_cast<int>(i),
          "bone " + std::to_string(i) + " does not come after its parent");
    FUZZ_CHECK(!sk.bones[static_cast<std::size_t>(sk.bones[i].parent)].end_site,
          "an End Site has a child");
    FUZZ_CHECK(!sk.bones[i].end_site || sk.bones[i].dofs.empty(), "an End Site has channels");
  }
  FUZZ_CHECK(motion.frame_count >= 0 &&
            motion.values.size() == static_cast<std::size_t>(motion.frame_count) *
                                        static_cast<std::size_t>(motion.channel_count()),
        "values size is not frame_count x channel_count");
  for (std::size_t i = 0; i < motion.values.size(); ++i)
    FUZZ_CHECK(std::isfinite(motion.values[i]), "value " + std::to_string(i) + " is not finite");
  FUZZ_CHECK(std::isfinite(motion.fps) && motion.fps > 0, "fps is not positive and finite");

  const std::string written = mocapz::write_bvh(motion);  // must not throw
  mocapz::Motion again;
  try {
    again = mocapz::parse_bvh(written, "fuzz.bvh");
  } catch (const mocapz::InputError& e) {
    fail(std::string("write_bvh output does not read back: ") + e.what());
  }
  check_same(motion, again);
  FUZZ_CHECK(mocapz::write_bvh(again) == written, "write_bvh is not a fixed point");
  note("accepted", "round trip ok");
  return 0;
}
