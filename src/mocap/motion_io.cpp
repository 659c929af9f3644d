#include "mocap/motion_io.hpp"

#include <fnmatch.h>

#include <algorithm>
#include <filesystem>
#include <set>

#include "mocap/amc.hpp"
#include "mocap/asf.hpp"
#include "mocap/bvh.hpp"
#include "mocap/error.hpp"
#include "mocap/text_reader.hpp"

namespace fs = std::filesystem;

namespace mocapz {

std::string lower_extension(const std::string& path) { return ascii_lower(fs::path(path).extension().string()); }

namespace {

// The ASF for an AMC: <subject>.asf beside it, else the only .asf in its folder.
std::string find_asf_for(const fs::path& amc, std::string& why_not) {
  const fs::path dir = amc.parent_path();
  const std::string stem = amc.stem().string();
  const std::string subject = stem.substr(0, stem.find('_'));
  std::vector<fs::path> asfs;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(dir.empty() ? fs::path(".") : dir, ec)) {
    if (!entry.is_regular_file(ec) || lower_extension(entry.path()) != ".asf") continue;
    if (entry.path().stem().string() == subject) return entry.path().string();
    asfs.push_back(entry.path());
  }
  if (asfs.size() == 1) return asfs.front().string();
  why_not = "no skeleton for this AMC: expected " + (dir / (subject + ".asf")).string() +
            (asfs.empty() ? " (the folder has no .asf)"
                          : " (the folder has " + std::to_string(asfs.size()) + " other .asf files; pass --asf)");
  return {};
}

std::string strip_extension(const fs::path& p) { return (p.parent_path() / p.stem()).generic_string(); }

// A path as a name that stays inside any folder it is extracted to: normalised, without its
// root ("/") and leading ".." components ("../d1/x.amc" → "d1/x.amc").
fs::path inside_path(const fs::path& p) {
  fs::path out;
  for (const fs::path& part : p.lexically_normal().relative_path())
    if (!(out.empty() && part == "..")) out /= part;
  return out;
}

}  // namespace

const char* format_name(MotionFormat f) { return f == MotionFormat::Amc ? "amc" : "bvh"; }

Discovery discover_motions(const std::vector<std::string>& inputs, const std::string& asf_override) {
  Discovery result;
  std::set<std::string> seen_paths;
  auto add_file = [&](const fs::path& file, const fs::path& root) {
    const std::string ext = lower_extension(file);
    if (ext != ".amc" && ext != ".bvh") return;
    const std::string canonical = fs::weakly_canonical(file).string();
    if (!seen_paths.insert(canonical).second) return;  // the same file named twice
    MotionSource source;
    source.motion_path = file.string();
    const fs::path relative = root.empty() ? file.filename() : file.lexically_relative(root);
    source.name = strip_extension(relative);
    if (ext == ".bvh") {
      source.format = MotionFormat::Bvh;
    } else {
      source.format = MotionFormat::Amc;
      std::string why_not;
      source.skeleton_path = asf_override.empty() ? find_asf_for(file, why_not) : asf_override;
      if (source.skeleton_path.empty()) {
        result.problems.push_back({file.string(), why_not});
        return;
      }
    }
    result.sources.push_back(std::move(source));
  };

  for (const std::string& input : inputs) {
    std::error_code ec;
    const fs::path path(input);
    if (fs::is_directory(path, ec)) {
      std::vector<fs::path> files;
      for (auto it = fs::recursive_directory_iterator(path, fs::directory_options::skip_permission_denied, ec);
           !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
        if (it->is_regular_file(ec)) files.push_back(it->path());
      }
      if (ec) result.problems.push_back({input, "cannot list folder: " + ec.message()});
      std::sort(files.begin(), files.end());
      for (const fs::path& f : files) add_file(f, path);
    } else if (fs::is_regular_file(path, ec)) {
      const std::string ext = lower_extension(path);
      if (ext != ".amc" && ext != ".bvh")
        result.problems.push_back({input, "not a motion file: expected a .amc or .bvh file or a folder"});
      else
        add_file(path, {});
    } else {
      result.problems.push_back({input, "no such file or folder"});
    }
  }
  std::sort(result.sources.begin(), result.sources.end(),
            [](const MotionSource& a, const MotionSource& b) { return a.name < b.name; });
  // Names must be unique (they address motions in an archive): qualify clashes by folder.
  for (std::size_t i = 1; i < result.sources.size(); ++i) {
    if (result.sources[i].name == result.sources[i - 1].name) {
      for (std::size_t j : {i - 1, i}) {
        MotionSource& s = result.sources[j];
        s.name = strip_extension(inside_path(fs::path(s.motion_path)));
      }
    }
  }
  return result;
}

const SkeletonCache::Entry& SkeletonCache::entry(const std::string& asf_path) {
  // Parsed under the lock: a subject's motions wait for its one ASF (milliseconds) instead
  // of each parsing it.
  std::lock_guard lock(mutex_);
  auto [it, fresh] = slots_.try_emplace(asf_path);
  Slot& slot = it->second;
  if (fresh) {
    try {
      slot.entry.text = read_file(asf_path);
      slot.entry.skeleton = std::make_shared<const Skeleton>(parse_asf(slot.entry.text, asf_path));
    } catch (const InputError& e) {
      slot.error = e;
    }
  }
  if (slot.error) throw *slot.error;
  return slot.entry;
}

LoadSettings LoadSettings::for_input(const std::string& name, const std::string& path) const {
  LoadSettings s = *this;
  s.overrides.clear();
  for (const InputOverride& o : overrides) {
    if (fnmatch(o.match.c_str(), name.c_str(), 0) != 0 && fnmatch(o.match.c_str(), path.c_str(), 0) != 0) continue;
    if (o.amc_fps > 0) s.amc_fps = o.amc_fps;
    if (o.bvh_cm_per_unit > 0) s.bvh_cm_per_unit = o.bvh_cm_per_unit, s.bvh_auto_unit = false;
    if (o.bvh_auto_unit >= 0) s.bvh_auto_unit = o.bvh_auto_unit == 1;
  }
  return s;
}

Motion parse_motion(const std::string& text, const MotionSource& source, const LoadSettings& settings,
                    std::shared_ptr<const Skeleton> asf) {
  Motion motion;
  if (source.format == MotionFormat::Bvh) {
    BvhOptions options;
    options.cm_per_unit = settings.bvh_cm_per_unit;
    options.guess_unit = settings.bvh_auto_unit;
    motion = parse_bvh(text, source.motion_path, options);
  } else {
    motion = parse_amc(text, source.motion_path, std::move(asf), settings.amc_fps);
  }
  motion.significant_digits = significant_digits_of(text);
  return motion;
}

Motion load_motion(const MotionSource& source, const LoadSettings& all, SkeletonCache& cache) {
  const LoadSettings settings = all.for_input(source.name, source.motion_path);
  std::shared_ptr<const Skeleton> asf = source.format == MotionFormat::Amc ? cache.get(source.skeleton_path) : nullptr;
  return parse_motion(read_file(source.motion_path), source, settings, std::move(asf));
}

}  // namespace mocapz
