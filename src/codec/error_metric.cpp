#include "codec/error_metric.hpp"

#include <cmath>
#include <stdexcept>

#include "mocap/bytes.hpp"
#include "mocap/error.hpp"
#include "mocap/fk.hpp"

namespace mocapz::codec {

void ErrorAccumulator::add_error(double error_cm, int frame, int bone) {
  const double e = std::isfinite(error_cm) ? error_cm : 1e300;  // a NaN decode is the worst error
  sum_squared_ += e * e;
  ++samples_;
  if (e > max_ || samples_ == 1) {
    max_ = e;
    worst_frame_ = frame;
    worst_bone_ = bone;
  }
  const double bin = e / kBinCm;
  const std::size_t index = bin >= kBins - 1 ? kBins - 1 : static_cast<std::size_t>(bin);
  if (index >= histogram_.size()) histogram_.resize(index + 1, 0);  // grows to the largest error seen
  ++histogram_[index];
}

void ErrorAccumulator::add_points(const std::vector<Eigen::Vector3d>& original,
                                  const std::vector<Eigen::Vector3d>& decoded, int points) {
  MOCAPZ_EXPECTS(original.size() == decoded.size(), "as many decoded points as original ones");
  for (std::size_t i = 0; i < original.size(); ++i)
    add_error((original[i] - decoded[i]).norm(), static_cast<int>(i / points), static_cast<int>(i % points));
}

void ErrorAccumulator::add_motion(const Motion& original, const Motion& decoded) {
  MOCAPZ_EXPECTS(original.frame_count == decoded.frame_count, "motions of the same frame count");
  add_points(joint_positions(original), joint_positions(decoded), joint_point_count(*original.skeleton));
}

void ErrorAccumulator::append_to(std::vector<std::uint8_t>& out) const {
  bytes::put_sized(out, histogram_);
  bytes::put_value(out, sum_squared_);
  bytes::put_value(out, samples_);
  bytes::put_value(out, max_);
  bytes::put_value(out, worst_frame_);
  bytes::put_value(out, worst_bone_);
}

ErrorAccumulator ErrorAccumulator::read_from(const std::uint8_t*& in, const std::uint8_t* end) {
  ErrorAccumulator a;
  bytes::take_sized(in, end, a.histogram_);
  a.sum_squared_ = bytes::take_value<double>(in, end);
  a.samples_ = bytes::take_value<std::int64_t>(in, end);
  a.max_ = bytes::take_value<double>(in, end);
  a.worst_frame_ = bytes::take_value<int>(in, end);
  a.worst_bone_ = bytes::take_value<int>(in, end);
  return a;
}

void ErrorAccumulator::merge(const ErrorAccumulator& other) {
  if (other.samples_ == 0) return;
  if (histogram_.size() < other.histogram_.size()) histogram_.resize(other.histogram_.size(), 0);
  for (std::size_t i = 0; i < other.histogram_.size(); ++i) histogram_[i] += other.histogram_[i];
  sum_squared_ += other.sum_squared_;
  if (other.max_ > max_ || samples_ == 0) {
    max_ = other.max_;
    worst_frame_ = other.worst_frame_;
    worst_bone_ = other.worst_bone_;
  }
  samples_ += other.samples_;
}

ErrorStats ErrorAccumulator::stats() const {
  ErrorStats s;
  s.samples = samples_;
  if (samples_ == 0) return s;
  s.rms_cm = std::sqrt(sum_squared_ / samples_);
  s.max_cm = max_;
  s.worst_frame = worst_frame_;
  s.worst_bone = worst_bone_;
  const std::int64_t rank = static_cast<std::int64_t>(std::ceil(0.99 * samples_));
  std::int64_t seen = 0;
  for (int i = 0; i < static_cast<int>(histogram_.size()); ++i) {
    seen += histogram_[i];
    if (seen >= rank) {
      // The bin's upper edge, never above the max (the open last bin reports the max).
      s.p99_cm = i == kBins - 1 ? max_ : std::min((i + 1) * kBinCm, max_);
      break;
    }
  }
  return s;
}

}  // namespace mocapz::codec
