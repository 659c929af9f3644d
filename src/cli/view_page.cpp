#include "view_page.hpp"

#include <charconv>
#include <cstring>
#include <nlohmann/json.hpp>

#include "mocap/error.hpp"
#include "mocap/fk.hpp"

// The template and the bundle, linked in by viewer_assets (src/CMakeLists.txt); empty when
// the build had no node/npm.
extern "C" const char mocapz_viewer_template[];
extern "C" const char mocapz_viewer_bundle[];

namespace mocapz::cli {
namespace {

nlohmann::ordered_json vector_json(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }
nlohmann::ordered_json matrix_json(const Eigen::Matrix3d& m) {
  nlohmann::ordered_json rows = nlohmann::ordered_json::array();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) rows.push_back(m(r, c));
  return rows;
}

nlohmann::ordered_json skeleton_json(const Skeleton& s) {
  nlohmann::ordered_json bones = nlohmann::ordered_json::array();
  const std::vector<BoneRest> rests = bone_rests(s);
  for (std::size_t k = 0; k < rests.size(); ++k) {
    const BoneRest& r = rests[k];
    nlohmann::ordered_json dofs = nlohmann::ordered_json::array();
    for (Channel c : r.dofs) dofs.push_back(channel_name_asf(c));
    bones.push_back({{"name", s.bones[k].name}, {"parent", r.parent}, {"dofs", dofs}, {"first_value", r.first_value},
                     {"pre", matrix_json(r.pre)}, {"post", matrix_json(r.post)}, {"vector_cm", vector_json(r.vector_cm)},
                     {"base_cm", vector_json(r.base_cm)}, {"length_dir_cm", vector_json(r.length_dir_cm)},
                     {"start_point", r.start_point}});
  }
  const std::vector<int> parent = joint_point_parents(s);
  nlohmann::ordered_json points = nlohmann::ordered_json::array();
  for (std::size_t p = 0; p < parent.size(); ++p)
    points.push_back({{"name", joint_point_name(s, static_cast<int>(p))}, {"parent", parent[p]}});
  return {{"format", s.format == SkeletonFormat::Asf ? "asf" : "bvh"}, {"cm_per_unit", s.cm_per_unit},
          {"bones", bones}, {"points", points}};
}

// "[1.5,-0.25,...]": 6 decimals, trailing zeros dropped (a page of 6,000 frames stays ~10 MB).
std::string channels_json(const Motion& m) {
  std::string out = "[";
  char buffer[64];
  for (std::size_t i = 0; i < m.values.size(); ++i) {
    auto r = std::to_chars(buffer, buffer + sizeof buffer, m.values[i], std::chars_format::fixed, 6);
    char* end = r.ptr;
    while (end > buffer && end[-1] == '0') --end;
    if (end > buffer && end[-1] == '.') --end;
    if (i) out += ',';
    out.append(buffer, end);
  }
  return out + "]";
}

void replace_once(std::string& text, const std::string& what, const std::string& with) {
  const std::size_t at = text.find(what);
  MOCAPZ_EXPECTS(at != std::string::npos, "a placeholder in the page data");
  text.replace(at, what.size(), with);
}

}  // namespace

std::string view_data_json(const ViewData& d) {
  const Motion& m = *d.decoded;
  nlohmann::ordered_json j = {{"mocapz_view", 1}, {"name", d.name}, {"fps", m.fps}, {"frames", m.frame_count},
                      {"tolerance_cm", d.tolerance_cm}, {"skeleton", skeleton_json(*m.skeleton)},
                      {"channels_per_frame", m.channel_count()}, {"decoded", "@DECODED@"}};
  j["original"] = d.original ? nlohmann::ordered_json("@ORIGINAL@") : nlohmann::ordered_json(nullptr);
  j["original_name"] = d.original ? nlohmann::ordered_json(d.original_name) : nlohmann::ordered_json(nullptr);
  // Names are the user's bytes: replaced, not refused, where they are not UTF-8.
  std::string text = j.dump(-1, ' ', false, nlohmann::ordered_json::error_handler_t::replace);
  replace_once(text, "\"@DECODED@\"", channels_json(m));
  if (d.original) replace_once(text, "\"@ORIGINAL@\"", channels_json(*d.original));
  return text;
}

bool has_view_page() { return std::strlen(mocapz_viewer_template) > 0 && std::strlen(mocapz_viewer_bundle) > 0; }

std::string view_page(const std::string& data_json) {
  // Inside <script> elements: "</" would end them early, in the data (a name) or the bundle.
  std::string data = data_json, bundle = mocapz_viewer_bundle;
  for (std::string* s : {&data, &bundle})
    for (std::size_t at = 0; (at = s->find("</", at)) != std::string::npos; at += 3) s->replace(at, 2, "<\\/");
  // Both placeholders found in the template first: neither inserted text is searched.
  const std::string page = mocapz_viewer_template;
  struct Part {
    std::size_t at;
    std::string placeholder, text;
  };
  std::vector<Part> parts = {{page.find("@MOCAPZ_DATA@"), "@MOCAPZ_DATA@", data},
                             {page.find("@MOCAPZ_BUNDLE@"), "@MOCAPZ_BUNDLE@", bundle}};
  if (parts[0].at > parts[1].at) std::swap(parts[0], parts[1]);
  MOCAPZ_EXPECTS(parts[1].at != std::string::npos, "the viewer template holds both placeholders");
  std::string out = page.substr(0, parts[0].at) + parts[0].text;
  out.append(page, parts[0].at + parts[0].placeholder.size(), parts[1].at - parts[0].at - parts[0].placeholder.size());
  out += parts[1].text;
  out.append(page, parts[1].at + parts[1].placeholder.size());
  return out;
}

}  // namespace mocapz::cli
