// ArchiveReader's codebooks: a codebook's attributes and component counts when a motion first
// needs it, then each cluster's mean and basis when a motion uses it (docs/FORMAT.md).
#include <algorithm>
#include <limits>

#include "archive/archive.hpp"
#include "codec/basis_coding.hpp"
#include "codec/streams.hpp"
#include "mocap/error.hpp"
#include "source.hpp"

namespace mocapz::archive {

const codec::Codebook& ArchiveReader::codebook(int index) {
  auto it = codebooks_.find(index);
  if (it != codebooks_.end()) return *it->second;
  const std::string group = "codebooks/" + std::to_string(index);
  ArchiveSource& f = *source_;
  if (!f.exists(group)) throw ArchiveError(path_ + ": missing group /" + group);
  // An integer attribute in [low, high], checked before it narrows to int (2^32 + 12 is not 12).
  auto integer = [&](const char* name, std::int64_t low, std::int64_t high) {
    const std::int64_t v = f.integer_attribute(group, name);
    if (v < low || v > high)
      throw ArchiveError(path_ + ": /" + group + ": attribute " + name + " = " + std::to_string(v) + " is outside [" +
                         std::to_string(low) + ", " + std::to_string(high) + "]");
    return static_cast<int>(v);
  };
  auto cb = std::make_shared<codec::Codebook>();
  cb->topology = f.string_attribute(group, "topology");
  cb->reference = skeleton(integer("reference_skeleton", 0, std::numeric_limits<int>::max()));
  cb->clip_frames = integer("clip_frames", 4, 64);
  cb->bezier = f.integer_attribute(group, "bezier") != 0;
  cb->marker_offset_cm = f.double_attribute(group, "marker_offset_cm");
  cb->mean_step_cm = f.double_attribute(group, "mean_step_cm");
  cb->basis_bits = integer("basis_bits", 6, 16);
  cb->coefficient_step_cm = f.double_attribute(group, "coefficient_step_cm");
  if (!(cb->mean_step_cm > 0) || !(cb->coefficient_step_cm > 0) || !(cb->marker_offset_cm > 0))
    throw ArchiveError(path_ + ": /" + group + ": attributes out of range");
  const std::vector<std::int32_t> components = f.read_vector<std::int32_t>(group + "/components");
  const std::int64_t D = f.integer_attribute(group, "dimension");
  if (D != cb->dimension()) throw ArchiveError(path_ + ": /" + group + ": dimension does not match its skeleton's markers");
  dimension_[index] = static_cast<int>(D);  // dimension() builds a marker layout: not per motion
  // Only the component counts (and format 4's per-component flags) now; each cluster's mean
  // and basis when a motion needs it.
  std::vector<std::uint64_t> first_component{0};
  for (std::int32_t p : components) {
    if (p < 0 || p > D) throw ArchiveError(path_ + ": /" + group + "/components: out of range");
    first_component.push_back(first_component.back() + static_cast<std::uint64_t>(p));
  }
  if (f.length(group + "/mean_q") != components.size() * D)
    throw ArchiveError(path_ + ": /" + group + ": mean_q has the wrong length");
  cb->clusters.resize(components.size());
  for (std::size_t c = 0; c < components.size(); ++c) cb->clusters[c].components = components[c];
  std::vector<std::uint64_t>& offsets = basis_offset_[index];
  if (format_version_ >= 4) {
    read_component_flags(group, *cb, first_component.back());
    if (f.length(group + "/basis_stream_offset") != components.size() + 1)
      throw ArchiveError(path_ + ": /" + group + "/basis_stream_offset: not one offset per cluster and one more");
    offsets = f.read_vector<std::uint64_t>(group + "/basis_stream_offset");
    const std::uint64_t bytes = f.length(group + "/basis_stream");
    if (offsets.size() != components.size() + 1 || offsets.front() != 0 || offsets.back() != bytes ||
        !std::is_sorted(offsets.begin(), offsets.end()))
      throw ArchiveError(path_ + ": /" + group + "/basis_stream_offset: not the clusters' offsets into basis_stream");
  } else {
    offsets.assign(1, 0);
    for (std::int32_t p : components) offsets.push_back(offsets.back() + static_cast<std::uint64_t>(p) * D);
    if (f.length(group + "/basis_q") != offsets.back())
      throw ArchiveError(path_ + ": /" + group + ": basis_q has the wrong length");
  }
  if (format_version_ >= 5 && f.exists(group + "/fixup_priors")) {
    const std::vector<std::uint8_t> bytes = f.read_vector<std::uint8_t>(group + "/fixup_priors");
    bool valid;
    if (format_version_ == 5) {
      for (const std::uint8_t q : bytes) cb->fixup_priors.push_back(static_cast<std::uint16_t>(16 * q));  // P(0) × 128
      valid = codec::valid_fixup_priors(*cb->reference, cb->fixup_priors, 5);
    } else {  // the stored steps are checked as they are summed
      valid = codec::fixup_priors_from_stored(*cb->reference, std::vector<std::int16_t>(bytes.begin(), bytes.end()),
                                              cb->fixup_priors);
    }
    if (!valid) throw ArchiveError(path_ + ": /" + group + "/fixup_priors: not priors of its skeleton's fix-up contexts");
  }
  codebooks_[index] = cb;
  return *cb;
}

// Format 4: basis_shift and coefficient_predicted, one per component of every cluster.
void ArchiveReader::read_component_flags(const std::string& group, codec::Codebook& cb, std::uint64_t total) {
  ArchiveSource& f = *source_;
  // Lengths first: what a file says is never trusted to size an allocation.
  if (f.length(group + "/basis_shift") != total || f.length(group + "/coefficient_predicted") != total)
    throw ArchiveError(path_ + ": /" + group + ": basis_shift or coefficient_predicted has the wrong length");
  const std::vector<std::uint8_t> shifts = f.read_vector<std::uint8_t>(group + "/basis_shift");
  const std::vector<std::uint8_t> predicted = f.read_vector<std::uint8_t>(group + "/coefficient_predicted");
  std::size_t next = 0;
  for (codec::ClusterModel& m : cb.clusters) {
    for (int j = 0; j < m.components; ++j, ++next) {
      if (shifts[next] > cb.basis_bits - 2) throw ArchiveError(path_ + ": /" + group + "/basis_shift: value out of range");
      if (predicted[next] > 1) throw ArchiveError(path_ + ": /" + group + "/coefficient_predicted: not 0 or 1");
    }
    m.basis_shift.assign(shifts.begin() + (next - m.components), shifts.begin() + next);
    m.predicted.assign(predicted.begin() + (next - m.components), predicted.begin() + next);
  }
}

void ArchiveReader::load_clusters(int index, const std::vector<std::int32_t>& clusters) {
  codec::Codebook& cb = *codebooks_.at(index);
  const std::string group = "codebooks/" + std::to_string(index);
  const std::vector<std::uint64_t>& offsets = basis_offset_.at(index);
  const int D = dimension_.at(index);
  const std::int32_t basis_limit = 1 << (cb.basis_bits - 1);
  for (const std::int32_t c : clusters) {
    if (c < 0 || c >= static_cast<int>(cb.clusters.size())) throw ArchiveError(path_ + ": cluster id out of range");
    codec::ClusterModel& m = cb.clusters[c];
    if (m.loaded()) continue;
    const std::vector<std::int32_t> mean = cluster_mean(index, c);
    if (format_version_ >= 4) {  // decoded straight into the product's panels (the decoder of format 3 on)
      m.load_panels(mean.data(), D, decode_basis(index, c, basis_bytes(index, c)));
      continue;
    }
    const std::vector<std::int16_t> basis =
        source_->read_range<std::int16_t>(group + "/basis_q", offsets[c], offsets[c + 1] - offsets[c]);
    for (const std::int16_t q : basis)
      if (q <= -basis_limit || q >= basis_limit) throw ArchiveError(path_ + ": /" + group + "/basis_q: value out of range");
    m.load_dequantized(mean.data(), basis.data(), D, cb.mean_step_cm, cb.basis_bits, static_cast<int>(format_version_));
  }
}

std::vector<std::int32_t> ArchiveReader::cluster_mean(int index, int cluster) const {
  const int D = dimension_.at(index);
  return source_->read_range<std::int32_t>("codebooks/" + std::to_string(index) + "/mean_q", std::uint64_t(cluster) * D, D);
}

std::vector<std::uint8_t> ArchiveReader::basis_bytes(int index, int cluster) const {
  const std::vector<std::uint64_t>& offsets = basis_offset_.at(index);
  return source_->read_range<std::uint8_t>("codebooks/" + std::to_string(index) + "/basis_stream", offsets.at(cluster),
                                           offsets.at(cluster + 1) - offsets.at(cluster));
}

codec::BasisPanels ArchiveReader::decode_basis(int index, int cluster, const std::vector<std::uint8_t>& bytes) const {
  const codec::Codebook& cb = *codebooks_.at(index);
  const codec::ClusterModel& m = cb.clusters.at(cluster);
  try {
    return codec::read_basis_panels(bytes.data(), bytes.size(), m.components, dimension_.at(index), cb.rows_per_clip(),
                                    m.basis_shift.data(), cb.basis_bits, codec::basis_streams(format_version_));
  } catch (const CorruptStreamError& e) {
    throw ArchiveError(path_ + ": /codebooks/" + std::to_string(index) + "/basis_stream, cluster " +
                       std::to_string(cluster) + ": " + e.what());
  }
}

}  // namespace mocapz::archive
