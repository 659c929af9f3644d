#include "codec/settings.hpp"

#include <charconv>
#include <cmath>
#include <type_traits>

namespace mocapz::codec {
namespace {

using S = CodecSettings;

// The table. Adding a setting: a member with its default in CodecSettings, a row here.
constexpr SettingSpec kSpecs[] = {
    {"clip_frames", &S::clip_frames, true, 4, 64, false, true,
     "frames per clip, counting the boundary frame shared with the next clip"},
    {"marker_offset_cm", &S::marker_offset_cm, true, 0, 100, true, true,
     "distance of each bone's axis markers from its pivot, cm"},
    {"tolerance_cm", &S::tolerance_cm, true, 0.01, 100, false, false,
     "max joint-position error guaranteed for every joint of every frame, cm"},
    {"clusters", &S::clusters, true, 1, 65535, false, false, "K of the global K-means, per skeleton topology"},
    {"pca_rms_fraction", &S::pca_rms_fraction, true, 0, 10, true, false,
     "components per cluster: fewest with RMS error <= this x tolerance"},
    {"coefficient_step_fraction", &S::coefficient_step_fraction, true, 0, 10, true, false,
     "quantisation step of PCA coefficients, x tolerance"},
    {"basis_bits", &S::basis_bits, true, 6, 16, false, false, "bits per PCA basis entry"},
    {"basis_rms_fraction", &S::basis_rms_fraction, true, 0, 1, false, false,
     "RMS a clip vector's coordinate may gain from rounding the basis, x tolerance; each component keeps the bits its variance needs (0: all basis_bits)"},
    {"mean_step_cm", &S::mean_step_cm, true, 0, 1, true, false, "quantisation step of cluster means, cm"},
    {"anchor_step_cm", &S::anchor_step_cm, true, 0, 1, true, true,
     "quantisation of each clip's root ground position, cm"},
    {"anchor_yaw_step_deg", &S::anchor_yaw_step_deg, true, 0, 1, true, true,
     "quantisation of each clip's heading, degrees"},
    {"fixup_trigger_fraction", &S::fixup_trigger_fraction, true, 0, 0.99, true, false,
     "a joint off by more than this x tolerance gets an exact correction"},
    {"fixup_step_fraction", &S::fixup_step_fraction, true, 0, 10, false, false,
     "a fix-up step moves a bone's farthest point by this x tolerance (0: (1 - trigger) / 4, as formats 1-3)"},
    {"components_by_bytes", &S::components_by_bytes, true, 0, 1, false, false,
     "1: per topology the fitted components or none, whichever a sample encoded both ways says is smaller; 0: the fitted"},
    {"clusters_by_bytes", &S::clusters_by_bytes, true, 0, 1000, false, false,
     "0: K = clusters; R > 0: per topology also 2, 4, 8, ... x clusters while it has R x K x dimension clip rows, the K a sample encoded says is smallest"},
    {"seed", &S::seed, false, 0, 0, false, false, "seed of the K-means sampling and seeding"},
    {"bezier", &S::bezier, true, 0, 1, false, true,
     "1: clip vectors are cubic Bezier control points; 0: raw clip frames (the reference paper's plain method)"},
    {"fixed_components", &S::fixed_components, true, 0, 100000, false, false,
     "0: components per cluster from the tolerance; N > 0: N in every cluster (the paper's fixed count)"},
    {"fixups", &S::fixups, true, 0, 1, false, false,
     "1: exact corrections guarantee the tolerance; 0: none (error unbounded; for comparison only)"},
};

std::string number(double v) {
  char buffer[32];
  auto r = std::to_chars(buffer, buffer + sizeof buffer, v);
  return std::string(buffer, r.ptr);
}

const SettingSpec* find_spec(const std::string& name) {
  for (const SettingSpec& spec : kSpecs)
    if (name == spec.name) return &spec;
  return nullptr;
}

}  // namespace

std::span<const SettingSpec> setting_specs() { return kSpecs; }

std::string setting_text(const CodecSettings& s, const SettingSpec& spec) {
  return std::visit(
      [&](auto member) {
        const auto value = s.*member;
        if constexpr (std::is_integral_v<decltype(value)>)
          return std::to_string(value);
        else
          return number(value);
      },
      spec.member);
}

std::string setting_range_text(const SettingSpec& spec) {
  if (!spec.ranged) return {};
  // Integers as integers ("[0, 100000]", not "1e+05").
  const bool integral = !std::holds_alternative<double CodecSettings::*>(spec.member);
  auto bound = [&](double v) { return integral ? std::to_string(static_cast<long long>(v)) : number(v); };
  std::string text = spec.min_open ? "(" : "[";
  text += bound(spec.min) + ", " + bound(spec.max) + "]";
  return text;
}

std::string CodecSettings::validate() const {
  for (const SettingSpec& spec : kSpecs) {
    if (!spec.ranged) continue;
    const double value = std::visit([&](auto member) { return static_cast<double>(this->*member); }, spec.member);
    const bool ok = std::isfinite(value) && (spec.min_open ? value > spec.min : value >= spec.min) && value <= spec.max;
    if (!ok) return std::string(spec.name) + " = " + setting_text(*this, spec) + ": expected a value in " + setting_range_text(spec);
  }
  return {};
}

std::string CodecSettings::canonical_text() const {
  std::string text;
  for (const SettingSpec& spec : kSpecs) {
    text += spec.name;
    text += '=';
    text += setting_text(*this, spec);
    text += '\n';
  }
  return text;
}

std::string CodecSettings::set(const std::string& key, const std::string& value) {
  const SettingSpec* spec = find_spec(key);
  if (!spec) return "unknown setting '" + key + "'";
  return std::visit(
      [&](auto member) -> std::string {
        using T = std::remove_reference_t<decltype(this->*member)>;
        T parsed{};
        const char* end = value.data() + value.size();
        auto r = std::from_chars(value.data(), end, parsed);
        if (r.ec != std::errc() || r.ptr != end || value.empty())
          return key + " = '" + value + "': expected " + (std::is_integral_v<T> ? "an integer" : "a number");
        this->*member = parsed;
        return {};
      },
      spec->member);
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
