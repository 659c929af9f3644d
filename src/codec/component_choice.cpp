#include "component_choice.hpp"

#include <tbb/parallel_for.h>

#include "codec/basis_coding.hpp"
#include "codec/streams.hpp"
#include "mocap/error.hpp"
#include "encode_steps.hpp"

namespace mocapz::codec {
namespace {

// About one frame in this many of each topology is encoded per candidate.
constexpr long long kSampleEvery = 8;

// Codebook t's sample: in input order, a motion joins while the sample holds less than
// 1/kSampleEvery of the frames seen so far (so the first always does, and the sample is
// spread over the whole set rather than its first subjects).
std::vector<std::size_t> sample_of(const EncodedDatabase& db, int t, long long& frames, long long& sample_frames) {
  std::vector<std::size_t> sample;
  frames = sample_frames = 0;
  for (std::size_t i = 0; i < db.motions.size(); ++i) {
    if (db.motions[i].codebook != t) continue;
    frames += db.motions[i].frame_count;
    if (sample_frames * kSampleEvery < frames) {
      sample.push_back(i);
      sample_frames += db.motions[i].frame_count;
    }
  }
  return sample;
}

Codebook without_components(const Codebook& fitted) {
  Codebook none = fitted;
  for (ClusterModel& m : none.clusters) {
    m.components = 0;
    m.basis_q.clear();
    m.basis_shift.clear();
    m.predicted.clear();
    m.dequantize(none.mean_step_cm, none.basis_bits);
  }
  return none;
}

long long basis_bytes(const Codebook& cb) {
  long long bytes = 0;
  const int D = cb.dimension();
  for (const ClusterModel& m : cb.clusters) bytes += static_cast<long long>(write_basis_stream(m, D, cb.rows_per_clip()).size());
  return bytes;
}

// The stream bytes of `sample` (with their original values, `originals`) under `codebook`,
// encoded as encode_stages does: coefficients, predictions chosen over the sample, fix-ups.
long long sample_stream_bytes(const Codebook& codebook, const EncodedDatabase& db, const std::vector<std::size_t>& sample,
                              const std::vector<const Motion*>& originals, const ClipMatrix& matrix,
                              const std::vector<int>& assignment, const std::vector<std::size_t>& first_row,
                              const CodecSettings& settings) {
  EncodedDatabase trial;
  trial.settings = settings;
  trial.codebooks = {codebook};
  trial.motions.resize(sample.size());
  for (std::size_t s = 0; s < sample.size(); ++s) {
    EncodedMotion& e = trial.motions[s];
    e = db.motions[sample[s]];
    e.codebook = 0;
    const int* a = assignment.data() + first_row[sample[s]];
    e.cluster.assign(a, a + e.cluster.size());
    project_clips(codebook, matrix.rows.data() + first_row[sample[s]] * matrix.dimension, a, e);
  }
  choose_predictions(trial);
  std::vector<long long> bytes(sample.size(), 0);
  tbb::parallel_for(std::size_t(0), sample.size(), [&](std::size_t s) {
    EncodeReport unused;
    correct_motion(*originals[s], trial.codebooks[0], settings, trial.motions[s], unused);
    bytes[s] = static_cast<long long>(write_motion_stream(trial.motions[s], trial.codebooks[0]).size());
  });
  long long total = 0;
  for (long long b : bytes) total += b;  // integers: the same sum in any order
  return total;
}

}  // namespace

std::vector<ComponentChoice> choose_components_by_bytes(EncodedDatabase& db, const std::vector<ClipMatrix>& matrices,
                                                        const std::vector<std::vector<int>>& assignment,
                                                        const std::vector<std::size_t>& first_row,
                                                        const std::vector<NamedMotion>& motions,
                                                        const CodecSettings& settings, const MotionReloader& reload) {
  std::vector<ComponentChoice> choices(db.codebooks.size());
  if (settings.components_by_bytes == 0 || settings.fixed_components > 0 || settings.fixups == 0) return choices;
  for (std::size_t t = 0; t < db.codebooks.size(); ++t) {
    ComponentChoice& choice = choices[t];
    const Codebook& fitted = db.codebooks[t];
    bool any_components = false;
    for (const ClusterModel& m : fitted.clusters) any_components = any_components || m.components > 0;
    if (!any_components) continue;  // nothing to strip
    const std::vector<std::size_t> sample = sample_of(db, static_cast<int>(t), choice.frames, choice.sample_frames);
    std::vector<Motion> reloaded(sample.size());
    std::vector<const Motion*> originals(sample.size());
    tbb::parallel_for(std::size_t(0), sample.size(), [&](std::size_t s) {
      const Motion& m = motions[sample[s]].motion;
      const bool dropped = m.values.empty() && m.frame_count > 0;
      MOCAPZ_EXPECTS(!dropped || reload, "a reloader for motions whose values were dropped");
      if (dropped) reloaded[s] = reload(sample[s]);
      originals[s] = dropped ? &reloaded[s] : &m;
    });
    const Codebook none = without_components(fitted);
    const double scale = static_cast<double>(choice.frames) / static_cast<double>(choice.sample_frames);
    auto estimate = [&](const Codebook& cb) {
      const long long streams =
          sample_stream_bytes(cb, db, sample, originals, matrices[t], assignment[t], first_row, settings);
      return basis_bytes(cb) + std::llround(static_cast<double>(streams) * scale);
    };
    choice.tried = true;
    choice.sample_motions = static_cast<int>(sample.size());
    choice.fitted_bytes = estimate(fitted);
    choice.none_bytes = estimate(none);
    choice.none = choice.none_bytes < choice.fitted_bytes;
    if (choice.none) db.codebooks[t] = none;
  }
  return choices;
}

}  // namespace mocapz::codec
