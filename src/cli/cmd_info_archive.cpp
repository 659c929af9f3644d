// `mocapz info db.mcz.h5 [--json]`: what an archive holds.
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>

#include "archive/archive.hpp"
#include "commands.hpp"
#include "exit_codes.hpp"

namespace mocapz::cli {

namespace {

// Per codebook (skeleton topology): its clusters' component counts and, when the encoder chose
// them by bytes, what it estimated (the manifest's record; docs/CODEC.md).
void print_codebooks(const nlohmann::json& codebooks) {
  if (!codebooks.is_array()) return;
  std::printf("codebooks:\n");
  for (std::size_t t = 0; t < codebooks.size(); ++t) {
    const nlohmann::json& c = codebooks[t];
    std::printf("  %zu: %s cluster(s), components %s", t, c.value("clusters", nlohmann::json()).dump().c_str(),
                c.value("components", nlohmann::json::array()).dump().c_str());
    if (const auto k = c.find("component_choice"); k != c.end() && k->is_object())
      std::printf("; chosen by bytes: kept %s (estimated %s B fitted, %s B without components; sample of %s motions, %s of %s frames)",
                  k->value("kept", std::string("?")).c_str(), k->value("estimated_bytes_fitted", nlohmann::json()).dump().c_str(),
                  k->value("estimated_bytes_none", nlohmann::json()).dump().c_str(),
                  k->value("sample_motions", nlohmann::json()).dump().c_str(),
                  k->value("sample_frames", nlohmann::json()).dump().c_str(), k->value("frames", nlohmann::json()).dump().c_str());
    if (const auto m = c.find("component_choice"); m != c.end() && m->is_object() && m->contains("models") &&
                                                    (*m)["models"].is_array() && (*m)["models"].size() > 2) {
      std::printf("; models tried:");  // only when K was chosen too
      const char* separator = " ";
      for (const nlohmann::json& e : (*m)["models"])
        if (e.is_object()) {
          std::printf("%sK=%s %s %s B", separator, e.value("clusters", nlohmann::json()).dump().c_str(),
                      e.value("components", std::string("?")).c_str(), e.value("estimated_bytes", nlohmann::json()).dump().c_str());
          separator = ", ";
        }
    }
    std::printf("\n");
  }
}

}  // namespace

int run_archive_info(const std::string& path, bool json, std::uint64_t max_memory) {
  // An ArchiveError leaves through main (exit 6).
  archive::ArchiveReader reader(path, max_memory);
  const archive::PartSizes sizes = reader.part_sizes();
  nlohmann::json manifest = reader.manifest();
  double seconds = 0, worst = 0;
  long long frames = 0;
  for (int i = 0; i < reader.motion_count(); ++i) {
    frames += reader.frames(i);
    seconds += reader.frames(i) / reader.fps(i);
    worst = std::max(worst, reader.stored_max_error(i));
  }
  if (json) {
    nlohmann::json out = {{"archive", path},
                          {"motions", reader.motion_count()},
                          {"frames", frames},
                          {"seconds", seconds},
                          {"sizes", {{"file", sizes.file}, {"codebooks", sizes.codebooks}, {"motion_streams", sizes.motion_streams},
                                     {"index", sizes.index}, {"skeletons", sizes.skeletons}, {"manifest", sizes.manifest}}},
                          {"settings", manifest.value("settings", nlohmann::json::object())},
                          {"codebooks", manifest.value("codebooks", nlohmann::json::array())},
                          {"totals", manifest.value("totals", nlohmann::json::object())},
                          {"motion_list", manifest.value("motions", nlohmann::json::array())}};
    std::cout << out.dump(2) << "\n";
    return exit_code::kOk;
  }
  std::printf("%s: mocapz archive, format_version %lld\n", path.c_str(), static_cast<long long>(reader.format_version()));
  std::printf("motions %d, frames %lld, %.1f s of motion; max joint error %.3f cm (tolerance %.3g cm)\n",
              reader.motion_count(), frames, seconds, worst, reader.settings().tolerance_cm);
  std::printf("bytes: file %llu = codebooks %llu + motion streams %llu + index %llu + skeletons %llu + manifest %llu + HDF5 structure\n",
              static_cast<unsigned long long>(sizes.file), static_cast<unsigned long long>(sizes.codebooks),
              static_cast<unsigned long long>(sizes.motion_streams), static_cast<unsigned long long>(sizes.index),
              static_cast<unsigned long long>(sizes.skeletons), static_cast<unsigned long long>(sizes.manifest));
  std::printf("settings:\n%s", reader.settings().canonical_text().c_str());
  print_codebooks(manifest.value("codebooks", nlohmann::json::array()));
  std::printf("%-28s %-6s %7s %6s %10s\n", "motion", "format", "frames", "fps", "max cm");
  for (int i = 0; i < reader.motion_count(); ++i)
    std::printf("%-28s %-6s %7d %6.1f %10.4f\n", reader.names()[i].c_str(), format_name(reader.format(i)), reader.frames(i),
                reader.fps(i), reader.stored_max_error(i));
  return exit_code::kOk;
}

}  // namespace mocapz::cli
