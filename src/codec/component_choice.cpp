#include "component_choice.hpp"

#include <tbb/parallel_for.h>

#include "codec/basis_coding.hpp"
#include "codec/streams.hpp"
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

// One candidate codebook of one topology on its sample: the sample's motions encoded as
// encode_stages does (coefficients, predictions chosen over the sample, then fix-ups).
struct Trial {
  std::size_t topology = 0;
  EncodedDatabase db;  // the candidate as its one codebook, the sample as its motions
  std::vector<long long> stream_bytes;  // per sample motion
  std::vector<EncodeReport> reports;    // per sample motion
};

Trial make_trial(std::size_t t, const Codebook& codebook, const EncodedDatabase& db, const std::vector<std::size_t>& sample,
                 const ClipMatrix& matrix, const std::vector<int>& assignment, const std::vector<std::size_t>& first_row,
                 const CodecSettings& settings) {
  Trial trial;
  trial.topology = t;
  trial.db.settings = settings;
  trial.db.codebooks = {codebook};
  trial.db.motions.resize(sample.size());
  for (std::size_t s = 0; s < sample.size(); ++s) {
    EncodedMotion& e = trial.db.motions[s];
    e = db.motions[sample[s]];
    e.codebook = 0;
    const int* a = assignment.data() + first_row[sample[s]];
    e.cluster.assign(a, a + e.cluster.size());
    project_clips(codebook, matrix.rows.data() + first_row[sample[s]] * matrix.dimension, a, e);
  }
  choose_predictions(trial.db);
  trial.stream_bytes.assign(sample.size(), 0);
  trial.reports.resize(sample.size());
  return trial;
}

}  // namespace

std::vector<ComponentChoice> choose_components_by_bytes(EncodedDatabase& db, const std::vector<ClipMatrix>& matrices,
                                                        const std::vector<std::vector<int>>& assignment,
                                                        const std::vector<std::size_t>& first_row,
                                                        const std::vector<NamedMotion>& motions,
                                                        const CodecSettings& settings, const MotionReloader& reload,
                                                        std::vector<Encoded>* done) {
  std::vector<ComponentChoice> choices(db.codebooks.size());
  done->assign(db.motions.size(), {});
  if (settings.components_by_bytes == 0 || settings.fixed_components > 0 || settings.fixups == 0) return choices;
  // Every topology's samples, both candidates, as one parallel loop (a topology's sample is
  // a few motions: alone they would keep a core idle).
  std::vector<std::vector<std::size_t>> samples(db.codebooks.size());
  std::vector<std::pair<std::size_t, std::size_t>> sampled;  // (topology, position in its sample)
  for (std::size_t t = 0; t < db.codebooks.size(); ++t) {
    bool any_components = false;
    for (const ClusterModel& m : db.codebooks[t].clusters) any_components = any_components || m.components > 0;
    if (!any_components) continue;  // nothing to strip
    samples[t] = sample_of(db, static_cast<int>(t), choices[t].frames, choices[t].sample_frames);
    if (choices[t].sample_frames == 0) {  // no frames to try on (then no clips either): keep it
      samples[t].clear();
      continue;
    }
    choices[t].tried = true;
    choices[t].sample_motions = static_cast<int>(samples[t].size());
    for (std::size_t s = 0; s < samples[t].size(); ++s) sampled.emplace_back(t, s);
  }
  std::vector<std::vector<Motion>> reloaded(db.codebooks.size());
  std::vector<std::vector<const Motion*>> originals(db.codebooks.size());
  for (std::size_t t = 0; t < db.codebooks.size(); ++t) {
    reloaded[t].resize(samples[t].size());
    originals[t].resize(samples[t].size());
  }
  tbb::parallel_for(std::size_t(0), sampled.size(), [&](std::size_t j) {
    const auto [t, s] = sampled[j];
    originals[t][s] = &values_of(motions, samples[t][s], reload, reloaded[t][s]);
  });
  std::vector<Trial> trials;  // per tried topology: fitted, then none
  for (std::size_t t = 0; t < db.codebooks.size(); ++t) {
    if (!choices[t].tried) continue;
    for (const Codebook& candidate : {db.codebooks[t], without_components(db.codebooks[t])})
      trials.push_back(make_trial(t, candidate, db, samples[t], matrices[t], assignment[t], first_row, settings));
  }
  std::vector<std::pair<std::size_t, std::size_t>> jobs;  // (trial, sample motion)
  for (std::size_t k = 0; k < trials.size(); ++k)
    for (std::size_t s = 0; s < trials[k].db.motions.size(); ++s) jobs.emplace_back(k, s);
  tbb::parallel_for(std::size_t(0), jobs.size(), [&](std::size_t j) {
    const auto [k, s] = jobs[j];
    Trial& trial = trials[k];
    correct_motion(*originals[trial.topology][s], trial.db.codebooks[0], settings, trial.db.motions[s], trial.reports[s]);
    trial.stream_bytes[s] = static_cast<long long>(write_motion_stream(trial.db.motions[s], trial.db.codebooks[0]).size());
  });
  for (std::size_t k = 0; k < trials.size(); k += 2) {
    ComponentChoice& choice = choices[trials[k].topology];
    const double scale = static_cast<double>(choice.frames) / static_cast<double>(choice.sample_frames);
    auto estimate = [&](const Trial& trial) {
      long long streams = 0;
      for (long long b : trial.stream_bytes) streams += b;  // integers: the same sum in any order
      return basis_bytes(trial.db.codebooks[0]) + std::llround(static_cast<double>(streams) * scale);
    };
    choice.fitted_bytes = estimate(trials[k]);
    choice.none_bytes = estimate(trials[k + 1]);
    choice.none = choice.none_bytes < choice.fitted_bytes;
    Trial& kept = trials[k + (choice.none ? 1 : 0)];
    if (choice.none) db.codebooks[kept.topology] = kept.db.codebooks[0];
    // The kept candidate's sample is encoded already: its coefficients and fix-ups are what
    // encode_stages would compute (predictions only change how the stream codes them).
    for (std::size_t s = 0; s < kept.db.motions.size(); ++s) {
      Encoded& e = (*done)[samples[kept.topology][s]];
      e.ready = true;
      e.motion = std::move(kept.db.motions[s]);
      e.motion.codebook = static_cast<int>(kept.topology);
      e.report = std::move(kept.reports[s]);
    }
  }
  return choices;
}

}  // namespace mocapz::codec
