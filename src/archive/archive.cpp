#include "archive/archive.hpp"

#include <tbb/parallel_for.h>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <map>
#include <sstream>

#include "archive/version.hpp"
#include "codec/basis_coding.hpp"
#include "codec/decoder.hpp"
#include "codec/markers.hpp"
#include "codec/spill.hpp"
#include "codec/streams.hpp"
#include "mocap/asf.hpp"
#include "mocap/bvh.hpp"
#include "mocap/error.hpp"
#include "hdf5.hpp"
#include "json_text.hpp"
#include "source.hpp"

namespace fs = std::filesystem;

namespace mocapz::archive {
namespace {

std::string hex64(std::uint64_t v) {
  char buffer[17];
  std::snprintf(buffer, sizeof buffer, "%016llx", static_cast<unsigned long long>(v));
  return buffer;
}

void write_skeletons(hid_t file, const std::vector<SkeletonRecord>& skeletons) {
  Handle g = create_group(file, "skeletons");
  set_attribute(g.get(), "description", std::string("each distinct skeleton once: its original text (ASF file or BVH hierarchy)"));
  std::vector<std::string> names, texts;
  std::vector<std::int32_t> formats;
  std::vector<double> units;
  for (const SkeletonRecord& s : skeletons) {
    names.push_back(s.name);
    texts.push_back(s.text);
    formats.push_back(static_cast<std::int32_t>(s.format));
    units.push_back(s.cm_per_unit);
  }
  write_strings(g.get(), "name", names);
  std::string all;
  std::vector<std::uint64_t> offset;  // where each text starts (format 8: the next one's start ends it)
  for (const std::string& t : texts) {
    offset.push_back(all.size());
    all += t;
  }
  write_string(g.get(), "text", all);
  describe(g.get(), "text", "every skeleton's original text, concatenated (its bytes as read)");
  write_table(g.get(), "table", skeletons.size(),
              {{"format", H5T_NATIVE_INT32, formats.data()},
               {"cm_per_unit", H5T_NATIVE_DOUBLE, units.data()},
               {"text_offset", H5T_NATIVE_UINT64, offset.data()}});
  describe(g.get(), "table",
           "one row per skeleton: format (0 = ASF (Acclaim skeleton), 1 = BVH hierarchy), cm_per_unit (centimetres per "
           "length unit of the skeleton text; ASF: from its :units), text_offset (skeleton i is text[text_offset[i]:"
           "text_offset[i+1]], the last up to the end of text)");
}

void write_codebooks(hid_t file, const codec::EncodedDatabase& db, const std::vector<int>& reference_skeleton) {
  Handle g = create_group(file, "codebooks");
  set_attribute(g.get(), "description", std::string("one per skeleton topology: quantised PCA means and bases of its clusters"));
  for (std::size_t i = 0; i < db.codebooks.size(); ++i) {
    const codec::Codebook& cb = db.codebooks[i];
    Handle c = create_group(g.get(), std::to_string(i));
    set_attribute(c.get(), "topology", cb.topology);
    set_attribute(c.get(), "reference_skeleton", static_cast<std::int64_t>(reference_skeleton[i]));
    set_attribute(c.get(), "clip_frames", static_cast<std::int64_t>(cb.clip_frames));
    set_attribute(c.get(), "bezier", static_cast<std::int64_t>(cb.bezier ? 1 : 0));
    set_attribute(c.get(), "marker_offset_cm", cb.marker_offset_cm);
    set_attribute(c.get(), "mean_step_cm", cb.mean_step_cm);
    set_attribute(c.get(), "basis_bits", static_cast<std::int64_t>(cb.basis_bits));
    set_attribute(c.get(), "coefficient_step_cm", cb.coefficient_step_cm);
    set_attribute(c.get(), "dimension", static_cast<std::int64_t>(cb.dimension()));
    std::vector<std::int32_t> components, mean;
    std::vector<std::uint8_t> shifts, predicted, basis;
    std::vector<std::uint64_t> basis_offset{0};
    const int D = cb.dimension();
    for (const codec::ClusterModel& m : cb.clusters) {
      components.push_back(m.components);
      mean.insert(mean.end(), m.mean_q.begin(), m.mean_q.end());
      MOCAPZ_EXPECTS(m.basis_shift.size() == std::size_t(m.components), "a basis shift per component");
      shifts.insert(shifts.end(), m.basis_shift.begin(), m.basis_shift.end());
      for (int j = 0; j < m.components; ++j) predicted.push_back(m.predicted.empty() ? 0 : m.predicted.at(j));
      const std::vector<std::uint8_t> bytes = codec::write_basis_stream(m, D, cb.rows_per_clip());
      basis.insert(basis.end(), bytes.begin(), bytes.end());
      basis_offset.push_back(basis.size());
    }
    write_vector(c.get(), "components", components);
    write_vector(c.get(), "mean_q", mean);
    write_vector(c.get(), "basis_shift", shifts);
    write_vector(c.get(), "coefficient_predicted", predicted);
    write_vector(c.get(), "basis_stream", basis, Storage{false, 16384});  // entropy-coded: deflate finds nothing
    write_vector(c.get(), "basis_stream_offset", basis_offset);
    if (!cb.fixup_priors.empty()) {
      // Each prior's step up, 0 to 255: one byte.
      const std::vector<std::int16_t> steps = codec::stored_fixup_priors(*cb.reference, cb.fixup_priors);
      write_vector(c.get(), "fixup_priors", std::vector<std::uint8_t>(steps.begin(), steps.end()));
      describe(c.get(), "fixup_priors",
               "where each fix-up segment's adaptive distributions start (docs/FORMAT.md): per distribution the steps "
               "up of its cumulative shares in 255ths, the frame flags, every bone's groups, then every channel's changes");
    }
    describe(c.get(), "components", "p_c: principal components kept, per cluster");
    describe(c.get(), "mean_q", "cluster means, clusters × dimension, in units of the mean_step_cm attribute");
    describe(c.get(), "basis_shift", "per component of every cluster: its basis entries are multiples of 2^basis_shift");
    describe(c.get(), "coefficient_predicted",
             "per component of every cluster: 1 = its coefficient is coded as the change from the previous clip's");
    describe(c.get(), "basis_stream",
             "bases, entropy-coded (docs/FORMAT.md): cluster c's p_c components × dimension in units of 2^-(basis_bits-1) are "
             "basis_stream[basis_stream_offset[c]:basis_stream_offset[c+1]]");
  }
}

void write_motions(hid_t file, const ArchiveContents& contents) {
  const codec::EncodedDatabase& db = contents.database;
  Handle g = create_group(file, "motions");
  set_attribute(g.get(), "description", std::string("every motion: its row of table, name, source, layout and stream bytes"));
  std::vector<std::uint8_t> stream;
  std::vector<std::uint64_t> offset{0};
  std::vector<std::string> names, sources, layouts;
  std::map<std::string, std::int32_t> layout_ids;  // format 7: each distinct layout stored once
  std::vector<std::int32_t> format, skeleton, codebook, frames, first_frame, layout_index;
  std::vector<double> fps, rms, p99, max;
  // Each motion's stream on its own (in parallel), laid end to end in motion order.
  std::vector<std::vector<std::uint8_t>> streams(db.motions.size());
  tbb::parallel_for(std::size_t(0), db.motions.size(), [&](std::size_t i) {
    codec::EncodedMotion storage;  // its arrays, when a memory bound moved them to a scratch file
    streams[i] = codec::write_motion_stream(codec::arrays_of(db.motions[i], storage), db.codebooks[db.motions[i].codebook]);
  });
  for (std::size_t i = 0; i < db.motions.size(); ++i) {
    const codec::EncodedMotion& m = db.motions[i];
    const MotionRecord& r = contents.motions[i];
    stream.insert(stream.end(), streams[i].begin(), streams[i].end());
    std::vector<std::uint8_t>().swap(streams[i]);
    offset.push_back(stream.size());
    names.push_back(m.name);
    sources.push_back(r.source_path);
    nlohmann::json header = nlohmann::json::array();
    for (const std::string& line : m.header_lines) header.push_back(json_text(line));
    nlohmann::json layout{{"header", header}, {"line_order", m.amc_line_order}};
    if (m.significant_digits > 0) layout["significant_digits"] = m.significant_digits;
    const auto [it, added] = layout_ids.emplace(layout.dump(), static_cast<std::int32_t>(layouts.size()));
    if (added) layouts.push_back(it->first);
    layout_index.push_back(it->second);
    format.push_back(static_cast<std::int32_t>(r.format));
    skeleton.push_back(r.skeleton);
    codebook.push_back(m.codebook);
    frames.push_back(m.frame_count);
    first_frame.push_back(m.first_frame_number);
    fps.push_back(m.fps);
    rms.push_back(r.error.rms_cm);
    p99.push_back(r.error.p99_cm);
    max.push_back(r.error.max_cm);
  }
  offset.pop_back();  // format 8: each motion's first byte (the next one's ends it; the last's, the stream)
  write_vector(g.get(), "stream", stream, Storage{false, 16384});
  write_strings(g.get(), "name", names);
  write_strings(g.get(), "source", sources);
  write_strings(g.get(), "layout", layouts);
  write_table(g.get(), "table", db.motions.size(),
              {{"skeleton", H5T_NATIVE_INT32, skeleton.data()},
               {"codebook", H5T_NATIVE_INT32, codebook.data()},
               {"format", H5T_NATIVE_INT32, format.data()},
               {"frames", H5T_NATIVE_INT32, frames.data()},
               {"first_frame_number", H5T_NATIVE_INT32, first_frame.data()},
               {"layout_index", H5T_NATIVE_INT32, layout_index.data()},
               {"fps", H5T_NATIVE_DOUBLE, fps.data()},
               {"error_rms_cm", H5T_NATIVE_DOUBLE, rms.data()},
               {"error_p99_cm", H5T_NATIVE_DOUBLE, p99.data()},
               {"error_max_cm", H5T_NATIVE_DOUBLE, max.data()},
               {"stream_offset", H5T_NATIVE_UINT64, offset.data()}});
  describe(g.get(), "stream", "range-coded clips (cluster ids, anchors, PCA coefficients) and fix-ups of every motion");
  describe(g.get(), "name", "motion name: its path relative to the input folder, without extension");
  describe(g.get(), "source", "the input file it came from");
  describe(g.get(), "layout",
           "JSON: AMC header lines (a line that is not UTF-8 as {\"bytes_hex\": ...}) and the order of bone lines per frame; "
           "each distinct one once");
  describe(g.get(), "table",
           "one row per motion: skeleton (row of /skeletons/table), codebook (group of /codebooks), format (0 = AMC, "
           "1 = BVH), frames, first_frame_number, layout_index (its layout is layout[layout_index]), fps, "
           "error_rms_cm / error_p99_cm / error_max_cm (joint-position error of the decoded motion, cm, FK on its own "
           "skeleton), stream_offset (its bytes are stream[stream_offset[i]:stream_offset[i+1]], the last up to the end "
           "of stream)");
}

}  // namespace

std::string bvh_hierarchy_text(const std::string& text) {
  std::size_t pos = 0;
  while ((pos = text.find("MOTION", pos)) != std::string::npos) {
    if (pos == 0 || text[pos - 1] == '\n') return text.substr(0, pos);
    pos += 6;
  }
  return text;
}

std::recursive_mutex& hdf5_mutex() {
  static std::recursive_mutex mutex;
  return mutex;
}

bool is_archive(const std::string& path) {
  const Hdf5Lock lock(hdf5_mutex());
  quiet_hdf5_errors();
  const htri_t r = H5Fis_hdf5(path.c_str());
  H5Eclear2(H5E_DEFAULT);
  return r > 0;
}

std::string hdf5_library_version() {
  const Hdf5Lock lock(hdf5_mutex());
  unsigned major = 0, minor = 0, release = 0;
  H5get_libversion(&major, &minor, &release);
  return std::to_string(major) + "." + std::to_string(minor) + "." + std::to_string(release);
}

std::string temporary_path_for(const std::string& path) {
  // A hidden name in the same folder, so the final rename stays on one file system.
  const fs::path target(path);
  std::string hidden = ".";
  hidden.append(target.filename().string()).append(".tmp-").append(std::to_string(::getpid()));
  return (target.parent_path() / hidden).string();
}

void write_archive(const std::string& path, const ArchiveContents& contents) {
  const Hdf5Lock lock(hdf5_mutex());
  const codec::EncodedDatabase& db = contents.database;
  MOCAPZ_EXPECTS(contents.motions.size() == db.motions.size(), "one motion record per encoded motion");
  // The reference skeleton of each codebook: the skeleton of its first motion.
  std::vector<int> reference(db.codebooks.size(), -1);
  for (std::size_t i = 0; i < db.motions.size(); ++i)
    if (reference[db.motions[i].codebook] < 0) reference[db.motions[i].codebook] = contents.motions[i].skeleton;
  const fs::path target(path);
  const fs::path temporary = temporary_path_for(path);
  try {
    {
      Handle file = create_file(temporary.string());
      const hid_t f = file.get();
      set_attribute(f, "format", std::string(kFormatName));
      set_attribute(f, "format_version", kFormatVersion);
      set_attribute(f, "units", std::string("cm"));
      set_attribute(f, "settings", db.settings.canonical_text());
      set_attribute(f, "config_hash", hex64(db.settings.hash()));
      set_attribute(f, "created_by", std::string("mocapz ") + kVersion);
      set_attribute(f, "description", std::string("mocapz motion-capture database archive; see the manifest and docs/FORMAT.md"));
      write_string(f, "manifest", json_safe(contents.manifest).dump(1));
      describe(f, "manifest", "JSON: inputs, settings, motions, skeletons, sizes, errors, timings, versions");
      write_skeletons(f, contents.skeletons);
      write_codebooks(f, db, reference);
      write_motions(f, contents);
      if (H5Fflush(f, H5F_SCOPE_GLOBAL) < 0) throw ArchiveError("cannot write " + temporary.string() + " (disk full?)");
    }
    fs::rename(temporary, target);
  } catch (...) {
    std::error_code ignored;
    fs::remove(temporary, ignored);
    throw;
  }
}

}  // namespace mocapz::archive
