#include "archive/archive.hpp"

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <sstream>

#include "archive/hdf5.hpp"
#include "codec/decoder.hpp"
#include "codec/markers.hpp"
#include "codec/streams.hpp"
#include "mocap/asf.hpp"
#include "mocap/bvh.hpp"
#include "mocap/error.hpp"

namespace fs = std::filesystem;

namespace mocapz::archive {
namespace {

constexpr const char* kCreator = "mocapz 0.1.0";
// Frame counts and numbers are int in the codec and the writers (clip starts, AMC frame
// numbers = first + index): anything past 2^30 (103 days at 120 fps) is damage, refused
// before it can overflow.
constexpr std::int32_t kMaxFrames = 1 << 30;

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
  std::vector<std::uint64_t> offset{0};
  for (const std::string& t : texts) {
    all += t;
    offset.push_back(all.size());
  }
  write_string(g.get(), "text", all);
  write_vector(g.get(), "text_offset", offset);
  describe(g.get(), "text", "every skeleton's original text, concatenated (UTF-8 bytes)");
  describe(g.get(), "text_offset", "skeleton i is text[text_offset[i]:text_offset[i+1]]");
  write_vector(g.get(), "format", formats);
  write_vector(g.get(), "cm_per_unit", units);
  describe(g.get(), "format", "0 = ASF (Acclaim skeleton), 1 = BVH hierarchy");
  describe(g.get(), "cm_per_unit", "centimetres per length unit of the skeleton text (ASF: from its :units)");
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
    set_attribute(c.get(), "coefficient_step_cm", cb.coefficient_step);
    set_attribute(c.get(), "dimension", static_cast<std::int64_t>(cb.dimension()));
    std::vector<std::int32_t> components, mean;
    std::vector<std::int16_t> basis;
    for (const codec::ClusterModel& m : cb.clusters) {
      components.push_back(m.components);
      mean.insert(mean.end(), m.mean_q.begin(), m.mean_q.end());
      for (std::int32_t q : m.basis_q) basis.push_back(static_cast<std::int16_t>(q));  // |q| < 2^15 (basis_bits <= 16)
    }
    write_vector(c.get(), "components", components);
    write_vector(c.get(), "mean_q", mean);
    write_vector(c.get(), "basis_q", basis);
    describe(c.get(), "components", "p_c: principal components kept, per cluster");
    describe(c.get(), "mean_q", "cluster means, clusters × dimension, in units of the mean_step_cm attribute");
    describe(c.get(), "basis_q",
             "bases: for each cluster its p_c components × dimension, in units of 2^-(basis_bits-1)");
  }
}

void write_motions(hid_t file, const ArchiveContents& contents) {
  const codec::EncodedDatabase& db = contents.database;
  Handle g = create_group(file, "motions");
  set_attribute(g.get(), "description", std::string("one row per motion; its clips and fix-ups are stream[stream_offset[i]:stream_offset[i+1]]"));
  std::vector<std::uint8_t> stream;
  std::vector<std::uint64_t> offset{0};
  std::vector<std::string> names, sources, layouts;
  std::vector<std::int32_t> format, skeleton, codebook, frames, first_frame;
  std::vector<double> fps, rms, p99, max;
  for (std::size_t i = 0; i < db.motions.size(); ++i) {
    const codec::EncodedMotion& m = db.motions[i];
    const MotionRecord& r = contents.motions[i];
    const std::vector<std::uint8_t> bytes = codec::write_motion_stream(m, db.codebooks[m.codebook]);
    stream.insert(stream.end(), bytes.begin(), bytes.end());
    offset.push_back(stream.size());
    names.push_back(m.name);
    sources.push_back(r.source_path);
    layouts.push_back(nlohmann::json{{"header", m.header_lines}, {"line_order", m.amc_line_order}}.dump());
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
  write_vector(g.get(), "stream", stream, Storage{false, 16384});
  write_vector(g.get(), "stream_offset", offset);
  write_strings(g.get(), "name", names);
  write_strings(g.get(), "source", sources);
  write_strings(g.get(), "layout", layouts);
  write_vector(g.get(), "format", format);
  write_vector(g.get(), "skeleton", skeleton);
  write_vector(g.get(), "codebook", codebook);
  write_vector(g.get(), "frames", frames);
  write_vector(g.get(), "first_frame_number", first_frame);
  write_vector(g.get(), "fps", fps);
  write_vector(g.get(), "error_rms_cm", rms);
  write_vector(g.get(), "error_p99_cm", p99);
  write_vector(g.get(), "error_max_cm", max);
  describe(g.get(), "stream", "range-coded clips (cluster ids, anchors, PCA coefficients) and fix-ups of every motion");
  describe(g.get(), "stream_offset", "motion i's bytes are stream[stream_offset[i]:stream_offset[i+1]]");
  describe(g.get(), "name", "motion name: its path relative to the input folder, without extension");
  describe(g.get(), "source", "the input file it came from");
  describe(g.get(), "layout", "JSON: AMC header lines and the order of bone lines per frame");
  describe(g.get(), "format", "0 = AMC, 1 = BVH");
  describe(g.get(), "skeleton", "row of /skeletons");
  describe(g.get(), "codebook", "group of /codebooks");
  describe(g.get(), "error_max_cm", "max joint-position error of the decoded motion, cm (FK on its own skeleton)");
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

std::string temporary_path_for(const std::string& path) {
  // A hidden name in the same folder, so the final rename stays on one file system.
  const fs::path target(path);
  std::string hidden = ".";
  hidden.append(target.filename().string()).append(".tmp-").append(std::to_string(::getpid()));
  return (target.parent_path() / hidden).string();
}

void write_archive(const std::string& path, const ArchiveContents& contents) {
  const codec::EncodedDatabase& db = contents.database;
  if (contents.motions.size() != db.motions.size()) throw std::logic_error("archive: motion records do not match");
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
      set_attribute(f, "created_by", std::string(kCreator));
      set_attribute(f, "description", std::string("mocapz motion-capture database archive; see the manifest and docs/FORMAT.md"));
      write_string(f, "manifest", contents.manifest.dump(1));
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

// ---------------------------------------------------------------------------------------

struct ArchiveReader::File {
  Handle file;
};

ArchiveReader::ArchiveReader(const std::string& path) : file_(std::make_unique<File>()), path_(path) {
  try {
    file_->file = open_file(path);
    const hid_t f = file_->file.get();
    std::string format;
    try {
      format = get_string_attribute(f, "format");
    } catch (const ArchiveError&) {
      throw ArchiveError("not a mocapz archive (no 'format' attribute)");
    }
    if (format != kFormatName) throw ArchiveError("not a mocapz archive (format is '" + format + "')");
    const std::int64_t version = get_integer_attribute(f, "format_version");
    if (version < 1 || version > kFormatVersion)
      throw ArchiveError("format_version " + std::to_string(version) + " is not one this mocapz reads (1.." +
                         std::to_string(kFormatVersion) + ")");
    std::istringstream lines(get_string_attribute(f, "settings"));
    for (std::string line; std::getline(lines, line);) {
      const auto eq = line.find('=');
      const std::string err = eq == std::string::npos ? "expected key=value" : settings_.set(line.substr(0, eq), line.substr(eq + 1));
      if (!err.empty()) throw ArchiveError("settings attribute: " + err);
    }
    if (const std::string err = settings_.validate(); !err.empty()) throw ArchiveError("settings attribute: " + err);
    Handle g = open_group(f, "motions");
    names_ = read_strings(g.get(), "name");
    sources_ = read_strings(g.get(), "source");
    skeleton_ = read_vector<std::int32_t>(g.get(), "skeleton");
    codebook_ = read_vector<std::int32_t>(g.get(), "codebook");
    frames_ = read_vector<std::int32_t>(g.get(), "frames");
    format_ = read_vector<std::int32_t>(g.get(), "format");
    first_frame_ = read_vector<std::int32_t>(g.get(), "first_frame_number");
    fps_ = read_vector<double>(g.get(), "fps");
    stream_offset_ = read_vector<std::uint64_t>(g.get(), "stream_offset");
    const std::size_t n = names_.size();
    if (sources_.size() != n || skeleton_.size() != n || codebook_.size() != n || frames_.size() != n ||
        format_.size() != n || first_frame_.size() != n || fps_.size() != n || stream_offset_.size() != n + 1)
      throw ArchiveError("/motions: its datasets disagree on the number of motions");
    const std::uint64_t stream_length = dataset_length(g.get(), "stream");
    for (std::size_t i = 0; i < n; ++i)
      if (stream_offset_[i] > stream_offset_[i + 1] || frames_[i] < 1 || frames_[i] > kMaxFrames || first_frame_[i] < 0 ||
          first_frame_[i] > kMaxFrames || !(fps_[i] > 0) || !std::isfinite(fps_[i]) || !std::isfinite(1.0 / fps_[i]) ||
          format_[i] < 0 || format_[i] > 1)  // fps: what write_bvh accepts
        throw ArchiveError("/motions: bad index row " + std::to_string(i) + " (" + names_[i] + ")");
    if (stream_offset_[0] != 0 || stream_offset_[n] != stream_length)
      throw ArchiveError("/motions/stream_offset does not match /motions/stream (" + std::to_string(stream_length) + " bytes)");
  } catch (const ArchiveError& e) {
    throw ArchiveError(path + ": " + e.what());
  }
}

ArchiveReader::~ArchiveReader() = default;

int ArchiveReader::find(const std::string& name) const {
  int found = -1;
  for (int i = 0; i < motion_count(); ++i) {
    if (names_[i] == name) return i;
    const std::string& n = names_[i];
    if (n.size() > name.size() && n.compare(n.size() - name.size(), name.size(), name) == 0 && n[n.size() - name.size() - 1] == '/') {
      if (found >= 0) return -1;  // ambiguous
      found = i;
    }
  }
  return found;
}

codec::ErrorStats ArchiveReader::stored_error(int motion) const {
  Handle g = open_group(file_->file.get(), "motions");
  codec::ErrorStats s;
  s.rms_cm = read_range<double>(g.get(), "error_rms_cm", motion, 1)[0];
  s.p99_cm = read_range<double>(g.get(), "error_p99_cm", motion, 1)[0];
  s.max_cm = read_range<double>(g.get(), "error_max_cm", motion, 1)[0];
  return s;
}

std::string ArchiveReader::skeleton_text(int motion) const { return skeleton_text_of(skeleton_.at(motion)); }

std::string ArchiveReader::skeleton_text_of(int index) const {
  Handle g = open_group(file_->file.get(), "skeletons");
  const std::uint64_t count = dataset_length(g.get(), "text_offset");
  if (index < 0 || static_cast<std::uint64_t>(index) + 1 >= count)
    throw ArchiveError(path_ + ": skeleton " + std::to_string(index) + " is not in /skeletons");
  const std::vector<std::uint64_t> range = read_range<std::uint64_t>(g.get(), "text_offset", index, 2);
  if (range[1] < range[0]) throw ArchiveError(path_ + ": /skeletons/text_offset is not increasing");
  const std::vector<std::uint8_t> bytes = read_range<std::uint8_t>(g.get(), "text", range[0], range[1] - range[0]);
  return std::string(bytes.begin(), bytes.end());
}

std::shared_ptr<const Skeleton> ArchiveReader::skeleton(int index) {
  auto it = skeletons_.find(index);
  if (it != skeletons_.end()) return it->second;
  const std::string text = skeleton_text_of(index);
  Handle g = open_group(file_->file.get(), "skeletons");
  const std::string name = read_string_at(g.get(), "name", index);
  const auto format = read_range<std::int32_t>(g.get(), "format", index, 1)[0];
  const double cm = read_range<double>(g.get(), "cm_per_unit", index, 1)[0];
  const std::string where = path_ + ":/skeletons/text[" + std::to_string(index) + "]";
  std::shared_ptr<Skeleton> s;
  if (format != 0 && format != 1)
    throw ArchiveError(path_ + ":/skeletons/format[" + std::to_string(index) + "]: " + std::to_string(format) +
                       " is neither 0 (ASF) nor 1 (BVH)");
  try {
    if (format == 0) {
      s = std::make_shared<Skeleton>(parse_asf(text, where));
    } else {
      // parse_bvh takes a bad option for a programming error (std::invalid_argument).
      if (!BvhOptions::valid_cm_per_unit(cm))
        throw ArchiveError(where + ": cm_per_unit " + std::to_string(cm) + " is outside [1e-4, 1e4]");
      BvhOptions o;
      o.cm_per_unit = cm;
      s = std::make_shared<Skeleton>(*parse_bvh(text + "MOTION\nFrames: 0\nFrame Time: 1\n", where, o).skeleton);
    }
  } catch (const InputError& e) {
    throw ArchiveError(std::string("corrupt skeleton: ") + e.what());
  }
  s->name = name;
  return skeletons_[index] = s;
}

const codec::Codebook& ArchiveReader::codebook(int index) {
  auto it = codebooks_.find(index);
  if (it != codebooks_.end()) return *it->second;
  const std::string group = "codebooks/" + std::to_string(index);
  if (!exists(file_->file.get(), group)) throw ArchiveError(path_ + ": missing group /" + group);
  Handle g = open_group(file_->file.get(), group);
  auto cb = std::make_shared<codec::Codebook>();
  cb->topology = get_string_attribute(g.get(), "topology");
  cb->reference = skeleton(static_cast<int>(get_integer_attribute(g.get(), "reference_skeleton")));
  cb->clip_frames = static_cast<int>(get_integer_attribute(g.get(), "clip_frames"));
  cb->bezier = get_integer_attribute(g.get(), "bezier") != 0;
  cb->marker_offset_cm = get_double_attribute(g.get(), "marker_offset_cm");
  cb->mean_step_cm = get_double_attribute(g.get(), "mean_step_cm");
  cb->basis_bits = static_cast<int>(get_integer_attribute(g.get(), "basis_bits"));
  cb->coefficient_step = get_double_attribute(g.get(), "coefficient_step_cm");
  if (cb->clip_frames < 4 || cb->clip_frames > 64 || cb->basis_bits < 6 || cb->basis_bits > 16 || !(cb->mean_step_cm > 0) ||
      !(cb->coefficient_step > 0) || !(cb->marker_offset_cm > 0))
    throw ArchiveError(path_ + ": /" + group + ": attributes out of range");
  const std::vector<std::int32_t> components = read_vector<std::int32_t>(g.get(), "components");
  const std::int64_t D = get_integer_attribute(g.get(), "dimension");
  if (D != cb->dimension()) throw ArchiveError(path_ + ": /" + group + ": dimension does not match its skeleton's markers");
  // Only the component counts now; each cluster's mean and basis when a motion needs it.
  std::vector<std::uint64_t>& offsets = basis_offset_[index];
  offsets.assign(1, 0);
  for (std::int32_t p : components) {
    if (p < 0 || p > D) throw ArchiveError(path_ + ": /" + group + "/components: out of range");
    offsets.push_back(offsets.back() + static_cast<std::uint64_t>(p) * D);
  }
  if (dataset_length(g.get(), "mean_q") != components.size() * D || dataset_length(g.get(), "basis_q") != offsets.back())
    throw ArchiveError(path_ + ": /" + group + ": mean_q or basis_q has the wrong length");
  cb->clusters.resize(components.size());
  for (std::size_t c = 0; c < components.size(); ++c) cb->clusters[c].components = components[c];
  codebooks_[index] = cb;
  return *cb;
}

void ArchiveReader::load_clusters(int index, const std::vector<std::int32_t>& clusters) {
  codec::Codebook& cb = *codebooks_.at(index);
  const std::string group = "codebooks/" + std::to_string(index);
  const std::vector<std::uint64_t>& offsets = basis_offset_.at(index);
  const int D = cb.dimension();
  const std::int32_t basis_limit = 1 << (cb.basis_bits - 1);
  Handle g;
  for (const std::int32_t c : clusters) {
    if (c < 0 || c >= static_cast<int>(cb.clusters.size())) throw ArchiveError(path_ + ": cluster id out of range");
    codec::ClusterModel& m = cb.clusters[c];
    if (!m.mean.empty()) continue;  // loaded already
    if (!g) g = open_group(file_->file.get(), group);
    const std::vector<std::int32_t> mean = read_range<std::int32_t>(g.get(), "mean_q", std::uint64_t(c) * D, D);
    const std::vector<std::int16_t> basis = read_range<std::int16_t>(g.get(), "basis_q", offsets[c], offsets[c + 1] - offsets[c]);
    for (const std::int16_t q : basis)
      if (q <= -basis_limit || q >= basis_limit) throw ArchiveError(path_ + ": /" + group + "/basis_q: value out of range");
    m.load_dequantized(mean.data(), basis.data(), D, cb.mean_step_cm, cb.basis_bits);
  }
}

codec::EncodedMotion ArchiveReader::read_motion(int i) {
  if (i < 0 || i >= motion_count()) throw std::out_of_range("no motion " + std::to_string(i));
  codec::EncodedMotion m;
  m.name = names_[i];
  m.skeleton = skeleton(skeleton_[i]);
  m.codebook = codebook_[i];
  m.fps = fps_[i];
  m.frame_count = frames_[i];
  m.first_frame_number = first_frame_[i];
  Handle g = open_group(file_->file.get(), "motions");
  try {
    const nlohmann::json layout = nlohmann::json::parse(read_string_at(g.get(), "layout", i));
    m.header_lines = layout.at("header").get<std::vector<std::string>>();
    m.amc_line_order = layout.at("line_order").get<std::vector<int>>();
    for (int b : m.amc_line_order)
      if (b < 0 || b >= static_cast<int>(m.skeleton->bones.size())) throw ArchiveError("bone index out of range");
  } catch (const std::exception& e) {
    throw ArchiveError(path_ + ": /motions/layout[" + std::to_string(i) + "]: " + e.what());
  }
  const codec::Codebook& cb = codebook(m.codebook);
  if (codec::topology_key(*m.skeleton) != cb.topology)
    throw ArchiveError(path_ + ": motion " + m.name + ": its skeleton does not match its codebook's topology");
  const std::vector<std::uint8_t> bytes =
      read_range<std::uint8_t>(g.get(), "stream", stream_offset_[i], stream_offset_[i + 1] - stream_offset_[i]);
  try {
    codec::read_motion_stream(bytes, cb, m);
  } catch (const std::runtime_error& e) {
    throw ArchiveError(path_ + ": motion " + m.name + ": " + e.what());
  }
  load_clusters(m.codebook, m.cluster);  // the bases of the clusters this motion uses, only
  return m;
}

Motion ArchiveReader::decode_motion(int i) {
  const codec::EncodedMotion m = read_motion(i);
  Motion out;
  try {
    out = codec::decode_motion(settings_, codebook(m.codebook), m);
  } catch (const std::exception& e) {
    throw ArchiveError(path_ + ": motion " + m.name + ": cannot decode: " + e.what());
  }
  // Damage the checks above cannot see (e.g. a skeleton scaled to nothing) can still give
  // NaN: reported, never written out as a motion.
  for (double v : out.values)
    if (!std::isfinite(v)) throw ArchiveError(path_ + ": motion " + m.name + ": decodes to non-finite values (corrupt?)");
  return out;
}

nlohmann::json ArchiveReader::manifest() {
  nlohmann::json manifest;
  try {
    manifest = nlohmann::json::parse(read_string(file_->file.get(), "manifest"));
  } catch (const nlohmann::json::exception& e) {
    throw ArchiveError(path_ + ": /manifest is not valid JSON: " + e.what());
  }
  // `info` reads its fields with value(), which throws type_error on anything but an object.
  if (!manifest.is_object()) throw ArchiveError(path_ + ": /manifest is not a JSON object");
  return manifest;
}

PartSizes ArchiveReader::part_sizes() {
  PartSizes s;
  const hid_t f = file_->file.get();
  Handle codebooks = open_group(f, "codebooks");
  for (int i = 0; exists(f, "codebooks/" + std::to_string(i)); ++i) {
    Handle c = open_group(codebooks.get(), std::to_string(i));
    for (const char* d : {"components", "mean_q", "basis_q"}) s.codebooks += dataset_storage_bytes(c.get(), d);
  }
  Handle motions = open_group(f, "motions");
  s.motion_streams = dataset_storage_bytes(motions.get(), "stream");
  for (const char* d : {"stream_offset", "name", "source", "layout", "format", "skeleton", "codebook", "frames",
                        "first_frame_number", "fps", "error_rms_cm", "error_p99_cm", "error_max_cm"})
    s.index += dataset_storage_bytes(motions.get(), d);
  Handle skeletons = open_group(f, "skeletons");
  for (const char* d : {"name", "text", "text_offset", "format", "cm_per_unit"}) s.skeletons += dataset_storage_bytes(skeletons.get(), d);
  s.manifest = dataset_storage_bytes(f, "manifest");
  s.file = fs::file_size(path_);
  return s;
}

void ArchiveReader::check_all_datasets() {
  const hid_t f = file_->file.get();
  read_string(f, "manifest");
  Handle motions = open_group(f, "motions");
  read_vector<std::uint8_t>(motions.get(), "stream");
  for (const char* d : {"error_rms_cm", "error_p99_cm", "error_max_cm"}) read_vector<double>(motions.get(), d);
  read_strings(motions.get(), "layout");
  Handle skeletons = open_group(f, "skeletons");
  read_vector<std::uint8_t>(skeletons.get(), "text");
  read_strings(skeletons.get(), "name");
  read_strings(motions.get(), "name");
  read_strings(motions.get(), "source");
  for (int i = 0; exists(f, "codebooks/" + std::to_string(i)); ++i) {
    std::vector<std::int32_t> every(codebook(i).clusters.size());
    for (std::size_t c = 0; c < every.size(); ++c) every[c] = static_cast<std::int32_t>(c);
    load_clusters(i, every);  // every mean and basis, checked
  }
}

}  // namespace mocapz::archive
