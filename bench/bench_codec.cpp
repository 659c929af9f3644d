// The codec on whole folders (issue 3's table): encode every motion of each folder as one
// database, write the entropy-coded streams, read them back, decode, and measure the error
// as DESIGN.md §4 (FK on the subject's own skeleton). Prints a Markdown table.
//   bench_codec [--set key=value]... FOLDER...
#include <tbb/parallel_for.h>

#include <chrono>
#include <cstdlib>
#include <map>
#include <cstdio>
#include <filesystem>
#include <set>
#include <string>
#include <vector>
#include <zlib.h>

#include "codec/decoder.hpp"
#include "codec/encoder.hpp"
#include "codec/error_metric.hpp"
#include "codec/streams.hpp"
#include "mocap/asf.hpp"
#include "mocap/bvh.hpp"
#include "mocap/motion_io.hpp"

using namespace mocapz;
using namespace mocapz::codec;
using Clock = std::chrono::steady_clock;

namespace {
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

struct Row {
  std::string folder;
  int motions = 0;
  double seconds_of_motion = 0, input_bytes = 0;
  std::size_t codebook = 0, clips = 0, fixups = 0, skeletons = 0;
  long long fixup_count = 0, frames_over = 0;
  std::vector<int> components;
  ErrorStats error;
  double load_s = 0, encode_s = 0, decode_s = 0;
};

Row run_folder(const std::string& folder, const CodecSettings& settings) {
  Row row;
  row.folder = folder;
  const Discovery found = discover_motions({folder});
  for (const DiscoveryProblem& p : found.problems) std::fprintf(stderr, "skipped %s: %s\n", p.path.c_str(), p.message.c_str());
  auto t = Clock::now();
  std::vector<NamedMotion> motions(found.sources.size());
  SkeletonCache cache;
  tbb::parallel_for(std::size_t(0), motions.size(), [&](std::size_t i) {
    motions[i] = {found.sources[i].name, load_motion(found.sources[i], {}, cache)};
  });
  row.load_s = since(t);
  std::set<std::string> skeletons;  // by text: 64 BVH files with one hierarchy store it once
  for (std::size_t i = 0; i < motions.size(); ++i) {
    row.input_bytes += static_cast<double>(std::filesystem::file_size(found.sources[i].motion_path));
    row.seconds_of_motion += motions[i].motion.seconds();
    const Skeleton* s = motions[i].motion.skeleton.get();
    {
      // The archive keeps each distinct skeleton text (ASF; for BVH its hierarchy) deflated
      // (zlib level 9): count those bytes.
      std::string text;
      if (s->format == SkeletonFormat::Asf) {
        text = write_asf(*s);
      } else {
        Motion header = motions[i].motion;
        header.frame_count = 0;
        header.values.clear();
        text = write_bvh(header);
      }
      if (!skeletons.insert(text).second) continue;
      uLongf size = compressBound(text.size());
      std::vector<Bytef> packed(size);
      compress2(packed.data(), &size, reinterpret_cast<const Bytef*>(text.data()), text.size(), 9);
      row.skeletons += size;
    }
  }
  row.motions = static_cast<int>(motions.size());

  t = Clock::now();
  EncodeReport report;
  const EncodedDatabase db = encode_database(motions, settings, &report);
  row.encode_s = since(t);
  row.fixup_count = report.fixup_count;
  row.frames_over = report.frames_over_tolerance;
  row.components = report.components;

  // Through the bytes: what is decoded is what was written.
  std::vector<Codebook> codebooks = db.codebooks;
  for (std::size_t c = 0; c < codebooks.size(); ++c) {
    const std::vector<std::uint8_t> bytes = write_codebook_stream(db.codebooks[c]);
    row.codebook += bytes.size();
    read_codebook_stream(bytes, static_cast<int>(db.codebooks[c].clusters.size()), codebooks[c]);
  }
  std::vector<EncodedMotion> read_back(db.motions.size());
  for (std::size_t i = 0; i < db.motions.size(); ++i) {
    const std::vector<std::uint8_t> bytes = write_motion_stream(db.motions[i], db.codebooks[db.motions[i].codebook]);
    const std::size_t fix = fixup_stream_bytes(db.motions[i]);
    row.fixups += fix;
    row.clips += bytes.size() - std::min(bytes.size(), fix);
    EncodedMotion m = db.motions[i];
    read_motion_stream(bytes, codebooks[m.codebook], m);
    read_back[i] = std::move(m);
  }
  t = Clock::now();
  std::vector<Motion> decoded(motions.size());
  tbb::parallel_for(std::size_t(0), motions.size(), [&](std::size_t i) {
    decoded[i] = decode_motion(settings, codebooks[read_back[i].codebook], read_back[i]);
  });
  row.decode_s = since(t);
  ErrorAccumulator total;
  for (std::size_t i = 0; i < motions.size(); ++i) {
    ErrorAccumulator one;
    one.add_motion(motions[i].motion, decoded[i]);
    const ErrorStats s = one.stats();
    if (s.max_cm > settings.tolerance_cm)
      std::fprintf(stderr, "over tolerance: %s max %.3f cm (frame %d, bone %s)\n", motions[i].name.c_str(), s.max_cm,
                   s.worst_frame, motions[i].motion.skeleton->bones[s.worst_bone].name.c_str());
    total.merge(one);
  }
  row.error = total.stats();
  if (std::getenv("MOCAPZ_FIXUP_STATS")) {
    std::map<std::string, long> by_bone;
    for (const EncodedMotion& m : db.motions)
      for (const FixUp& f : m.fixups) by_bone[m.skeleton->bones[f.bone].name]++;
    for (const auto& [name, n] : by_bone) std::fprintf(stderr, "  fix-ups %-12s %ld\n", name.c_str(), n);
  }
  return row;
}
}  // namespace

int main(int argc, char** argv) {
  CodecSettings settings;
  std::vector<std::string> folders;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--set" && i + 1 < argc) {
      const std::string kv = argv[++i];
      const auto eq = kv.find('=');
      const std::string err = eq == std::string::npos ? "expected key=value" : settings.set(kv.substr(0, eq), kv.substr(eq + 1));
      if (!err.empty()) {
        std::fprintf(stderr, "bench_codec: --set %s: %s\n", kv.c_str(), err.c_str());
        return 2;
      }
    } else {
      folders.push_back(a);
    }
  }
  if (const std::string err = settings.validate(); !err.empty()) {
    std::fprintf(stderr, "bench_codec: %s\n", err.c_str());
    return 2;
  }
  if (folders.empty()) folders = {"../shared/data/cmu", "../shared/data/cmu-bvh"};
  std::printf("settings: clip_frames=%d clusters=%d tolerance_cm=%g pca_rms_fraction=%g coefficient_step_fraction=%g\n\n",
              settings.clip_frames, settings.clusters, settings.tolerance_cm, settings.pca_rms_fraction,
              settings.coefficient_step_fraction);
  std::printf("| input | motions | seconds | input MB | coded bytes | codebook | clips | fix-ups | skeletons (deflated) | ratio vs text | bytes/s of motion | RMS cm | p99 cm | max cm | encode s | decode s |\n");
  std::printf("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
  for (const std::string& folder : folders) {
    const Row r = run_folder(folder, settings);
    const double coded = static_cast<double>(r.codebook + r.clips + r.fixups + r.skeletons);
    std::printf("| %s | %d | %.1f | %.2f | %.0f | %zu | %zu | %zu (%lld) | %zu | %.1f:1 | %.0f | %.3f | %.3f | %.3f | %.2f | %.2f |\n",
                r.folder.c_str(), r.motions, r.seconds_of_motion, r.input_bytes / 1e6, coded, r.codebook, r.clips,
                r.fixups, r.fixup_count, r.skeletons, r.input_bytes / coded, coded / r.seconds_of_motion, r.error.rms_cm,
                r.error.p99_cm, r.error.max_cm, r.encode_s, r.decode_s);
    std::fprintf(stderr, "%s: components per cluster:", r.folder.c_str());
    for (int p : r.components) std::fprintf(stderr, " %d", p);
    std::fprintf(stderr, "; frames over tolerance after fix-ups: %lld; load %.2f s\n", r.frames_over, r.load_s);
  }
  return 0;
}
