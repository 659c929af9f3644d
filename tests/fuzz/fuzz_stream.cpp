// Fuzz target for one motion's entropy-coded stream (src/codec/streams, entropy) and the
// decoder behind it, without HDF5: the cheap companion of fuzz_archive (see
// docs/RELIABILITY.md, "Fuzzing"). At start it opens the seed archive
// (tests/fuzz/seed_archive.mcz.h5) and takes each motion's skeleton, index row and codebook;
// each input is then
//   byte 0:     which motion of the seed (bits 0-5); bit 6 set: read as the latest stream
//               version (format 5's segments; the seed's codebook has no fix-up priors, so
//               even odds), else as the seed's; bit 7 set: its own frame count, else
//   bytes 1-2:  the frame count, 1 + (little-endian value mod 160): up to 3 of the
//               decoder's 64-frame runs (two joins) and 14 clips of 12 (longer motions
//               only cost time: the decode is most of each input's);
//   the rest:   the motion's stream bytes,
// decoded as ArchiveReader::read_motion and decode_motion do (codec::read_motion_stream, then
// codec::decode_motion with the archive's settings and that codebook).
// Properties, for any input:
//  1. read_motion_stream returns or throws CorruptStreamError (what the reader reports as a
//     corrupt archive); no crash, hang, UB, leak or allocation that the bytes do not back;
//  2. what it returns is consistent: one cluster id in range and one anchor per clip of the
//     frame count, as many coefficients as the clusters' components, fix-ups in frame and
//     bone order on bones with dofs, one value per dof;
//  3. the records written again (write_motion_stream, the latest version) read back to the
//     same records (the decoder accepts exactly the integers the encoder writes, |v| < 2^23);
//  4. decode_motion of what read_motion_stream accepted does not throw, and gives frames x
//     channels values; when they are finite (ArchiveReader rejects others) the motion's
//     writer (write_amc or write_bvh) accepts it.
// At start, as a check of this setup, each seed motion's own bytes decode here to exactly
// what ArchiveReader::decode_motion gives.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include <tbb/global_control.h>

#include "archive/archive.hpp"
#include "archive/hdf5.hpp"
#include "codec/clips.hpp"
#include "codec/decoder.hpp"
#include "codec/basis_coding.hpp"
#include "codec/streams.hpp"
#include "fuzz_support.hpp"
#include "mocap/amc.hpp"
#include "mocap/bvh.hpp"
#include "mocap/error.hpp"

#ifndef MOCAPZ_FUZZ_SEED_ARCHIVE
#define MOCAPZ_FUZZ_SEED_ARCHIVE "tests/fuzz/seed_archive.mcz.h5"
#endif

using namespace mocapz_fuzz;
namespace archive = mocapz::archive;
namespace codec = mocapz::codec;

namespace {

struct SeedMotion {
  codec::EncodedMotion templ;  // skeleton, codebook id, fps, frames, layout; no records
  std::shared_ptr<codec::Codebook> codebook;
  std::vector<std::uint8_t> stream;
};

struct Seed {
  codec::CodecSettings settings;
  std::vector<SeedMotion> motions;
};

// The codebook as ArchiveReader::codebook reads it (the seed is valid: no checks needed).
std::shared_ptr<codec::Codebook> load_codebook(hid_t file, int index, std::shared_ptr<const mocapz::Skeleton> reference) {
  archive::Handle g = archive::open_group(file, "codebooks/" + std::to_string(index));
  auto cb = std::make_shared<codec::Codebook>();
  cb->topology = archive::get_string_attribute(g.get(), "topology");
  cb->reference = std::move(reference);
  cb->clip_frames = static_cast<int>(archive::get_integer_attribute(g.get(), "clip_frames"));
  cb->bezier = archive::get_integer_attribute(g.get(), "bezier") != 0;
  cb->marker_offset_cm = archive::get_double_attribute(g.get(), "marker_offset_cm");
  cb->mean_step_cm = archive::get_double_attribute(g.get(), "mean_step_cm");
  cb->basis_bits = static_cast<int>(archive::get_integer_attribute(g.get(), "basis_bits"));
  cb->coefficient_step_cm = archive::get_double_attribute(g.get(), "coefficient_step_cm");
  const auto components = archive::read_vector<std::int32_t>(g.get(), "components");
  const auto mean = archive::read_vector<std::int32_t>(g.get(), "mean_q");
  const std::size_t D = static_cast<std::size_t>(cb->dimension());
  // Format 4: per component its shift and prediction flag, each cluster's basis coded
  // (codec/basis_coding.hpp); formats 1–3: basis_q as it is.
  const bool coded = H5Lexists(g.get(), "basis_stream", H5P_DEFAULT) > 0;
  const auto basis = coded ? std::vector<std::int16_t>() : archive::read_vector<std::int16_t>(g.get(), "basis_q");
  const auto shifts = coded ? archive::read_vector<std::uint8_t>(g.get(), "basis_shift") : std::vector<std::uint8_t>();
  const auto predicted = coded ? archive::read_vector<std::uint8_t>(g.get(), "coefficient_predicted") : std::vector<std::uint8_t>();
  const auto stream = coded ? archive::read_vector<std::uint8_t>(g.get(), "basis_stream") : std::vector<std::uint8_t>();
  const auto offsets = coded ? archive::read_vector<std::uint64_t>(g.get(), "basis_stream_offset") : std::vector<std::uint64_t>();
  std::size_t at = 0, first = 0;
  for (std::size_t c = 0; c < components.size(); ++c) {
    codec::ClusterModel m;
    m.components = components[c];
    m.mean_q.assign(mean.begin() + c * D, mean.begin() + (c + 1) * D);
    if (coded) {
      m.basis_shift.assign(shifts.begin() + first, shifts.begin() + first + m.components);
      m.predicted.assign(predicted.begin() + first, predicted.begin() + first + m.components);
      first += m.components;
      const std::vector<std::int16_t> b =
          codec::read_basis_stream(stream.data() + offsets[c], offsets[c + 1] - offsets[c], m.components,
                                   static_cast<int>(D), cb->rows_per_clip(), m.basis_shift.data(), cb->basis_bits,
                                   codec::basis_streams(archive::get_integer_attribute(file, "format_version")));
      m.basis_q.assign(b.begin(), b.end());
    } else {
      m.basis_q.assign(basis.begin() + at, basis.begin() + at + std::size_t(m.components) * D);
      at += std::size_t(m.components) * D;
    }
    m.dequantize(cb->mean_step_cm, cb->basis_bits);
    cb->clusters.push_back(std::move(m));
  }
  return cb;
}

const Seed& seed() {
  static const Seed s = [] {
    Seed s;
    const char* env = std::getenv("MOCAPZ_FUZZ_ARCHIVE_SEED");
    const std::string path = env && *env ? env : MOCAPZ_FUZZ_SEED_ARCHIVE;
    try {
      archive::ArchiveReader reader(path);
      s.settings = reader.settings();
      archive::Handle file = archive::open_file(path);
      archive::Handle motions = archive::open_group(file.get(), "motions");
      const auto offsets = archive::read_vector<std::uint64_t>(motions.get(), "stream_offset");
      for (int i = 0; i < reader.motion_count(); ++i) {
        SeedMotion sm;
        sm.templ = reader.read_motion(i);
        // Its reference skeleton only fixes the marker count: the motion's own has the same.
        sm.codebook = load_codebook(file.get(), sm.templ.codebook, sm.templ.skeleton);
        sm.stream = archive::read_range<std::uint8_t>(motions.get(), "stream", offsets[i], offsets[i + 1] - offsets[i]);
        // The setup check: this codebook and these bytes decode to what the reader decodes.
        codec::EncodedMotion m = sm.templ;
        codec::read_motion_stream(sm.stream, *sm.codebook, m, sm.templ.stream_version);
        const mocapz::Motion mine = codec::decode_motion(s.settings, *sm.codebook, m);
        const mocapz::Motion theirs = reader.decode_motion(i);
        FUZZ_CHECK(mine.values.size() == theirs.values.size(), "setup: seed motion decodes to another size");
        for (std::size_t k = 0; k < mine.values.size(); ++k)
          FUZZ_CHECK_SAME(mine.values[k], theirs.values[k], "setup: seed motion " + std::to_string(i) + " value");
        sm.templ.cluster.clear();
        sm.templ.anchor_q.clear();
        sm.templ.coefficients.clear();
        sm.templ.fixups.clear();
        s.motions.push_back(std::move(sm));
      }
    } catch (const std::exception& e) {
      std::fprintf(stderr, "fuzz_stream: cannot use the seed archive %s: %s (set MOCAPZ_FUZZ_ARCHIVE_SEED)\n", path.c_str(),
                   e.what());
      std::exit(1);
    }
    if (s.motions.empty()) {
      std::fprintf(stderr, "fuzz_stream: the seed archive has no motions\n");
      std::exit(1);
    }
    return s;
  }();
  return s;
}

bool same_records(const codec::EncodedMotion& a, const codec::EncodedMotion& b) {
  if (a.cluster != b.cluster || a.anchor_q != b.anchor_q || a.coefficients != b.coefficients ||
      a.fixups.size() != b.fixups.size() || a.run_branches.size() != b.run_branches.size())
    return false;
  for (std::size_t i = 0; i < a.run_branches.size(); ++i) {
    const mocapz::EulerContinuation &x = a.run_branches[i], &y = b.run_branches[i];
    if (x.flip != y.flip || x.turns[0] != y.turns[0] || x.turns[1] != y.turns[1] || x.turns[2] != y.turns[2]) return false;
  }
  for (std::size_t i = 0; i < a.fixups.size(); ++i)
    if (a.fixups[i].frame != b.fixups[i].frame || a.fixups[i].bone != b.fixups[i].bone || a.fixups[i].delta != b.fixups[i].delta)
      return false;
  return true;
}

void check_records(const codec::EncodedMotion& m, const codec::Codebook& cb) {
  const int clips = codec::clip_count(m.frame_count, cb.clip_frames);
  FUZZ_CHECK(m.clip_count() == clips, "clip count " + std::to_string(m.clip_count()) + " for " +
                                          std::to_string(m.frame_count) + " frames");
  FUZZ_CHECK(m.anchor_q.size() == 3 * std::size_t(clips), "anchor count");
  std::size_t components = 0;
  for (std::int32_t c : m.cluster) {
    FUZZ_CHECK(c >= 0 && static_cast<std::size_t>(c) < cb.clusters.size(), "cluster id out of range");
    components += static_cast<std::size_t>(cb.clusters[c].components);
  }
  FUZZ_CHECK(m.coefficients.size() == components, "coefficient count");
  const auto& bones = m.skeleton->bones;
  for (std::size_t i = 0; i < m.fixups.size(); ++i) {
    const codec::FixUp& f = m.fixups[i];
    FUZZ_CHECK(f.frame >= 0 && f.frame < m.frame_count, "fix-up frame out of range");
    FUZZ_CHECK(f.bone >= 0 && static_cast<std::size_t>(f.bone) < bones.size(), "fix-up bone out of range");
    FUZZ_CHECK(!bones[f.bone].dofs.empty() && f.delta.size() == bones[f.bone].dofs.size(), "fix-up values per dof");
    if (i > 0)
      FUZZ_CHECK(m.fixups[i - 1].frame < f.frame || (m.fixups[i - 1].frame == f.frame && m.fixups[i - 1].bone < f.bone),
                 "fix-ups not in frame and bone order");
  }
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  // One thread: a fuzzing process is one core's work (the decoder's parallel loops would
  // otherwise wake a worker per core for each small input); results do not depend on it.
  static tbb::global_control one_thread(tbb::global_control::max_allowed_parallelism, 1);
  archive::quiet_hdf5_errors();
  seed();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const Seed& s = seed();
  const SeedMotion& sm = s.motions[(data[0] & 0x3f) % s.motions.size()];
  const int version = (data[0] & 0x40) ? codec::kLatestStreamVersion : sm.templ.stream_version;
  codec::EncodedMotion m = sm.templ;
  std::size_t at = 1;
  if (!(data[0] & 0x80)) {
    const unsigned v = (size > 1 ? data[1] : 0) | (size > 2 ? data[2] << 8 : 0);
    m.frame_count = 1 + static_cast<int>(v % 160);
    at = 3;
  }
  const std::vector<std::uint8_t> bytes(data + std::min(at, size), data + size);
  const codec::Codebook& cb = *sm.codebook;
  try {
    codec::read_motion_stream(bytes, cb, m, version);
  } catch (const mocapz::CorruptStreamError& e) {
    note("rejected", e.what());
    return 0;
  }
  check_records(m, cb);

  std::vector<std::uint8_t> rewritten;
  try {
    codec::EncodedMotion latest = m;  // the records as the encoder writes them today
    latest.stream_version = codec::kLatestStreamVersion;
    rewritten = codec::write_motion_stream(latest, cb);
  } catch (const mocapz::ContractViolation& e) {
    fail(std::string("the decoder accepted a value the encoder cannot write: ") + e.what());
  }
  codec::EncodedMotion again = sm.templ;
  again.frame_count = m.frame_count;
  codec::read_motion_stream(rewritten, cb, again);
  FUZZ_CHECK(same_records(m, again), "records written again read back different");

  mocapz::Motion motion;
  try {
    motion = codec::decode_motion(s.settings, cb, m);
  } catch (const std::exception& e) {
    fail(std::string("decode_motion throws on records read_motion_stream accepted: ") + e.what());
  }
  FUZZ_CHECK(motion.frame_count == m.frame_count &&
                 motion.values.size() == std::size_t(m.frame_count) * std::size_t(motion.channel_count()),
             "decoded values are not frames x channels");
  if (!std::all_of(motion.values.begin(), motion.values.end(), [](double v) { return std::isfinite(v); })) {
    note("decoded", "non-finite values (the archive reader reports these as corrupt)");
    return 0;
  }
  try {
    const std::string text =
        motion.skeleton->format == mocapz::SkeletonFormat::Asf ? mocapz::write_amc(motion) : mocapz::write_bvh(motion);
    FUZZ_CHECK(!text.empty(), "empty output");
  } catch (const std::exception& e) {  // FormatLimitError or ContractViolation: both a failure here
    fail(std::string("the writer refuses the decoded motion: ") + e.what());
  }
  note("decoded", "ok");
  return 0;
}
