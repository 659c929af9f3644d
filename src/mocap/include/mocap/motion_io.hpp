// Finding motions in folders and loading them, whatever their format. A database job and
// `mocapz info` both start here, so every file found is either a MotionSource or a
// DiscoveryProblem: nothing is dropped silently.
#pragma once
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "mocap/error.hpp"
#include "mocap/skeleton.hpp"

namespace mocapz {

enum class MotionFormat : std::uint8_t { Amc = 0, Bvh = 1 };
const char* format_name(MotionFormat f);

struct MotionSource {
  std::string name;           // unique: path relative to the input root, no extension
  std::string motion_path;    // the .amc or .bvh file
  std::string skeleton_path;  // the .asf for AMC, empty for BVH
  MotionFormat format = MotionFormat::Amc;
};

struct DiscoveryProblem {
  std::string path;
  std::string message;
};

struct Discovery {
  std::vector<MotionSource> sources;  // sorted by name: the same order on every machine
  std::vector<DiscoveryProblem> problems;
};

// Folders are searched recursively for .amc and .bvh (case-insensitive extensions).
// A path's extension in ASCII lower case (".amc", ".bvh", ".asf"): how formats are told apart.
std::string lower_extension(const std::string& path);

// An AMC `<dir>/<subject>_<trial>.amc` uses `<dir>/<subject>.asf`, else the only ASF in
// `<dir>`; `asf_override` (if not empty) is used for every AMC instead. A file given
// explicitly must be .amc or .bvh.
Discovery discover_motions(const std::vector<std::string>& inputs, const std::string& asf_override = {});

// What a file does not say about itself. Defaults for every input, then `overrides` in
// order (the last that matches an input wins), so one job can read a folder of mixed sources.
struct InputOverride {
  std::string match;             // shell pattern (fnmatch, '*' crosses '/') on the name or the path
  double amc_fps = 0;            // > 0: this rate
  double bvh_cm_per_unit = 0;    // > 0: this unit
  int bvh_auto_unit = -1;        // 1: guess (guess_bvh_unit), 0: do not, -1: as before
};
struct LoadSettings {
  double amc_fps = 120.0;        // AMC stores no frame rate; CMU captures at 120 Hz
  double bvh_cm_per_unit = 1.0;  // BVH states no unit; the shared CMU BVH files are in cm
  bool bvh_auto_unit = false;    // guess each BVH's unit from its size instead
  std::vector<InputOverride> overrides;
  // The settings for one input: these with every matching override applied.
  LoadSettings for_input(const std::string& name, const std::string& path) const;
};

// Reads and parses each ASF once and hands out the shared skeleton with the file's text
// (thread-safe). A file that cannot be read or parsed throws the same InputError each time.
class SkeletonCache {
 public:
  struct Entry {
    std::shared_ptr<const Skeleton> skeleton;
    std::string text;  // the file as read
  };
  const Entry& entry(const std::string& asf_path);
  std::shared_ptr<const Skeleton> get(const std::string& asf_path) { return entry(asf_path).skeleton; }

 private:
  struct Slot {
    Entry entry;
    std::optional<InputError> error;
  };
  std::mutex mutex_;
  std::map<std::string, Slot> slots_;
};

// One motion from its file's text, the format dispatch of every loader: a BVH with the unit
// of `settings` (already for this input: LoadSettings::for_input), an AMC on `asf` at the
// frame rate of `settings`. Throws InputError on bad data.
Motion parse_motion(const std::string& text, const MotionSource& source, const LoadSettings& settings,
                    std::shared_ptr<const Skeleton> asf);

// Loads one motion (reads its file, its ASF through `cache`); throws InputError on bad data.
Motion load_motion(const MotionSource& source, const LoadSettings& settings, SkeletonCache& cache);

}  // namespace mocapz
