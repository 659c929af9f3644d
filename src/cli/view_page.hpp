// The page of `mocapz view` (src/viewer, docs/VIEWER.md): the data a page plays — a skeleton
// as forward kinematics needs it and the channels of every frame — and the self-contained
// HTML page around it (three.js and the viewer bundled in at build time).
#pragma once
#include <string>

#include "mocap/skeleton.hpp"

namespace mocapz::cli {

struct ViewData {
  std::string name;
  const Motion* decoded = nullptr;
  const Motion* original = nullptr;  // optional: the same skeleton, the same frame count
  std::string original_name;
  double tolerance_cm = 1.0;
};

// The page's data as JSON (docs/VIEWER.md "Data"): lengths cm, angles degrees, channels with
// 6 decimals (the page's FK then matches mocapz's to ~1e-5 cm).
std::string view_data_json(const ViewData& data);

// Whether this build carries the viewer page (node and npm were found when it was built).
bool has_view_page();
// The page with `data_json` in it; nothing in it is fetched when it is opened.
std::string view_page(const std::string& data_json);

}  // namespace mocapz::cli
