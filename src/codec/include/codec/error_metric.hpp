// The one error metric (docs/METHOD.md §6.1): decode fully to joint angles, run FK on the subject's
// own skeleton, compare every joint point of every frame with the original: RMS, p99 and
// max in centimetres. Accumulators merge, so per-motion and database figures agree.
#pragma once
#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "mocap/skeleton.hpp"

namespace mocapz::codec {

struct ErrorStats {
  double rms_cm = 0, p99_cm = 0, max_cm = 0;
  std::int64_t samples = 0;  // joint points compared (frames × points)
  int worst_frame = -1;      // where max_cm occurs (within its motion)
  int worst_bone = -1;       // its joint point (fk.hpp: bones, then ASF start points)
};

class ErrorAccumulator {
 public:
  // Compares the FK points of two motions on the same skeleton, frame by frame.
  void add_motion(const Motion& original, const Motion& decoded);
  // Compares precomputed points (frames × points, cm).
  void add_points(const std::vector<Eigen::Vector3d>& original, const std::vector<Eigen::Vector3d>& decoded,
                  int points);
  void add_error(double error_cm, int frame = -1, int bone = -1);
  void merge(const ErrorAccumulator& other);
  ErrorStats stats() const;
  // As bytes and back, exactly (an MPI job sends each motion's to the process that merges them).
  void append_to(std::vector<std::uint8_t>& out) const;
  static ErrorAccumulator read_from(const std::uint8_t*& in, const std::uint8_t* end);

 private:
  // p99 from a histogram of 0.001 cm bins (exact to that width, mergeable, deterministic),
  // grown only up to the largest error seen (a few KB at a 1 cm tolerance).
  static constexpr double kBinCm = 0.001;
  static constexpr int kBins = 20000;  // up to 20 cm; larger errors land in the last bin
  std::vector<std::uint32_t> histogram_;
  double sum_squared_ = 0;
  std::int64_t samples_ = 0;
  double max_ = 0;
  int worst_frame_ = -1, worst_bone_ = -1;
};

}  // namespace mocapz::codec
