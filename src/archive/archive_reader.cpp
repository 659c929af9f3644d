// ArchiveReader: the index at open, then each motion's bytes, skeleton and layout on demand,
// decoded (docs/FORMAT.md), all through an ArchiveSource; its codebooks: reader_codebook.cpp.
#include <algorithm>
#include <cmath>
#include <sstream>

#include "archive/archive.hpp"
#include "archive/stored_name.hpp"
#include "codec/basis_coding.hpp"
#include "codec/decoder.hpp"
#include "codec/streams.hpp"
#include "mocap/asf.hpp"
#include "mocap/bvh.hpp"
#include "mocap/error.hpp"
#include "mocap/side_threads.hpp"
#include "json_text.hpp"
#include "source.hpp"

namespace mocapz::archive {
namespace {

// The motion streams' layout of a format_version: its own number up to 6; format 7 changed how
// the bases and the motions' layouts are stored, not the streams (docs/FORMAT.md "Versions").
int stream_version(std::int64_t format_version) {
  return static_cast<int>(std::min<std::int64_t>(format_version, codec::kLatestStreamVersion));
}

// Frame counts and numbers are int in the codec and the writers (clip starts, AMC frame
// numbers = first + index): anything past 2^30 (103 days at 120 fps) is damage, refused
// before it can overflow.
constexpr std::int32_t kMaxFrames = 1 << 30;
constexpr std::uint64_t kFramesPerStreamByte = 364;

}  // namespace

ArchiveReader::ArchiveReader(const std::string& path, std::uint64_t memory_limit)
    : path_(path), memory_limit_(memory_limit) {
  const Hdf5Lock lock(hdf5_mutex());
  try {
    source_ = open_hdf5_source(path);
  } catch (const ArchiveError& e) {
    throw ArchiveError(path + ": " + e.what());
  }
  source_->set_memory_limit(memory_limit_);
  read_index();
}

ArchiveReader::ArchiveReader(std::unique_ptr<ArchiveSource> source, const std::string& name, std::uint64_t memory_limit)
    : source_(std::move(source)), path_(name), memory_limit_(memory_limit) {
  const Hdf5Lock lock(hdf5_mutex());
  source_->set_memory_limit(memory_limit_);
  read_index();
}

void ArchiveReader::check_decode_memory(int i, const codec::EncodedMotion& m, const codec::Codebook& cb) const {
  // Per frame: the marker sums (3 doubles per marker), the channels (a double each, three
  // times: the decode, the fix-ups read beside the basis as terms, and what the writers copy)
  // and, at worst, a fix-up record per bone (~80 bytes).
  const long double frames = frames_[i];
  const long double markers = dimension_.at(m.codebook) / (3.0L * cb.rows_per_clip());
  const long double per_frame = 24.0L * markers + 24.0L * m.skeleton->channel_count() +
                                80.0L * static_cast<long double>(m.skeleton->bones.size());
  const long double need = frames * per_frame;
  if (need > static_cast<long double>(memory_limit_))
    throw ArchiveError(path_ + ": motion " + names_[i] + ": decoding its " + std::to_string(frames_[i]) +
                       " frames needs about " + std::to_string(static_cast<std::uint64_t>(need / (1 << 20))) +
                       " MB, more than the memory limit of " + std::to_string(memory_limit_ >> 20) +
                       " MB (--max-memory)");
}

void ArchiveReader::read_index() {
  ArchiveSource& f = *source_;
  try {
    std::string format;
    try {
      format = f.string_attribute(".", "format");
    } catch (const ArchiveError&) {
      throw ArchiveError("not a mocapz archive (no 'format' attribute)");
    }
    if (format != kFormatName) throw ArchiveError("not a mocapz archive (format is '" + format + "')");
    const std::int64_t version = f.integer_attribute(".", "format_version");
    if (version < 1 || version > kFormatVersion)
      throw ArchiveError("format_version " + std::to_string(version) + " is not one this mocapz reads (1.." +
                         std::to_string(kFormatVersion) + ")");
    format_version_ = version;
    if (version < 4) {  // settings that did not exist: what those versions did
      settings_.basis_rms_fraction = 0;   // every basis entry at basis_bits
      settings_.fixup_step_fraction = 0;  // fix-up steps a quarter of the slack
    }
    std::istringstream lines(f.string_attribute(".", "settings"));
    for (std::string line; std::getline(lines, line);) {
      const auto eq = line.find('=');
      const std::string err = eq == std::string::npos ? "expected key=value" : settings_.set(line.substr(0, eq), line.substr(eq + 1));
      if (!err.empty()) throw ArchiveError("settings attribute: " + err);
    }
    if (const std::string err = settings_.validate(); !err.empty()) throw ArchiveError("settings attribute: " + err);
    if (!f.exists("motions")) throw ArchiveError("missing group 'motions'");
    names_ = f.read_all_strings("motions/name");
    // A name becomes a path under `extract --all -o DIR/`: one that could point outside DIR
    // makes the whole archive corrupt, before anything is written (docs/SECURITY.md).
    for (std::size_t i = 0; i < names_.size(); ++i)
      if (const std::string why = stored_name_problem(names_[i]); !why.empty())
        throw ArchiveError("/motions/name[" + std::to_string(i) + "] '" + printable_name(names_[i]) +
                           "': not a safe motion name: " + why +
                           " (a name must be a relative path inside the output folder)");
    skeleton_ = f.read_vector<std::int32_t>(column("motions", "skeleton"));
    codebook_ = f.read_vector<std::int32_t>(column("motions", "codebook"));
    frames_ = f.read_vector<std::int32_t>(column("motions", "frames"));
    format_ = f.read_vector<std::int32_t>(column("motions", "format"));
    first_frame_ = f.read_vector<std::int32_t>(column("motions", "first_frame_number"));
    fps_ = f.read_vector<double>(column("motions", "fps"));
    stream_offset_ = offsets("motions", "stream_offset", "motions/stream");
    const std::size_t n = names_.size();
    if (skeleton_.size() != n || codebook_.size() != n || frames_.size() != n ||
        format_.size() != n || first_frame_.size() != n || fps_.size() != n || stream_offset_.size() != n + 1)
      throw ArchiveError("/motions: its datasets disagree on the number of motions");
    const std::uint64_t stream_length = f.length("motions/stream");
    for (std::size_t i = 0; i < n; ++i)
      if (stream_offset_[i] > stream_offset_[i + 1] || frames_[i] < 1 || frames_[i] > kMaxFrames || first_frame_[i] < 0 ||
          first_frame_[i] > kMaxFrames || !(fps_[i] > 0) || !std::isfinite(fps_[i]) || !std::isfinite(1.0 / fps_[i]) ||
          format_[i] < 0 || format_[i] > 1)  // fps: what write_bvh accepts
        throw ArchiveError("/motions: bad index row " + std::to_string(i) + " (" + names_[i] + ")");
    if (stream_offset_[0] != 0 || stream_offset_[n] != stream_length)
      throw ArchiveError("/motions/stream_offset does not match /motions/stream (" + std::to_string(stream_length) + " bytes)");
    // How many frames the stream bytes can honestly hold, checked before any frame count
    // sizes an allocation or a decode: every frame codes at least one decision (its fix-up
    // flag) and the range coder's probabilities stop at 2017/2048, so a decision costs at
    // least log2(2048/2017) = 0.022 bit: at most 363.5 frames per byte (+ the coder's 5
    // starting bytes as slack).
    for (std::size_t i = 0; i < n; ++i)
      if (static_cast<std::uint64_t>(frames_[i]) > kFramesPerStreamByte * (stream_offset_[i + 1] - stream_offset_[i] + 5))
        throw ArchiveError("/motions: motion " + names_[i] + " claims " + std::to_string(frames_[i]) + " frames in " +
                           std::to_string(stream_offset_[i + 1] - stream_offset_[i]) + " stream bytes (at most " +
                           std::to_string(kFramesPerStreamByte) + " frames per byte can be coded)");
  } catch (const ArchiveError& e) {
    throw ArchiveError(path_ + ": " + e.what());
  }
}

ArchiveReader::~ArchiveReader() {
  const Hdf5Lock lock(hdf5_mutex());
  source_.reset();
}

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

const std::string& ArchiveReader::source_path(int motion) {
  const Hdf5Lock lock(hdf5_mutex());
  if (sources_.empty()) {  // only `info`, `view` and the Python module ask: not read at open
    std::vector<std::string> sources = source_->read_all_strings("motions/source");
    if (sources.size() != names_.size()) throw ArchiveError(path_ + ": /motions/source does not have one path per motion");
    sources_ = std::move(sources);
  }
  return sources_.at(motion);
}

// Format 7: every motion's row of /motions/layout, all read at once (one chunk, where a read
// per motion cost `extract --all` and `verify` one HDF5 read a motion), each checked.
const std::vector<std::int32_t>& ArchiveReader::layout_rows() {
  if (layout_rows_.empty() && !names_.empty()) {
    std::vector<std::int32_t> rows = source_->read_vector<std::int32_t>(column("motions", "layout_index"));
    if (rows.size() != names_.size()) throw ArchiveError("/motions/layout_index does not have one row per motion");
    const std::uint64_t layouts = source_->length("motions/layout");
    for (const std::int32_t at : rows)
      if (at < 0 || static_cast<std::uint64_t>(at) >= layouts)
        throw ArchiveError("layout_index " + std::to_string(at) + " is not a row of /motions/layout");
    layout_rows_ = std::move(rows);
  }
  return layout_rows_;
}

double ArchiveReader::stored_max_error(int motion) {
  const Hdf5Lock lock(hdf5_mutex());
  if (max_errors_.empty()) {
    std::vector<double> max = source_->read_vector<double>(column("motions", "error_max_cm"));
    if (max.size() != names_.size()) throw ArchiveError(path_ + ": /motions/error_max_cm does not have one value per motion");
    max_errors_ = std::move(max);
  }
  return max_errors_.at(motion);
}

codec::ErrorStats ArchiveReader::stored_error(int motion) {
  const Hdf5Lock lock(hdf5_mutex());
  if (errors_.empty()) {  // all at once: a few bytes per motion, and `info` lists them all
    const std::vector<double> rms = source_->read_vector<double>(column("motions", "error_rms_cm"));
    const std::vector<double> p99 = source_->read_vector<double>(column("motions", "error_p99_cm"));
    const std::vector<double> max = source_->read_vector<double>(column("motions", "error_max_cm"));
    if (rms.size() != names_.size() || p99.size() != names_.size() || max.size() != names_.size())
      throw ArchiveError(path_ + ": /motions/error_*_cm do not have one value per motion");
    for (std::size_t i = 0; i < rms.size(); ++i) errors_.push_back({rms[i], p99[i], max[i]});
  }
  return errors_.at(motion);
}

std::string ArchiveReader::skeleton_text(int motion) const {
  const Hdf5Lock lock(hdf5_mutex());
  return skeleton_text_of(skeleton_.at(motion));
}

std::shared_ptr<const Skeleton> ArchiveReader::skeleton_of(int motion) {
  const Hdf5Lock lock(hdf5_mutex());
  return skeleton(skeleton_.at(motion));
}

const codec::Codebook& ArchiveReader::codebook_of(int motion) {
  const Hdf5Lock lock(hdf5_mutex());
  return codebook(codebook_.at(motion));
}

std::vector<std::uint64_t> ArchiveReader::offsets(const char* group, const char* name, const std::string& data) const {
  std::vector<std::uint64_t> at = source_->read_vector<std::uint64_t>(column(group, name));
  if (format_version_ >= 8) at.push_back(source_->length(data));
  return at;
}

std::string ArchiveReader::skeleton_text_of(int index) const {
  const std::vector<std::uint64_t> at = offsets("skeletons", "text_offset", "skeletons/text");  // a few per skeleton
  if (index < 0 || static_cast<std::uint64_t>(index) + 1 >= at.size())
    throw ArchiveError(path_ + ": skeleton " + std::to_string(index) + " is not in /skeletons");
  if (at[index + 1] < at[index]) throw ArchiveError(path_ + ": /skeletons/text_offset is not increasing");
  const std::vector<std::uint8_t> bytes = source_->read_range<std::uint8_t>("skeletons/text", at[index], at[index + 1] - at[index]);
  return std::string(bytes.begin(), bytes.end());
}

std::shared_ptr<const Skeleton> ArchiveReader::skeleton(int index) {
  auto it = skeletons_.find(index);
  if (it != skeletons_.end()) return it->second;
  const std::string text = skeleton_text_of(index);
  const std::string name = source_->read_string_at("skeletons/name", index);
  const auto format = source_->read_range<std::int32_t>(column("skeletons", "format"), index, 1)[0];
  const double cm = source_->read_range<double>(column("skeletons", "cm_per_unit"), index, 1)[0];
  const std::string where = path_ + ":/skeletons/text[" + std::to_string(index) + "]";
  std::shared_ptr<Skeleton> s;
  if (format != 0 && format != 1)
    throw ArchiveError(path_ + ":/skeletons/format[" + std::to_string(index) + "]: " + std::to_string(format) +
                       " is neither 0 (ASF) nor 1 (BVH)");
  try {
    if (format == 0) {
      s = std::make_shared<Skeleton>(parse_asf(text, where));
    } else {
      // parse_bvh takes a bad option for a broken contract (ContractViolation): checked first.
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

codec::EncodedMotion ArchiveReader::read_motion(int i) {
  MOCAPZ_EXPECTS(i >= 0 && i < motion_count(), "a motion index of the archive");
  return read_motion(i, {0, frames(i)});
}

codec::EncodedMotion ArchiveReader::read_motion(int i, codec::FrameWindow window) {
  return read_motion(i, window, codec::FixupReading::Records);
}

// Motion i's layout row: its header lines, AMC line order and significant digits.
void ArchiveReader::read_layout(int i, codec::EncodedMotion& m) {
  try {
    // Format 7 stores each distinct layout once (6 for the ×5 database's 500 motions: a
    // one-motion read then inflates their chunk, not 64 KB of the motions' copies).
    const std::uint64_t row = format_version_ >= 7 ? static_cast<std::uint64_t>(layout_rows()[i]) : std::uint64_t(i);
    const nlohmann::json layout = nlohmann::json::parse(source_->read_string_at("motions/layout", row));
    for (const nlohmann::json& line : layout.at("header")) m.header_lines.push_back(text_from_json(line));
    // Each a bone index, checked as JSON: get<int>() would cast 8e101 or 2.5 (UB, truncation).
    const std::int64_t bones = static_cast<std::int64_t>(m.skeleton->bones.size());
    const nlohmann::json& order = layout.at("line_order");
    if (!order.is_array()) throw ArchiveError("line_order is not an array");
    for (const nlohmann::json& v : order) {
      // (An unsigned value past INT64_MAX reads back negative, so it is refused too.)
      if (!v.is_number_integer() || v.get<std::int64_t>() < 0 || v.get<std::int64_t>() >= bones)
        throw ArchiveError("line_order: " + v.dump() + " is not a bone index (0 to " + std::to_string(bones - 1) + ")");
      m.amc_line_order.push_back(static_cast<int>(v.get<std::int64_t>()));
    }
    // Optional: older format-3 archives lack it (their motions are written as exact numbers).
    if (const auto digits = layout.find("significant_digits"); digits != layout.end()) {
      if (!digits->is_number_integer() || digits->get<std::int64_t>() < 1 || digits->get<std::int64_t>() > 17)
        throw ArchiveError("significant_digits: " + digits->dump() + " is not a digit count (1 to 17)");
      m.significant_digits = static_cast<int>(digits->get<std::int64_t>());
    }
  } catch (const nlohmann::json::exception& e) {  // not JSON, or not the layout's shape
    throw ArchiveError(path_ + ": /motions/layout[" + std::to_string(i) + "]: " + e.what());
  } catch (const ArchiveError& e) {
    throw ArchiveError(path_ + ": /motions/layout[" + std::to_string(i) + "]: " + e.what());
  }
}

codec::EncodedMotion ArchiveReader::read_motion(int i, codec::FrameWindow window, codec::FixupReading fixups,
                                                FixupTerms* fixup_terms) {
  MOCAPZ_EXPECTS(i >= 0 && i < motion_count(), "a motion index of the archive");
  MOCAPZ_EXPECTS(window.first >= 0 && window.count >= 0 && window.first + window.count <= frames(i),
                 "a window within the motion");
  const Hdf5Lock lock(hdf5_mutex());
  codec::EncodedMotion m;
  m.name = names_[i];
  m.skeleton = skeleton(skeleton_[i]);
  m.codebook = codebook_[i];
  m.fps = fps_[i];
  m.frame_count = frames_[i];
  m.first_frame_number = first_frame_[i];
  read_layout(i, m);
  const codec::Codebook& cb = codebook(m.codebook);
  if (codec::topology_key(*m.skeleton) != cb.topology)
    throw ArchiveError(path_ + ": motion " + m.name + ": its skeleton does not match its codebook's topology");
  check_decode_memory(i, m, cb);
  // At most one fix-up record per frame read and bone with dofs (within the memory just
  // checked): reserved once, so reading them never copies them to grow (a copy's fresh pages
  // were a tenth of `verify`: docs/PIPELINE.md "Format 6").
  if (format_version_ >= 5 && window.count > 0 && (fixups == codec::FixupReading::Records || format_version_ < 6)) {
    const int segment = codec::kFixupSegmentFrames;
    const int first = window.first / segment * segment;
    const int end = std::min(m.frame_count, (window.first + window.count - 1) / segment * segment + segment);
    const auto moving = std::count_if(m.skeleton->bones.begin(), m.skeleton->bones.end(),
                                      [](const Bone& b) { return !b.dofs.empty(); });
    m.fixups.reserve(static_cast<std::size_t>(end - first) * static_cast<std::size_t>(moving));
  }
  const auto read_stream = [&] {
    const std::vector<std::uint8_t> bytes =
        source_->read_range<std::uint8_t>("motions/stream", stream_offset_[i], stream_offset_[i + 1] - stream_offset_[i]);
    try {
      const bool whole = window.first == 0 && window.count == m.frame_count;
      codec::read_motion_stream(bytes, cb, m, stream_version(format_version_), whole ? nullptr : &window, fixups);
    } catch (const CorruptStreamError& e) {
      throw ArchiveError(path_ + ": motion " + m.name + ": " + e.what());
    }
  };
  // A codebook of one cluster (K = 1, the default) is every one of its motions' cluster: a
  // first read decodes its basis (156 × 1,716 entries for the ×5 archive's BVH, ≈ 1.1 ms) on a
  // side thread while this one reads the motion's stream and, for decode_motion, its fix-ups
  // as terms (docs/PIPELINE.md "The basis beside the stream"). Its bytes are read here first
  // (HDF5 is this thread's). Errors keep their order: the stream's, the basis's, then the
  // decode's and the fix-ups' (decode_motion).
  const codec::ClusterModel* lone = cb.clusters.size() == 1 ? &cb.clusters[0] : nullptr;
  // Worth a side thread (≈ 0.25 ms to start and join here): a basis of ≈ 0.5 ms or more, and
  // a window whose stream and fix-ups take as long (≈ 1.1 µs a frame; 149 frames measured
  // 0.25 ms slower beside, 818 frames 0.46 ms faster before the fix-ups were read beside too).
  constexpr long long kEntriesBeside = 100'000;
  constexpr int kFramesBeside = 256;
  if (format_version_ >= 4 && lone && !lone->loaded() && window.count >= kFramesBeside &&
      static_cast<long long>(lone->components) * dimension_.at(m.codebook) >= kEntriesBeside &&
      codec::parts_outside_tbb(2, 1) == 2) {  // (a second thread may run)
    const std::vector<std::uint8_t> basis = basis_bytes(m.codebook, 0);
    codec::BasisPanels panels;
    run_beside(2, [&](int part) {
      if (part == 1) {
        panels = decode_basis(m.codebook, 0, basis);
        return;
      }
      read_stream();
      if (fixup_terms && !m.coded_fixup_offset.empty() && window.count > 0) try {
          fixup_terms->terms = codec::coded_fixup_terms(settings_, cb, m, window);
        } catch (...) {
          fixup_terms->failure = std::current_exception();
        }
    });
    codebooks_.at(m.codebook)->clusters[0].load_panels(cluster_mean(m.codebook, 0).data(), dimension_.at(m.codebook),
                                                       std::move(panels));
  } else {
    read_stream();
  }
  load_clusters(m.codebook, m.cluster);  // the bases of the clusters this motion uses, only
  return m;
}

Motion ArchiveReader::decode_motion(int i) { return decode_motion(i, {0, frames(i)}); }

Motion ArchiveReader::decode_motion(int i, codec::FrameWindow window) {
  MOCAPZ_EXPECTS(window.first >= 0 && window.count >= 0 && window.first + window.count <= frames(i),
                 "a window within the motion");
  // Format 6: the fix-ups added to the channels as each segment is read (no records kept), or
  // read beside the basis as terms to add.
  FixupTerms fixups;
  const codec::EncodedMotion m = read_motion(i, window, codec::FixupReading::Coded, &fixups);
  // Outside the lock: the clusters this motion uses were loaded by read_motion, and loading
  // others (another thread's read_motion) touches only theirs.
  const codec::Codebook& cb = codebook_of(i);
  Motion out;
  try {
    if (fixups.failure) {  // after the decode's own errors, as when the fix-ups were read after it
      codec::decode_channels(settings_, cb, m, window);
      std::rethrow_exception(fixups.failure);
    }
    out = fixups.terms.empty() ? codec::decode_motion(settings_, cb, m, window)
                               : codec::decode_motion(settings_, cb, m, window, fixups.terms);
  } catch (const CorruptStreamError& e) {
    throw ArchiveError(path_ + ": motion " + m.name + ": cannot decode: " + e.what());
  }
  // Damage the checks above cannot see (e.g. a skeleton scaled to nothing) can still give
  // NaN: reported, never written out as a motion.
  if (codec::count_non_finite(out.values) != 0) throw ArchiveError(path_ + ": motion " + m.name + ": decodes to non-finite values (corrupt?)");
  return out;
}

nlohmann::json ArchiveReader::manifest() {
  const Hdf5Lock lock(hdf5_mutex());
  nlohmann::json manifest;
  const std::uint64_t bytes = source_->length("manifest");
  // A JSON value takes up to ~48 bytes per byte of text (`[[[[...`): bounded before parsing.
  if (bytes > memory_limit_ / 48)
    throw ArchiveError(path_ + ": /manifest: " + std::to_string(bytes) + " bytes of JSON could need more than the memory limit of " +
                       std::to_string(memory_limit_ >> 20) + " MB (--max-memory)");
  try {
    manifest = nlohmann::json::parse(source_->read_text("manifest"));
  } catch (const nlohmann::json::exception& e) {
    throw ArchiveError(path_ + ": /manifest is not valid JSON: " + e.what());
  }
  // `info` reads its fields with value(), which throws type_error on anything but an object.
  if (!manifest.is_object()) throw ArchiveError(path_ + ": /manifest is not a JSON object");
  return manifest;
}

PartSizes ArchiveReader::part_sizes() {
  const Hdf5Lock lock(hdf5_mutex());
  ArchiveSource& f = *source_;
  PartSizes s;
  for (int i = 0; f.exists("codebooks/" + std::to_string(i)); ++i)
    for (const char* d : {"components", "mean_q", "basis_q", "basis_shift", "coefficient_predicted", "basis_stream",
                          "basis_stream_offset"})
      if (f.exists("codebooks/" + std::to_string(i) + "/" + d))  // formats 1–3 or 4
        s.codebooks += f.storage_bytes("codebooks/" + std::to_string(i) + "/" + d);
  s.motion_streams = f.storage_bytes("motions/stream");
  for (const char* d : {"name", "source", "layout"}) s.index += f.storage_bytes(std::string("motions/") + d);
  for (const char* d : {"name", "text"}) s.skeletons += f.storage_bytes(std::string("skeletons/") + d);
  if (format_version_ >= 8) {
    s.index += f.storage_bytes("motions/table");
    s.skeletons += f.storage_bytes("skeletons/table");
  } else {
    for (const char* d : {"stream_offset", "format", "skeleton", "codebook", "frames", "first_frame_number", "fps",
                          "error_rms_cm", "error_p99_cm", "error_max_cm"})
      s.index += f.storage_bytes(std::string("motions/") + d);
    if (format_version_ >= 7) s.index += f.storage_bytes("motions/layout_index");
    for (const char* d : {"text_offset", "format", "cm_per_unit"}) s.skeletons += f.storage_bytes(std::string("skeletons/") + d);
  }
  s.manifest = f.storage_bytes("manifest");
  s.file = f.file_bytes();
  return s;
}

void ArchiveReader::check_all_datasets() {
  const Hdf5Lock lock(hdf5_mutex());
  ArchiveSource& f = *source_;
  f.read_text("manifest");
  f.read_vector<std::uint8_t>("motions/stream");
  for (const char* d : {"error_rms_cm", "error_p99_cm", "error_max_cm"}) f.read_vector<double>(column("motions", d));
  for (const char* d : {"motions/layout", "motions/name", "motions/source", "skeletons/name"}) f.read_all_strings(d);
  if (format_version_ >= 7) {
    try {
      layout_rows();
    } catch (const ArchiveError& e) {
      throw ArchiveError(path_ + ": " + e.what());
    }
  }
  f.read_vector<std::uint8_t>("skeletons/text");
  for (int i = 0; f.exists("codebooks/" + std::to_string(i)); ++i) {
    std::vector<std::int32_t> every(codebook(i).clusters.size());
    for (std::size_t c = 0; c < every.size(); ++c) every[c] = static_cast<std::int32_t>(c);
    load_clusters(i, every);  // every mean and basis, checked
  }
}

}  // namespace mocapz::archive
