// Fuzz target for the AMC reader (see docs/RELIABILITY.md, "Fuzzing").
// The first input byte picks one of two fixed skeletons (cut down from CMU 01.asf: root,
// a bone without dofs, 3-, 1-, 2- and 3-dof bones; one in degrees, one with `angle rad`);
// the rest of the input is the AMC text. Properties, for any input bytes:
//  1. parse_amc either returns a motion or throws mocapz::InputError: no crash, hang, leak,
//     UB, or other exception type;
//  2. when it parses, the motion is well formed (values = frame_count x channel_count, all
//     finite) and write_amc -> parse_amc gives bit-identical values, the same frame count,
//     first frame number, line order and header lines (write_amc's default header when the
//     input had none);
//  3. the writer is deterministic and a fixed point (writing the re-read motion gives the
//     same bytes).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "fuzz_support.hpp"
#include "mocap/amc.hpp"
#include "mocap/asf.hpp"
#include "mocap/error.hpp"

using namespace mocapz_fuzz;

namespace {

// tests/fixtures/asf_amc/mini_lf.asf without its documentation: degrees.
constexpr const char* kSkeletonDeg = R"(# cut down from CMU 01.asf
:version 1.10
:name VICON
:units
  mass 1.0
  length 0.45
  angle deg
:root
   order TX TY TZ RX RY RZ
   axis XYZ
   position 0 0 0
   orientation 0 0 0
:bonedata
  begin
     id 1
     name lhipjoint
     direction 0.566809 -0.746272 0.349008
     length 2.40479
     axis 0 0 0  XYZ
  end
  begin
     id 2
     name lfemur
     direction 0.34202 -0.939693 0
     length 7.1578
     axis 0 0 20  XYZ
    dof rx ry rz
    limits (-160.0 20.0)
           (-70.0 70.0)
           (-60.0 70.0)
  end
  begin
     id 3
     name ltibia
     direction 0.34202 -0.939693 0
     length 7.49137
     axis 0 0 20   XYZ
    dof rx
    limits (-10.0 170.0)
  end
  begin
     id 4
     name lfoot
     direction 0.0665746 -0.182912 0.980873
     length 2.36784
     axis -90 7.62852e-016 20   XYZ
    dof rx rz
    limits (-45.0 90.0)
           (-70.0 20.0)
  end
  begin
     id 11
     name lowerback
     direction 0.013823 0.995423 -0.0945635
     length 2.04495
     axis 0 0 0   XYZ
    dof rx ry rz
    limits (-20.0 45.0)
           (-30.0 30.0)
           (-30.0 30.0)
  end
:hierarchy
  begin
    root lhipjoint lowerback
    lhipjoint lfemur
    lfemur ltibia
    ltibia lfoot
  end
)";

// The same skeleton with `angle rad` (tests/fixtures/asf_amc/mini_rad.asf), the root order
// changed to rotations first, and a translation dof on lowerback (so a bone mixes both).
constexpr const char* kSkeletonRad = R"(:version 1.10
:name VICON
:units
  mass 1.0
  length 0.45
  angle rad
:root
   order RX RY RZ TX TY TZ
   axis XYZ
   position 0 0 0
   orientation 0.0 0.0 0.0
:bonedata
  begin
     id 1
     name lhipjoint
     direction 0.566809 -0.746272 0.349008
     length 2.40479
     axis 0.0 0.0 0.0 XYZ
  end
  begin
     id 2
     name lfemur
     direction 0.34202 -0.939693 0
     length 7.1578
     axis 0.0 0.0 0.3490658503988659 XYZ
    dof rx ry rz
    limits (-2.792526803190927 0.3490658503988659)
           (-1.2217304763960306 1.2217304763960306)
           (-1.0471975511965976 1.2217304763960306)
  end
  begin
     id 3
     name ltibia
     direction 0.34202 -0.939693 0
     length 7.49137
     axis 0.0 0.0 0.3490658503988659 XYZ
    dof rx
    limits (-0.17453292519943295 2.9670597283903604)
  end
  begin
     id 4
     name lfoot
     direction 0.0665746 -0.182912 0.980873
     length 2.36784
     axis -1.5707963267948966 1.3314279105423782e-17 0.3490658503988659 XYZ
    dof rx rz
    limits (-0.7853981633974483 1.5707963267948966)
           (-1.2217304763960306 0.3490658503988659)
  end
  begin
     id 11
     name lowerback
     direction 0.013823 0.995423 -0.0945635
     length 2.04495
     axis 0.0 0.0 0.0 XYZ
    dof rx ty rz
  end
:hierarchy
  begin
    root lhipjoint lowerback
    lhipjoint lfemur
    lfemur ltibia
    ltibia lfoot
  end
)";

std::shared_ptr<const mocapz::Skeleton> load(const char* text) {
  try {
    return std::make_shared<const mocapz::Skeleton>(mocapz::parse_asf(text, "embedded.asf"));
  } catch (const mocapz::InputError& e) {
    fail(std::string("an embedded skeleton does not parse: ") + e.what());
  }
}

constexpr double kFps = 120.0;

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::shared_ptr<const mocapz::Skeleton> skeletons[] = {load(kSkeletonDeg),
                                                                      load(kSkeletonRad)};
  if (size == 0) return 0;
  const auto& skeleton = skeletons[data[0] % 2];
  const std::string_view text(reinterpret_cast<const char*>(data) + 1, size - 1);

  mocapz::Motion motion;
  try {
    motion = mocapz::parse_amc(text, "fuzz.amc", skeleton, kFps);
  } catch (const mocapz::InputError& e) {
    note("rejected", e.what());
    return 0;  // bad data, reported the documented way
  }
  FUZZ_CHECK(motion.skeleton == skeleton, "motion.skeleton is not the given skeleton");
  FUZZ_CHECK(motion.frame_count >= 1, "a parsed motion has no frame");
  FUZZ_CHECK(motion.values.size() == static_cast<std::size_t>(motion.frame_count) *
                                    static_cast<std::size_t>(skeleton->channel_count()),
        "values size is not frame_count x channel_count");
  for (std::size_t i = 0; i < motion.values.size(); ++i)
    FUZZ_CHECK(std::isfinite(motion.values[i]),
          "value " + std::to_string(i) + " is not finite after reading (" +
              std::to_string(motion.values[i]) + ")");

  const std::string written = mocapz::write_amc(motion);
  mocapz::Motion again;
  try {
    again = mocapz::parse_amc(written, "rewritten.amc", skeleton, kFps);
  } catch (const mocapz::InputError& e) {
    fail(std::string("write_amc output does not read back: ") + e.what());
  }
  if (motion.header_lines.empty()) {
    // A motion read without header lines is written with write_amc's default header.
    FUZZ_CHECK((again.header_lines == std::vector<std::string>{":FULLY-SPECIFIED", ":DEGREES"}),
          "write_amc's default header");
    again.header_lines.clear();
  }
  check_same(motion, again);
  FUZZ_CHECK(mocapz::write_amc(again) == written, "write_amc is not a fixed point");
  note("accepted", "round trip ok");
  return 0;
}
