#include "component_choice.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>

#include "codec/basis_coding.hpp"
#include "codec/share.hpp"
#include "codec/streams.hpp"
#include "encode_steps.hpp"
#include "entropy.hpp"

namespace mocapz::codec {
namespace {

// About one frame in this many of each topology is encoded per candidate.
constexpr long long kSampleEvery = 8;

// A topology's sample, from its motions (`members`, in input order): a motion joins while
// the sample holds less than 1/kSampleEvery of the frames seen so far (so the first always
// does, and the sample is spread over the whole set rather than its first subjects).
std::vector<std::size_t> sample_of(const EncodedDatabase& db, const std::vector<std::size_t>& members, long long& frames,
                                   long long& sample_frames) {
  std::vector<std::size_t> sample;
  frames = sample_frames = 0;
  for (const std::size_t i : members) {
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

// The cluster means' bytes, as the range coder codes them (each entry the change from the
// same entry one row up): a stand-in for the deflate the archive applies, so that models of
// different K compare on what their means cost too.
long long mean_bytes(const Codebook& cb) {
  constexpr std::int64_t kLimit = (std::int64_t(1) << (IntegerContext::kPrefixBits - 1)) - 1;
  RangeEncoder out;
  IntegerContext first_row, later_rows;
  const std::size_t row = std::size_t(cb.dimension()) / std::size_t(cb.rows_per_clip());
  for (const ClusterModel& m : cb.clusters)
    for (std::size_t e = 0; e < m.mean_q.size(); ++e) {
      const std::int64_t d = e < row ? m.mean_q[e] : std::int64_t(m.mean_q[e]) - m.mean_q[e - row];
      out.encode_integer(e < row ? first_row : later_rows, std::clamp(d, -kLimit, kLimit));
    }
  return static_cast<long long>(out.finish().size());
}

// One candidate codebook of one topology on its sample: the sample's motions encoded as
// encode_stages does (coefficients, predictions chosen over the sample, then fix-ups).
struct Trial {
  EncodedDatabase db;  // the candidate as its one codebook, the sample as its motions
  std::vector<long long> stream_bytes;  // per sample motion
  std::vector<EncodeReport> reports;    // per sample motion
};

// In a shared encode only the sample motions this process owns are projected (`owned`, by
// sample position), and the predictions' counts summed over the processes.
Trial make_trial(const Codebook& codebook, const EncodedDatabase& db, const std::vector<std::size_t>& sample,
                 const ClipMatrix& matrix, const std::vector<int>& assignment, const std::vector<std::size_t>& first_row,
                 const CodecSettings& settings, EncodeShare* share, const std::function<bool(std::size_t)>& owned) {
  Trial trial;
  trial.db.settings = settings;
  trial.db.codebooks = {codebook};
  trial.db.motions.resize(sample.size());
  const ClipRows rows = matrix.view();
  std::vector<float> scratch;
  for (std::size_t s = 0; s < sample.size(); ++s) {
    EncodedMotion& e = trial.db.motions[s];
    e = db.motions[sample[s]];
    e.codebook = 0;
    if (share && !owned(s)) continue;
    const int* a = assignment.data() + first_row[sample[s]];
    e.cluster.assign(a, a + e.cluster.size());
    project_clips(codebook, rows.rows(first_row[sample[s]], e.cluster.size(), scratch), a, e);
  }
  choose_predictions(trial.db, share, owned);
  trial.stream_bytes.assign(sample.size(), 0);
  trial.reports.resize(sample.size());
  return trial;
}

// A model to try: candidate K `candidate` with its fitted components, or none.
struct Model {
  std::size_t candidate;
  bool none;
};

// The models to try for one topology: each candidate K fitted, and without components (not
// with fixed components or components_by_bytes = 0); none at all with fixups = 0 or when
// there is only one.
std::vector<Model> models_to_try(const ModelCandidates& candidates, const CodecSettings& settings) {
  const bool strip = settings.components_by_bytes != 0 && settings.fixed_components == 0;
  std::vector<Model> models;
  if (settings.fixups == 0) return models;
  for (std::size_t j = 0; j < candidates.codebooks.size(); ++j) {
    models.push_back({j, false});
    bool any_components = false;
    for (const ClusterModel& m : candidates.codebooks[j].clusters) any_components = any_components || m.components > 0;
    if (strip && any_components) models.push_back({j, true});
  }
  if (models.size() < 2) models.clear();  // nothing to choose between
  return models;
}

// Each model's estimate (its basis and means, and its sample's streams scaled to all the
// topology's frames) into `choice`; returns the smallest's position (ties: the earlier).
std::size_t keep_smallest(ComponentChoice& choice, const std::vector<Model>& models, const ModelCandidates& candidates,
                          const Trial* trials, const std::vector<std::uint64_t>& stream_bytes) {
  const double scale = static_cast<double>(choice.frames) / static_cast<double>(choice.sample_frames);
  std::size_t best = 0;
  for (std::size_t i = 0; i < models.size(); ++i) {
    const auto streams = static_cast<long long>(stream_bytes[i]);
    const Codebook& cb = trials[i].db.codebooks[0];
    const long long bytes = basis_bytes(cb) + mean_bytes(cb) + std::llround(static_cast<double>(streams) * scale);
    choice.models.push_back({candidates.clusters[models[i].candidate], models[i].none, bytes});
    if (bytes < choice.models[best].bytes) best = i;
  }
  choice.clusters = candidates.clusters[models[best].candidate];
  choice.none = models[best].none;
  for (const ModelEstimate& e : choice.models)
    if (e.clusters == choice.clusters) (e.none ? choice.none_bytes : choice.fitted_bytes) = e.bytes;
  return best;
}

}  // namespace

ComponentChoice choose_model_by_bytes(std::size_t t, const std::vector<std::size_t>& members, EncodedDatabase& db,
                                      ModelCandidates& candidates, std::vector<int>& assignment, const ClipMatrix& matrix,
                                      const std::vector<std::size_t>& first_row, const std::vector<NamedMotion>& motions,
                                      const CodecSettings& settings, const MotionReloader& reload,
                                      std::vector<Encoded>& done, EncodeShare* share) {
  ComponentChoice choice;
  // The first candidate, fitted, unless the choice says otherwise.
  db.codebooks[t] = candidates.codebooks.front();
  assignment = candidates.assignments.front();
  choice.clusters = candidates.clusters.front();
  const std::vector<Model> models = models_to_try(candidates, settings);
  if (models.empty()) return choice;
  const std::vector<std::size_t> sample = sample_of(db, members, choice.frames, choice.sample_frames);
  if (choice.sample_frames == 0) return choice;  // no frames to try on (then no clips either): keep the first
  choice.tried = true;
  choice.sample_motions = static_cast<int>(sample.size());
  const auto owned = [&](std::size_t s) { return share->owns(sample[s]); };
  std::vector<Trial> trials;  // its models in order
  for (const Model& m : models) {
    const Codebook& fitted = candidates.codebooks[m.candidate];
    trials.push_back(make_trial(m.none ? without_components(fitted) : fitted, db, sample, matrix,
                                candidates.assignments[m.candidate], first_row, settings, share, owned));
  }
  // A sample motion through one model (every model's sample is held until the choice: packed,
  // a few B a frame).
  const auto encode = [&](std::size_t k, std::size_t s, const Motion& original) {
    Trial& trial = trials[k];
    correct_motion(original, trial.db.codebooks[0], settings, trial.db.motions[s], trial.reports[s]);
    pack_fixups(trial.db.motions[s]);
  };
  // The sample motions this process encodes: all, or in a shared encode those it owns (so the
  // kept model's are ready where the fix-up stage needs them: share.hpp).
  std::vector<std::size_t> mine;
  for (std::size_t s = 0; s < sample.size(); ++s)
    if (!share || share->owns(sample[s])) mine.push_back(s);
  std::vector<std::pair<std::size_t, std::size_t>> jobs;  // (trial, sample motion)
  for (std::size_t k = 0; k < trials.size(); ++k)
    for (const std::size_t s : mine) jobs.emplace_back(k, s);
  if (!matrix.in_scratch()) {
    // The sample's values read once, then every model's sample motions as one parallel loop
    // (a sample is a few motions: alone they would keep a core idle).
    std::vector<Motion> reloaded(sample.size());
    std::vector<const Motion*> originals(sample.size());
    tbb::parallel_for(std::size_t(0), mine.size(), [&](std::size_t m) {
      const std::size_t s = mine[m];
      originals[s] = &values_of(motions, sample[s], reload, reloaded[s]);
    });
    tbb::parallel_for(std::size_t(0), jobs.size(),
                      [&](std::size_t j) { encode(jobs[j].first, jobs[j].second, *originals[jobs[j].second]); });
  } else {
    // A memory bound (the clips in a scratch file): the sample is an eighth of the topology's
    // frames, so its values are read one motion at a time, each through every model.
    tbb::parallel_for(std::size_t(0), mine.size(), [&](std::size_t m) {
      Motion reloaded;
      const Motion& original = values_of(motions, sample[mine[m]], reload, reloaded);
      for (std::size_t k = 0; k < trials.size(); ++k) encode(k, mine[m], original);
    });
  }
  // Each model's streams are measured as the archive would code them: from fix-up priors
  // learnt on its own sample (even odds would tax the model with more fix-ups, and wrongly).
  if (settings.fixups) {
    std::vector<FixupSymbolCounts> counts(trials.size());
    for (std::size_t k = 0; k < trials.size(); ++k)
      for (const std::size_t s : mine) counts[k].add(count_fixup_symbols(trials[k].db.motions[s]));
    if (share) share->sum_counts(counts);
    for (std::size_t k = 0; k < trials.size(); ++k) {
      Codebook& cb = trials[k].db.codebooks[0];
      cb.fixup_priors = counts[k].counts.empty() ? std::vector<std::uint16_t>() : fixup_priors_from(*cb.reference, counts[k]);
    }
  }
  tbb::parallel_for(std::size_t(0), jobs.size(), [&](std::size_t j) {
    const auto [k, s] = jobs[j];
    Trial& trial = trials[k];
    trial.stream_bytes[s] = static_cast<long long>(write_motion_stream(trial.db.motions[s], trial.db.codebooks[0]).size());
  });
  std::vector<std::uint64_t> stream_bytes(trials.size(), 0);  // per model, over the sample
  for (std::size_t k = 0; k < trials.size(); ++k)
    for (const long long b : trials[k].stream_bytes) stream_bytes[k] += static_cast<std::uint64_t>(b);  // integers
  if (share) share->sum(stream_bytes);
  const std::size_t best = keep_smallest(choice, models, candidates, trials.data(), stream_bytes);
  Trial& kept = trials[best];
  db.codebooks[t] = kept.db.codebooks[0];
  assignment = candidates.assignments[models[best].candidate];
  // The kept model's sample is encoded already: its coefficients and fix-ups are what
  // encode_stages would compute (predictions only change how the stream codes them).
  for (const std::size_t s : mine) {
    Encoded& e = done[sample[s]];
    e.ready = true;
    e.motion = std::move(kept.db.motions[s]);
    e.motion.codebook = static_cast<int>(t);
    e.report = std::move(kept.reports[s]);
  }
  return choice;
}

}  // namespace mocapz::codec
