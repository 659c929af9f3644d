// Progress of a long command on stderr: on a terminal one live line, rewritten in place at
// most 10 times a second (stage, motions and frames done, rate, elapsed, ETA) and at least
// once a second (a stage with no counts, K-means and PCA, still shows its time passing);
// otherwise a plain line at most every 10 s and at the end of each stage; nothing when quiet.
#pragma once
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <string>
#include <thread>

#include "pipeline/database_job.hpp"

namespace mocapz::cli {

class ProgressLine {
 public:
  explicit ProgressLine(bool quiet);
  ~ProgressLine();  // ends the live line
  ProgressLine(const ProgressLine&) = delete;
  ProgressLine& operator=(const ProgressLine&) = delete;

  // Safe from any thread.
  void update(const pipeline::JobProgress& progress);
  // Ends the live line now (before other output); later updates start a new one.
  void finish();
  // The line for `progress` after `elapsed_s` of the command and `stage_s` of its stage.
  static std::string format(const pipeline::JobProgress& progress, double elapsed_s, double stage_s);

 private:
  using Clock = std::chrono::steady_clock;
  void print(Clock::time_point now);  // the last progress, mutex_ held
  bool quiet_, terminal_;
  std::mutex mutex_;
  Clock::time_point start_ = Clock::now(), stage_start_ = start_, last_print_{};
  pipeline::JobProgress last_;
  bool line_open_ = false, stopping_ = false;
  std::condition_variable wake_;
  std::thread ticker_;  // terminal only: reprints the line when no update came for a second
};

}  // namespace mocapz::cli
