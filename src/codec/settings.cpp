#include "codec/settings.hpp"

#include <charconv>
#include <cmath>
#include <type_traits>

namespace mocapz::codec {
namespace {
std::string number(double v) {
  char buffer[32];
  auto r = std::to_chars(buffer, buffer + sizeof buffer, v);
  return std::string(buffer, r.ptr);
}

template <typename T>
std::string check(const char* key, T value, T lo, T hi, bool lo_open = false) {
  const bool ok = std::isfinite(static_cast<double>(value)) && (lo_open ? value > lo : value >= lo) && value <= hi;
  if (ok) return {};
  return std::string(key) + " = " + number(static_cast<double>(value)) + ": expected a value in " +
         (lo_open ? "(" : "[") + number(static_cast<double>(lo)) + ", " + number(static_cast<double>(hi)) + "]";
}
}  // namespace

std::string CodecSettings::validate() const {
  for (const std::string& e : {
           check("clip_frames", clip_frames, 4, 64),
           check("marker_offset_cm", marker_offset_cm, 0.0, 100.0, true),
           check("tolerance_cm", tolerance_cm, 0.01, 100.0),
           check("clusters", clusters, 1, 65535),
           check("pca_rms_fraction", pca_rms_fraction, 0.0, 10.0, true),
           check("coefficient_step_fraction", coefficient_step_fraction, 0.0, 10.0, true),
           check("basis_bits", basis_bits, 6, 16),
           check("mean_step_cm", mean_step_cm, 0.0, 1.0, true),
           check("anchor_step_cm", anchor_step_cm, 0.0, 1.0, true),
           check("anchor_yaw_step_deg", anchor_yaw_step_deg, 0.0, 1.0, true),
           check("fixup_trigger_fraction", fixup_trigger_fraction, 0.0, 0.99, true),
           check("bezier", bezier, 0, 1),
           check("fixed_components", fixed_components, 0, 100000),
           check("fixups", fixups, 0, 1),
       })
    if (!e.empty()) return e;
  return {};
}

std::string CodecSettings::canonical_text() const {
  return "clip_frames=" + std::to_string(clip_frames) + "\nmarker_offset_cm=" + number(marker_offset_cm) +
         "\ntolerance_cm=" + number(tolerance_cm) + "\nclusters=" + std::to_string(clusters) +
         "\npca_rms_fraction=" + number(pca_rms_fraction) +
         "\ncoefficient_step_fraction=" + number(coefficient_step_fraction) +
         "\nbasis_bits=" + std::to_string(basis_bits) + "\nmean_step_cm=" + number(mean_step_cm) +
         "\nanchor_step_cm=" + number(anchor_step_cm) + "\nanchor_yaw_step_deg=" + number(anchor_yaw_step_deg) +
         "\nfixup_trigger_fraction=" + number(fixup_trigger_fraction) + "\nseed=" + std::to_string(seed) +
         "\nbezier=" + std::to_string(bezier) + "\nfixed_components=" + std::to_string(fixed_components) +
         "\nfixups=" + std::to_string(fixups) + "\n";
}

std::string CodecSettings::set(const std::string& key, const std::string& value) {
  auto parse = [&](auto& field) -> std::string {
    using T = std::decay_t<decltype(field)>;
    T parsed{};
    const char* end = value.data() + value.size();
    auto r = std::from_chars(value.data(), end, parsed);
    if (r.ec != std::errc() || r.ptr != end || value.empty())
      return key + " = '" + value + "': expected " + (std::is_integral_v<T> ? "an integer" : "a number");
    field = parsed;
    return {};
  };
  if (key == "clip_frames") return parse(clip_frames);
  if (key == "marker_offset_cm") return parse(marker_offset_cm);
  if (key == "tolerance_cm") return parse(tolerance_cm);
  if (key == "clusters") return parse(clusters);
  if (key == "pca_rms_fraction") return parse(pca_rms_fraction);
  if (key == "coefficient_step_fraction") return parse(coefficient_step_fraction);
  if (key == "basis_bits") return parse(basis_bits);
  if (key == "mean_step_cm") return parse(mean_step_cm);
  if (key == "anchor_step_cm") return parse(anchor_step_cm);
  if (key == "anchor_yaw_step_deg") return parse(anchor_yaw_step_deg);
  if (key == "fixup_trigger_fraction") return parse(fixup_trigger_fraction);
  if (key == "seed") return parse(seed);
  if (key == "bezier") return parse(bezier);
  if (key == "fixed_components") return parse(fixed_components);
  if (key == "fixups") return parse(fixups);
  return "unknown setting '" + key + "'";
}

std::uint64_t CodecSettings::hash() const {
  std::uint64_t h = 14695981039346656037ull;
  for (unsigned char c : canonical_text()) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}

}  // namespace mocapz::codec
