#include "codec/encoder.hpp"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <mutex>

#include <algorithm>
#include <bit>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "codec/clips.hpp"
#include "codec/decoder.hpp"
#include "codec/share.hpp"
#include "codec/spill.hpp"
#include "codec/streams.hpp"
#include "mocap/error.hpp"
#include "mocap/fk.hpp"
#include "bezier.hpp"
#include "component_choice.hpp"
#include "encode_steps.hpp"
#include "fixups.hpp"
#include "model_fit.hpp"

namespace mocapz::codec {

// Stage 4a: coefficients of one motion's clips (its rows) against its clusters.
void project_clips(const Codebook& codebook, const float* rows, const int* assignment, EncodedMotion& encoded) {
  const int D = codebook.dimension();
  const int clips = encoded.clip_count();
  encoded.coefficients.clear();
  Eigen::VectorXf centred(D), dots;
  for (int c = 0; c < clips; ++c) {
    const ClusterModel& cl = codebook.clusters[assignment[c]];
    // Against the dequantised mean and basis: the decoder's numbers (closed loop). One
    // vectorised transposed matrix-vector product in float, like the decoder's.
    const Eigen::Map<const Eigen::MatrixXf> basis(cl.basis.data(), D, cl.components);
    centred = Eigen::Map<const Eigen::VectorXf>(rows + std::size_t(c) * D, D) - Eigen::Map<const Eigen::VectorXf>(cl.mean.data(), D);
    dots.noalias() = basis.transpose() * centred;
    // Within what the stream codes, also as a change from the previous clip's (entropy.hpp:
    // below 2^23); only a clip far outside its cluster gets here, and the fix-ups mend it.
    constexpr std::int32_t kLimit = (1 << 22) - 1;
    for (int j = 0; j < cl.components; ++j)
      encoded.coefficients.push_back(std::clamp(quantize(dots[j], codebook.coefficient_step_cm), -kLimit, kLimit));
  }
}

// Stream 4's coding choice per component of each cluster: predicted (coded as the change from
// the previous clip's, when that clip has the same cluster) where that is cheaper over the
// whole database, by the length of the codes (Exp-Golomb: 2·bit_width + 1 bits; integers, so
// the choice is the same at any thread count).
void choose_predictions(EncodedDatabase& db, std::size_t t, const std::vector<std::size_t>& members,
                        EncodeShare* share, const std::function<bool(std::size_t)>& owned) {
  std::vector<std::vector<long long>> plain(db.codebooks[t].clusters.size()), change(plain.size());
  for (std::size_t k = 0; k < plain.size(); ++k) {
    plain[k].assign(db.codebooks[t].clusters[k].components, 0);
    change[k] = plain[k];
  }
  for (const std::size_t i : members) {
    if (share && !owned(i)) continue;  // its owner counts it: the sums are added below
    const EncodedMotion& m = db.motions[i];
    std::size_t cursor = 0;
    for (int c = 0; c < m.clip_count(); ++c) {
      const int k = m.cluster[c];
      const int p = db.codebooks[t].clusters[k].components;
      const bool after_same = c > 0 && m.cluster[c - 1] == k;
      for (int j = 0; j < p; ++j) {
        const std::int64_t v = m.coefficients[cursor + j];
        const std::int64_t d = after_same ? v - m.coefficients[cursor - p + j] : v;
        plain[k][j] += 2 * std::bit_width(static_cast<std::uint64_t>(v < 0 ? -v : v)) + 1;
        change[k][j] += 2 * std::bit_width(static_cast<std::uint64_t>(d < 0 ? -d : d)) + 1;
      }
      cursor += p;
    }
  }
  if (share) {  // integers: the same sums in any order
    std::vector<std::uint64_t> sums;
    for (std::size_t k = 0; k < plain.size(); ++k) {
      sums.insert(sums.end(), plain[k].begin(), plain[k].end());
      sums.insert(sums.end(), change[k].begin(), change[k].end());
    }
    share->sum(sums);
    std::size_t at = 0;
    for (std::size_t k = 0; k < plain.size(); ++k) {
      for (long long& v : plain[k]) v = static_cast<long long>(sums[at++]);
      for (long long& v : change[k]) v = static_cast<long long>(sums[at++]);
    }
  }
  for (std::size_t k = 0; k < plain.size(); ++k) {
    ClusterModel& model = db.codebooks[t].clusters[k];
    model.predicted.assign(model.components, 0);
    for (int j = 0; j < model.components; ++j) model.predicted[j] = change[k][j] < plain[k][j] ? 1 : 0;
  }
}

void choose_predictions(EncodedDatabase& db, EncodeShare* share, const std::function<bool(std::size_t)>& owned) {
  std::vector<std::vector<std::size_t>> members(db.codebooks.size());
  for (std::size_t i = 0; i < db.motions.size(); ++i) members[db.motions[i].codebook].push_back(i);
  for (std::size_t t = 0; t < db.codebooks.size(); ++t) choose_predictions(db, t, members[t], share, owned);
}

namespace {
// One pass of fix-ups over every frame at the given refinement; the frames left over.
long long fix_motion(const Motion& motion, const CodecSettings& settings, const std::vector<double>& decoded,
                     EncodedMotion& encoded, int refinement, ErrorAccumulator& error) {
  std::vector<double> values = decoded;
  FixUpFinder finder(*motion.skeleton, settings, &encoded.constants, refinement);
  const ForwardKinematics fk(*motion.skeleton);
  const int channels = motion.channel_count();
  // Both poses of every frame kLanes frames at a time (fk.hpp): a frame's fix-ups change only
  // its own values, so the decoded frames ahead of it are still as decoded.
  FramePoses originals(fk, motion.values.data(), motion.frame_count, channels, false);
  FramePoses decoded_poses(fk, values.data(), motion.frame_count, channels, true);
  encoded.fixups.clear();
  encoded.fixup_refinement = refinement;
  error = {};
  long long over = 0;
  std::vector<double> point_error;
  for (int f = 0; f < motion.frame_count; ++f) {
    const Pose& original = originals.at(f).pose;
    const ForwardKinematics::Placed& placed = decoded_poses.at(f);
    double* frame = values.data() + std::size_t(f) * channels;
    if (settings.fixups == 0) {  // no corrections: only measure
      point_error.resize(placed.pose.position.size());
      for (std::size_t b = 0; b < point_error.size(); ++b)
        point_error[b] = (placed.pose.position[b] - original.position[b]).norm();
      over += *std::max_element(point_error.begin(), point_error.end()) > settings.tolerance_cm;
    } else if (!finder.fix_frame(f, original, placed, frame, encoded.fixups, &point_error, motion.frame(f))) {
      ++over;
    }
    for (std::size_t b = 0; b < point_error.size(); ++b) error.add_error(point_error[b], f, static_cast<int>(b));
  }
  return over;
}

}  // namespace

const Motion& values_of(const std::vector<NamedMotion>& motions, std::size_t i, const MotionReloader& reload,
                        Motion& storage) {
  const Motion& m = motions[i].motion;
  if (!(m.values.empty() && m.frame_count > 0)) return m;
  MOCAPZ_EXPECTS(static_cast<bool>(reload), "a reloader for motions whose values were dropped");
  storage = reload(i);
  return storage;
}

// Stage 4b: decode (the decoder's own code), fix-ups until every joint is within the
// tolerance, and the error achieved.
void correct_motion(const Motion& motion, const Codebook& codebook, const CodecSettings& settings,
                    EncodedMotion& encoded, EncodeReport& report) {
  const std::vector<double> decoded = decode_channels_choosing_branches(settings, codebook, encoded, motion);
  ErrorAccumulator error;
  // Finer fix-up steps only for a motion the plain ones cannot bring within the tolerance.
  long long over = fix_motion(motion, settings, decoded, encoded, 0, error);
  for (int r = 1; over > 0 && settings.fixups != 0 && r <= kMaxFixupRefinement; ++r)
    over = fix_motion(motion, settings, decoded, encoded, r, error);
  report.frames_over_tolerance += over;
  report.fixup_count += static_cast<long long>(encoded.fixups.size());
  report.motion_error.assign(1, error.stats());
  report.total_error = std::move(error);
}

namespace {
// The progress callback's counts, shared by the topologies' encodes (one motion at a time).
struct SharedProgress {
  explicit SharedProgress(const EncodeProgress& r) : report(r) {}
  const EncodeProgress& report;
  std::mutex mutex;
  std::size_t motions = 0;
  long long frames = 0;
  void motion_done(int frame_count) {
    if (!report) return;
    const std::lock_guard lock(mutex);
    report(++motions, frames += frame_count);
  }
};

// Stage 4 for one topology's motions (`members`; the kept model's sample motions come encoded
// from the choice; in a shared encode only those this process owns), with the counts of their
// fix-up symbols for stage 5's priors. Each motion's fix-ups are counted and packed as it
// finishes (streams.hpp), so the whole database's fix-up records are never held at once.
void encode_motions(const std::vector<std::size_t>& members, const std::vector<NamedMotion>& motions,
                    const CodecSettings& settings, const MotionReloader& reload, SharedProgress& progress,
                    std::vector<Encoded>& done, EncodedDatabase& db, std::vector<EncodeReport>& local,
                    const std::shared_ptr<ScratchFile>& scratch, const EncodeShare* share, FixupSymbolCounts& symbols) {
  std::mutex symbols_mutex;
  tbb::parallel_for(std::size_t(0), members.size(), [&](std::size_t m) {
    const std::size_t i = members[m];
    if (share && !share->owns(i)) return;  // another process encodes it (share.hpp)
    EncodedMotion& e = db.motions[i];
    if (done[i].ready) {  // encoded by the choice of components, with the same codebook
      e = std::move(done[i].motion);
      local[i] = std::move(done[i].report);
    } else {
      Motion reloaded;
      correct_motion(values_of(motions, i, reload, reloaded), db.codebooks[e.codebook], settings, e, local[i]);
    }
    if (settings.fixups) {
      const FixupSymbolCounts counts = count_fixup_symbols(e);
      const std::lock_guard lock(symbols_mutex);
      symbols.add(counts);  // integer sums: the same in any order
    }
    pack_fixups(e);
    if (scratch) spill_arrays(e, scratch);
    progress.motion_done(e.frame_count);
  });
}

// Stage 4 for topology t, from its fitted candidates: the model kept by bytes, coefficients,
// predictions, fix-ups. With `release`, its clip vectors are freed as soon as every
// coefficient exists (before the fix-up stage, the other big consumer of memory).
void encode_topology(std::size_t t, ModelCandidates& candidates, const std::vector<std::size_t>& members,
                     const std::vector<NamedMotion>& motions, const PreparedClips& prepared,
                     std::vector<ClipMatrix>* release, const CodecSettings& settings, const MotionReloader& reload,
                     SharedProgress& progress, EncodedDatabase& db, ComponentChoice& choice, std::vector<Encoded>& done,
                     std::vector<EncodeReport>& local, EncodeShare* share, FixupSymbolCounts& symbols,
                     StageSeconds& seconds) {
  const ClipMatrix& matrix = prepared.matrices[t];
  auto start = std::chrono::steady_clock::now();
  std::vector<int> assignment;
  choice = choose_model_by_bytes(t, members, db, candidates, assignment, matrix, prepared.first_row, motions, settings,
                                 reload, done, share);
  seconds.choice = seconds_since(start);
  start = std::chrono::steady_clock::now();
  const ClipRows rows = matrix.view();
  tbb::enumerable_thread_specific<std::vector<float>> scratch;
  tbb::parallel_for(std::size_t(0), members.size(), [&](std::size_t m) {
    const std::size_t i = members[m];
    if (share && !share->owns(i)) return;  // its owner projects it (and sends it to the writer)
    EncodedMotion& e = db.motions[i];
    const int* a = assignment.data() + prepared.first_row[i];
    e.cluster.assign(a, a + e.cluster.size());
    project_clips(db.codebooks[t], rows.rows(prepared.first_row[i], e.cluster.size(), scratch.local()), a, e);
  });
  if (release) {
    std::vector<float>().swap((*release)[t].rows);
    (*release)[t].stored = {};
  }
  choose_predictions(db, t, members, share, [&](std::size_t i) { return share->owns(i); });
  encode_motions(members, motions, settings, reload, progress, done, db, local, prepared.scratch, share, symbols);
  seconds.encode = seconds_since(start);
}

// Stages 2–4, every topology's on its own and all at once (a topology's PCA can be long while
// another's choice and fix-ups fill the other cores); results are by topology and by motion,
// so the same at any thread count.
EncodedDatabase encode_stages(const std::vector<NamedMotion>& motions, const PreparedClips& prepared,
                              std::vector<ClipMatrix>* release, const CodecSettings& settings, EncodeReport* report_out,
                              const MotionReloader& reload, const EncodeProgress& progress, EncodeShare* share) {
  if (clip_settings_key(prepared.database.settings) != clip_settings_key(settings) ||
      prepared.database.motions.size() != motions.size())
    contract_violated(__func__, "clips prepared for these settings and motions");
  EncodeReport report;
  report.seconds_prepare = prepared.seconds;
  EncodedDatabase db = prepared.database;  // anchors and shells; the rest is this point's
  db.settings = settings;
  for (Codebook& cb : db.codebooks) {
    cb.mean_step_cm = settings.mean_step_cm;
    cb.basis_bits = settings.basis_bits;
  }
  const std::size_t T = db.codebooks.size();
  std::vector<std::vector<std::size_t>> members(T);
  for (std::size_t i = 0; i < db.motions.size(); ++i) members[db.motions[i].codebook].push_back(i);
  std::vector<Encoded> done(motions.size());
  std::vector<EncodeReport> local(motions.size());
  std::vector<StageSeconds> seconds(T);
  std::vector<FixupSymbolCounts> symbols(T);
  if (share) {
    std::vector<int> frames, topology;
    for (const EncodedMotion& m : db.motions) {
      frames.push_back(m.frame_count);
      topology.push_back(m.codebook);
    }
    share->split(frames, topology);
  }
  report.component_choice.resize(T);
  SharedProgress shared(progress);
  if (progress) progress(0, 0);
  // With the clips in a scratch file (a memory bound), the models are fitted one at a time
  // before any encoding; otherwise a topology's fits overlap another's encoding.
  const bool bounded = prepared.in_scratch();
  std::vector<ModelCandidates> candidates(T);
  if (bounded) {
    for (std::size_t t = 0; t < T; ++t) candidates[t] = fit_candidates(t, prepared, settings, db, true, share, seconds[t]);
    release_free_memory();
  }
  const auto encode = [&](std::size_t t) {
    if (!bounded) candidates[t] = fit_candidates(t, prepared, settings, db, false, share, seconds[t]);
    encode_topology(t, candidates[t], members[t], motions, prepared, release, settings, reload, shared, db,
                    report.component_choice[t], done, local, share, symbols[t], seconds[t]);
  };
  if (share) {
    for (std::size_t t = 0; t < T; ++t) encode(t);  // collective steps inside: in one order, on this thread
  } else {
    tbb::parallel_for(std::size_t(0), T, encode);
  }
  // Stage 5: each topology's fix-up priors from all its motions' fix-ups.
  if (share) share->sum_counts(symbols);
  for (std::size_t t = 0; t < T; ++t)
    db.codebooks[t].fixup_priors = symbols[t].counts.empty()
                                       ? std::vector<std::uint16_t>()
                                       : fixup_priors_from(*db.codebooks[t].reference, symbols[t]);
  if (share) {
    gather_encoded(*share, db, local, prepared.scratch);
    if (!share->writes()) return db;  // its motions are the writer's now; nothing to report
  }
  // Each stage's time: the longest topology's (the topologies' stages overlap), or in a
  // shared encode (one topology after the other) their sum.
  const auto add = [&](double& total, double topology) { total = share ? total + topology : std::max(total, topology); };
  for (const StageSeconds& s : seconds) {
    add(report.seconds_kmeans, s.kmeans);
    add(report.seconds_pca, s.pca);
    add(report.seconds_component_choice, s.choice);
    add(report.seconds_encode, s.encode);
  }
  for (const Codebook& cb : db.codebooks)
    for (const ClusterModel& m : cb.clusters) report.components.push_back(m.components);
  for (const EncodeReport& r : local) {
    report.motion_error.push_back(r.motion_error.at(0));
    report.total_error.merge(r.total_error);  // in input order: the same sums at any thread count
    report.frames_over_tolerance += r.frames_over_tolerance;
    report.motions_over_tolerance += r.frames_over_tolerance > 0 ? 1 : 0;
    report.fixup_count += r.fixup_count;
  }
  if (report_out) *report_out = report;
  return db;
}

}  // namespace

EncodedDatabase encode_prepared(const std::vector<NamedMotion>& motions, const PreparedClips& prepared,
                                const CodecSettings& settings, EncodeReport* report, const MotionReloader& reload,
                                const EncodeProgress& progress, EncodeShare* share) {
  return encode_stages(motions, prepared, nullptr, settings, report, reload, progress, share);
}

EncodedDatabase encode_prepared(const std::vector<NamedMotion>& motions, PreparedClips&& prepared,
                                const CodecSettings& settings, EncodeReport* report, const MotionReloader& reload,
                                const EncodeProgress& progress, EncodeShare* share) {
  return encode_stages(motions, prepared, &prepared.matrices, settings, report, reload, progress, share);
}

EncodedDatabase encode_database(const std::vector<NamedMotion>& motions, const CodecSettings& settings,
                                EncodeReport* report) {
  return encode_prepared(motions, prepare_clips(motions, settings), settings, report);
}

}  // namespace mocapz::codec
