#include "pipeline/database_job.hpp"

#include <tbb/flow_graph.h>
#include <tbb/version.h>

#include <Eigen/Core>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <map>
#include <mutex>
#include <optional>
#include <stdexcept>

#include "archive/fingerprint.hpp"
#include "archive/sha256.hpp"
#include "archive/stored_name.hpp"
#include "codec/decoder.hpp"
#include "codec/encoder.hpp"
#include "codec/error_metric.hpp"
#include "codec/markers.hpp"
#include "codec/openblas.hpp"
#include "codec/share.hpp"
#include "mocap/amc.hpp"
#include "mocap/asf.hpp"
#include "mocap/bvh.hpp"
#include "mocap/error.hpp"
#include "mocap/fk.hpp"
#include "mocap/text_reader.hpp"
#include "pipeline/job_config.hpp"
#include "input_exchange.hpp"

namespace fs = std::filesystem;

namespace mocapz::pipeline {
namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

// Markers a skeleton may have (bones + 2 per turning bone): 1,024 is 11x CMU's 89 and keeps
// the codec's D x D covariance (D = 12 x markers at the default 4 Bezier rows) near 1 GB.
constexpr int kMaxMarkers = 1024;

// The ASF of an AMC input; an ASF that cannot be read fails the motion, named.
const SkeletonCache::Entry& skeleton_of(const MotionSource& source, SkeletonCache& asfs) {
  try {
    return asfs.entry(source.skeleton_path);
  } catch (const InputError& e) {
    throw InputError(source.motion_path, 0, 0, std::string("its skeleton cannot be read: ") + e.what());
  }
}

// Stage: one input file → its motion (or the reason it cannot be used).
Parsed parse_source(const MotionSource& source, const LoadSettings& all, SkeletonCache& asfs) {
  Parsed p;
  const LoadSettings load = all.for_input(source.name, source.motion_path);
  try {
    const std::string text = read_file(source.motion_path);
    p.bytes = text.size();
    p.sha256 = archive::sha256_hex(text);
    p.fingerprint = archive::fingerprint(text);
    const SkeletonCache::Entry* asf = source.format == MotionFormat::Amc ? &skeleton_of(source, asfs) : nullptr;
    p.motion = parse_motion(text, source, load, asf ? asf->skeleton : nullptr);
    if (source.format == MotionFormat::Bvh) {
      p.skeleton_text = archive::bvh_hierarchy_text(text);
      p.skeleton_name = fs::path(source.motion_path).stem().string();
      if (load.bvh_auto_unit) {
        const BvhUnitGuess g = guess_bvh_unit(*p.motion->skeleton, p.motion->frame_count ? p.motion->values.data() : nullptr);
        char note[256];
        std::snprintf(note, sizeof note, "unit guessed: %s (rest pose %.4g units = %.4g cm)%s", g.unit, g.extent_units,
                      g.extent_units * g.cm_per_unit,
                      g.sure ? "" : "; unsure: set bvh_cm_per_unit for this input (input_overrides)");
        p.unit = std::string("auto: ") + g.unit;
        p.note = source.motion_path + ": " + note;
      }
    } else {
      p.skeleton_text = asf->text;
      p.skeleton_name = fs::path(source.skeleton_path).stem().string();
    }
    // The codec's PCA holds a D x D covariance per cluster, D = rows per clip x 3 x markers
    // (1,068 for a CMU ASF skeleton): the readers take any hierarchy a file describes (a
    // 100,000-joint BVH parses, in memory linear in its size), but one with thousands of
    // bones would make compress allocate gigabytes. Refused here, before the codec.
    const int markers = codec::MarkerLayout(p.motion->skeleton, 1.0).marker_count();
    if (markers > kMaxMarkers)
      throw InputError(source.motion_path, 0, 0,
                       "its skeleton has " + std::to_string(p.motion->skeleton->bones.size()) + " bones, " +
                           std::to_string(markers) + " markers: more than the " + std::to_string(kMaxMarkers) +
                           " the codec takes (its PCA needs (12 x markers)^2 numbers)");
  } catch (const InputError& e) {
    p.motion.reset();
    p.error = e.what();
  }
  return p;
}

nlohmann::json input_settings_json(const LoadSettings& load) {
  nlohmann::json overrides = nlohmann::json::array();
  for (const InputOverride& o : load.overrides) {
    nlohmann::json j = {{"match", o.match}};
    if (o.amc_fps > 0) j["amc_fps"] = o.amc_fps;
    if (o.bvh_cm_per_unit > 0) j["bvh_cm_per_unit"] = o.bvh_cm_per_unit;
    if (o.bvh_auto_unit == 1) j["bvh_cm_per_unit"] = "auto";
    overrides.push_back(j);
  }
  return {{"amc_fps", load.amc_fps},
          {"bvh_cm_per_unit", load.bvh_auto_unit ? nlohmann::json("auto") : nlohmann::json(load.bvh_cm_per_unit)},
          {"input_overrides", overrides}};
}

nlohmann::json error_json(const codec::ErrorStats& e) {
  return {{"rms_cm", e.rms_cm}, {"p99_cm", e.p99_cm}, {"max_cm", e.max_cm}};
}

using Progress = std::function<void(const JobProgress&)>;

// The inputs as found, less those whose name cannot be stored; every problem is a failure.
Discovery discover_inputs(const JobOptions& options, ParsedInputs& result) {
  Discovery found = discover_motions(options.inputs, options.asf_override);
  // A motion's name becomes a path when the archive is extracted, and readers refuse an
  // archive with a name that could leave the output folder (archive/stored_name.hpp): an
  // input whose name breaks that rule (a file name with a control byte or a backslash, one
  // starting "C:", a component of more than 250 bytes) is not compressed, and says why.
  std::erase_if(found.sources, [&](const MotionSource& s) {
    const std::string why = archive::stored_name_problem(s.name);
    if (!why.empty())
      found.problems.push_back({s.motion_path, "its motion name '" + archive::printable_name(s.name) +
                                                   "' cannot be stored: " + why + " (rename the file)"});
    return !why.empty();
  });
  for (const DiscoveryProblem& p : found.problems) result.failures.push_back({p.path, p.path + ": " + p.message});
  return found;
}

// $TMPDIR, else /tmp (not fs::temp_directory_path: a $TMPDIR that is missing should fail as
// the scratch folder, named, not as an internal error).
std::string default_scratch_folder() {
  const char* folder = std::getenv("TMPDIR");
  return folder && *folder ? folder : "/tmp";
}

// Graph 1: parse every input in parallel (and, when asked, build its clip vectors and drop
// its values); a serial node counts them in. In an MPI job's process only the inputs it owns
// (`owner`), then every process's results to every process (input_exchange.hpp).
void parse_inputs(const Discovery& found, const JobOptions& options, bool build_clips_and_drop_values,
                  codec::ScratchFile* scratch, const Progress& progress, std::vector<Parsed>& parsed,
                  std::vector<codec::ClipBlock>& blocks) {
  const std::size_t n = found.sources.size();
  parsed.assign(n, {});
  blocks.assign(build_clips_and_drop_values ? n : 0, {});
  codec::EncodeShare* share = build_clips_and_drop_values ? options.share : nullptr;
  std::vector<int> owner;
  if (share) {
    check_same_inputs(found, *share);
    owner = parse_owners(found, share->processes());
  }
  SkeletonCache asfs;
  tbb::flow::graph g;
  std::size_t done = 0;
  long long frames = 0;
  tbb::flow::function_node<std::size_t, std::size_t> parse(g, tbb::flow::unlimited, [&](std::size_t i) {
    if (share && owner[i] != share->process()) return i;
    parsed[i] = parse_source(found.sources[i], options.load, asfs);
    if (build_clips_and_drop_values && parsed[i].motion) {
      try {
        blocks[i] = codec::build_clip_block(*parsed[i].motion, options.codec);
        if (scratch) blocks[i].store(*scratch);
        std::vector<double>().swap(parsed[i].motion->values);
      } catch (const FormatLimitError& e) {  // a motion the archive cannot code: this input fails
        parsed[i].motion.reset();
        parsed[i].error = found.sources[i].motion_path + ": " + e.what();
      }
    }
    return i;
  });
  tbb::flow::function_node<std::size_t> gather(g, tbb::flow::serial, [&](std::size_t i) {
    if (parsed[i].motion) frames += parsed[i].motion->frame_count;
    progress({"parse", ++done, n, frames, 0});
  });
  tbb::flow::make_edge(parse, gather);
  for (std::size_t i = 0; i < n; ++i) parse.try_put(i);
  g.wait_for_all();
  if (share) exchange_parsed(parsed, blocks, owner, *share, scratch);
}

// One parsed input into `result` (its manifest entry; if it parsed, its motion, record and
// skeleton, each distinct skeleton text once).
void gather_input(const MotionSource& s, Parsed& p, codec::ClipBlock* block, ParsedInputs& result,
                  std::map<std::pair<std::string, double>, int>& skeleton_of_text) {
  nlohmann::json input = {{"name", s.name}, {"path", s.motion_path}, {"format", format_name(s.format)}, {"bytes", p.bytes}};
  if (!p.sha256.empty()) input["sha256"] = p.sha256;
  if (!p.motion) {
    result.failures.push_back({s.motion_path, p.error});
    input["status"] = "failed";
    input["error"] = p.error;
    result.inputs.push_back(input);
    return;
  }
  // (text, unit): one BVH hierarchy may come in two units.
  auto [it, fresh] = skeleton_of_text.try_emplace({p.skeleton_text, p.motion->skeleton->cm_per_unit},
                                                  static_cast<int>(result.skeletons.size()));
  if (fresh)
    result.skeletons.push_back({p.skeleton_name, p.motion->skeleton->format, p.motion->skeleton->cm_per_unit, p.skeleton_text});
  archive::MotionRecord record;
  record.source_path = s.motion_path;
  record.format = s.format;
  record.skeleton = it->second;
  result.records.push_back(record);
  result.sources.push_back(s);
  result.sha256.push_back(p.sha256);
  result.fingerprints.push_back(p.fingerprint);
  if (block) result.clip_blocks.push_back(std::move(*block));
  input["status"] = "compressed";
  input["frames"] = p.motion->frame_count;
  input["fps"] = p.motion->fps;
  if (s.format == MotionFormat::Bvh) input["cm_per_unit"] = p.motion->skeleton->cm_per_unit;
  if (!p.unit.empty()) input["unit"] = p.unit;
  if (!p.note.empty()) result.notes.push_back(p.note);
  input["skeleton"] = it->second;
  if (s.format == MotionFormat::Amc) input["skeleton_path"] = s.skeleton_path;
  result.inputs.push_back(input);
  result.input_bytes += p.bytes;
  result.frames += p.motion->frame_count;
  result.seconds_of_motion += p.motion->seconds();
  result.motions.push_back({s.name, std::move(*p.motion)});
  p.motion.reset();
}

}  // namespace

ParsedInputs read_inputs(const JobOptions& options, bool build_clips_and_drop_values) {
  ParsedInputs result;
  const Progress progress = [&](const JobProgress& p) {
    if (options.progress) options.progress(p);
  };
  // The encoder's library, opened before any input is read: a machine without it fails the
  // job at once, not after parsing (both callers encode).
  codec::openblas::load();
  auto t = Clock::now();
  const Discovery found = discover_inputs(options, result);
  result.times.discover = since(t);

  t = Clock::now();
  // Made before any input is read: a folder it cannot be made in fails the job at once.
  if (build_clips_and_drop_values && options.memory_mb > 0)
    result.scratch = std::make_shared<codec::ScratchFile>(options.scratch_folder.empty() ? default_scratch_folder()
                                                                                         : options.scratch_folder);
  std::vector<Parsed> parsed;
  std::vector<codec::ClipBlock> blocks;
  parse_inputs(found, options, build_clips_and_drop_values, result.scratch.get(), progress, parsed, blocks);
  result.times.parse = since(t);

  // In input order: the motions to encode, the skeletons, the manifest's inputs.
  result.inputs = nlohmann::json::array();
  std::map<std::pair<std::string, double>, int> skeleton_of_text;
  for (std::size_t i = 0; i < found.sources.size(); ++i)
    gather_input(found.sources[i], parsed[i], build_clips_and_drop_values ? &blocks[i] : nullptr, result, skeleton_of_text);
  for (const DiscoveryProblem& p : found.problems)
    result.inputs.push_back({{"path", p.path}, {"status", "failed"}, {"error", p.path + ": " + p.message}});
  return result;
}

namespace {
// The database-wide stages through `encode`, then the manifest.
// `encode` runs the codec's stages with the report and progress callback it is given.
using EncodeCall = std::function<codec::EncodedDatabase(codec::EncodeReport&, const codec::EncodeProgress&)>;
JobResult encode_with(const ParsedInputs& in, const JobOptions& options, const EncodeCall& encode) {
  JobResult result;
  result.failures = in.failures;
  result.notes = in.notes;
  result.input_bytes = in.input_bytes;
  result.frames = in.frames;
  result.seconds_of_motion = in.seconds_of_motion;
  result.times = in.times;
  archive::ArchiveContents& contents = result.contents;
  contents.skeletons = in.skeletons;
  contents.motions = in.records;
  const std::vector<codec::NamedMotion>& motions = in.motions;
  const nlohmann::json& inputs = in.inputs;

  // The database-wide stages.
  codec::EncodeReport report;
  codec::EncodeProgress encode_progress;
  if (options.progress) {
    options.progress({"model", 0, 0, 0, 0});  // K-means and PCA: reported as begun (no count)
    encode_progress = [&](std::size_t done, long long frames) {
      options.progress({"encode", done, motions.size(), frames, in.frames});
    };
  }
  contents.database = encode(report, encode_progress);
  if (options.share && !options.share->writes()) {
    result.writes = false;
    result.contents = {};
    return result;
  }
  result.times.clips = report.seconds_prepare;
  result.times.kmeans = report.seconds_kmeans;
  result.times.pca = report.seconds_pca;
  result.times.component_choice = report.seconds_component_choice;
  result.times.encode = report.seconds_encode;

  // Errors (docs/METHOD.md §6.1) come from the fix-up stage, which ends on exactly the values the
  // decoder returns (tests/test_archive.cpp checks the archive decodes to them bit for bit).
  nlohmann::json motion_index = nlohmann::json::array();
  for (std::size_t i = 0; i < motions.size(); ++i) {
    contents.motions[i].error = report.motion_error[i];
    const codec::EncodedMotion& m = contents.database.motions[i];
    if (!(report.motion_error[i].max_cm <= options.codec.tolerance_cm)) result.over_tolerance.push_back(m.name);
    motion_index.push_back({{"name", m.name}, {"row", i}, {"frames", m.frame_count}, {"fps", m.fps},
                            {"clips", m.clip_count()}, {"fixups", m.fixup_count()},
                            {"error", error_json(contents.motions[i].error)}});
  }
  result.error = report.total_error.stats();

  nlohmann::json skeletons = nlohmann::json::array();
  for (const archive::SkeletonRecord& s : contents.skeletons)
    skeletons.push_back({{"name", s.name}, {"format", s.format == SkeletonFormat::Asf ? "asf" : "bvh"},
                         {"cm_per_unit", s.cm_per_unit}, {"bytes", s.text.size()}});
  nlohmann::json codebooks = nlohmann::json::array();
  for (std::size_t t = 0; t < contents.database.codebooks.size(); ++t) {
    const codec::Codebook& c = contents.database.codebooks[t];
    std::vector<int> components;
    for (const codec::ClusterModel& m : c.clusters) components.push_back(m.components);
    codebooks.push_back({{"clusters", c.clusters.size()}, {"components", components}, {"dimension", c.dimension()}});
    if (t < report.component_choice.size() && report.component_choice[t].tried) {
      const codec::ComponentChoice& k = report.component_choice[t];
      nlohmann::json models = nlohmann::json::array();
      for (const codec::ModelEstimate& e : k.models)
        models.push_back({{"clusters", e.clusters}, {"components", e.none ? "none" : "fitted"}, {"estimated_bytes", e.bytes}});
      codebooks.back()["component_choice"] = {{"kept", k.none ? "none" : "fitted"},
                                              {"clusters", k.clusters},
                                              {"estimated_bytes_fitted", k.fitted_bytes},
                                              {"estimated_bytes_none", k.none_bytes},
                                              {"models", models},
                                              {"sample_motions", k.sample_motions},
                                              {"sample_frames", k.sample_frames},
                                              {"frames", k.frames}};
    }
  }
  // No timings or dates: the same inputs and settings must give the same archive bytes
  // (compress prints the timings instead).
  contents.manifest = {
      {"format", archive::kFormatName},
      {"format_version", archive::kFormatVersion},
      {"settings", settings_json(options.codec)},
      {"settings_hash", options.codec.hash()},
      {"input_settings", input_settings_json(options.load)},
      {"inputs", inputs},
      {"motions", motion_index},
      {"skeletons", skeletons},
      {"codebooks", codebooks},
      {"totals",
       {{"motions", motions.size()}, {"failed_inputs", result.failures.size()}, {"frames", result.frames},
        {"seconds_of_motion", result.seconds_of_motion}, {"input_bytes", result.input_bytes},
        {"fixups", report.fixup_count}, {"frames_over_tolerance", report.frames_over_tolerance},
        {"error", error_json(result.error)}}},
      {"libraries",
       {{"hdf5", archive::hdf5_library_version()},
        {"onetbb", TBB_VERSION_STRING},
        {"eigen", std::to_string(EIGEN_WORLD_VERSION) + "." + std::to_string(EIGEN_MAJOR_VERSION) + "." +
                      std::to_string(EIGEN_MINOR_VERSION)}}},
  };
  return result;
}

}  // namespace

JobResult encode_inputs(const ParsedInputs& in, const JobOptions& options, const codec::PreparedClips* prepared) {
  return encode_with(in, options, [&](codec::EncodeReport& report, const codec::EncodeProgress& progress) {
    if (prepared) return codec::encode_prepared(in.motions, *prepared, options.codec, &report, {}, progress);
    return codec::encode_prepared(in.motions, codec::prepare_clips(in.motions, options.codec), options.codec, &report, {},
                                  progress);
  });
}

Motion reload_motion(const ParsedInputs& inputs, std::size_t i, const LoadSettings& all) {
  const MotionSource& source = inputs.sources.at(i);
  const Motion& first = inputs.motions.at(i).motion;
  const std::string text = read_file(source.motion_path);
  if (archive::fingerprint(text) != inputs.fingerprints.at(i))
    throw InputError(source.motion_path, 0, 0, "changed while it was being compressed (its contents differ); run again");
  LoadSettings as_first = all.for_input(source.name, source.motion_path);
  as_first.bvh_cm_per_unit = first.skeleton->cm_per_unit;  // as first read (guessed or not)
  as_first.bvh_auto_unit = false;
  Motion m = parse_motion(text, source, as_first, first.skeleton);
  m.skeleton = first.skeleton;  // the same text: the same skeleton, the object the codec holds
  return m;
}

JobResult run_database_job(const JobOptions& options) {
  // The clip vectors are what the database-wide stages need at once; a motion's values are
  // needed again only when it is encoded: dropped as soon as its clips exist, read again then.
  // The clip vectors themselves are freed once every coefficient exists, before fix-ups.
  ParsedInputs inputs = read_inputs(options, true);
  codec::PreparedClips clips =
      codec::assemble_clips(inputs.motions, std::move(inputs.clip_blocks), options.codec, std::move(inputs.scratch));
  return encode_with(inputs, options, [&](codec::EncodeReport& report, const codec::EncodeProgress& progress) {
    return codec::encode_prepared(inputs.motions, std::move(clips), options.codec, &report,
                                  [&](std::size_t i) { return reload_motion(inputs, i, options.load); }, progress,
                                  options.share);
  });
}

}  // namespace mocapz::pipeline
