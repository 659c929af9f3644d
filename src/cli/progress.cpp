#include "progress.hpp"

#include <unistd.h>

#include <algorithm>
#include <cstdio>

namespace mocapz::cli {
namespace {

// 1234 → "1234", 512345 → "512.3k", 1.2e6 → "1.20M": short enough for one line.
std::string count(double n) {
  char buffer[32];
  if (n < 1e4) std::snprintf(buffer, sizeof buffer, "%.0f", n);
  else if (n < 1e6) std::snprintf(buffer, sizeof buffer, "%.1fk", n / 1e3);
  else std::snprintf(buffer, sizeof buffer, "%.2fM", n / 1e6);
  return buffer;
}

std::string seconds(double s) {
  char buffer[32];
  if (s < 60) std::snprintf(buffer, sizeof buffer, "%.1f s", s);
  else std::snprintf(buffer, sizeof buffer, "%d min %02d s", static_cast<int>(s) / 60, static_cast<int>(s) % 60);
  return buffer;
}

}  // namespace

ProgressLine::ProgressLine(bool quiet) : quiet_(quiet), terminal_(::isatty(2) != 0) {
  if (quiet_ || !terminal_) return;
  ticker_ = std::thread([this] {
    std::unique_lock lock(mutex_);
    while (!stopping_) {
      wake_.wait_for(lock, std::chrono::seconds(1));
      const Clock::time_point now = Clock::now();
      if (!stopping_ && line_open_ && now - last_print_ >= std::chrono::seconds(1)) print(now);
    }
  });
}

ProgressLine::~ProgressLine() {
  if (ticker_.joinable()) {
    {
      const std::lock_guard lock(mutex_);
      stopping_ = true;
    }
    wake_.notify_all();
    ticker_.join();
  }
  finish();
}

void ProgressLine::finish() {
  const std::lock_guard lock(mutex_);
  if (line_open_) std::fputc('\n', stderr);
  line_open_ = false;
}

std::string ProgressLine::format(const pipeline::JobProgress& p, double elapsed_s, double stage_s) {
  // Built by append: GCC 12 warns falsely (-Wrestrict) on chains of string + string here.
  std::string line = p.stage;
  line.resize(std::max<std::size_t>(line.size(), 7), ' ');
  if (p.total > 0) {
    line.append(" ").append(std::to_string(p.done)).append("/").append(std::to_string(p.total));
    line.append(p.stage == "sweep" ? " points" : " motions");
  }
  if (p.frames_done > 0 || p.frames_total > 0) {
    line.append("  ").append(count(double(p.frames_done)));
    if (p.frames_total > 0) line.append("/").append(count(double(p.frames_total)));
    line.append(" frames");
  }
  // The rate and ETA of the stage: by frames when it counts them, else by its steps.
  const double done = p.frames_total > 0 ? double(p.frames_done) : double(p.done);
  const double total = p.frames_total > 0 ? double(p.frames_total) : double(p.total);
  const bool finished = p.total > 0 && p.done == p.total;  // a short stage's rate: at its end
  if ((stage_s > 0.2 || (finished && stage_s > 0)) && done > 0) {
    if (p.frames_done > 0) line.append("  ").append(count(double(p.frames_done) / stage_s)).append(" frames/s");
    if (total > done) line.append("  ETA ").append(seconds((total - done) / (done / stage_s)));
  }
  return line.append("  ").append(seconds(elapsed_s));
}

void ProgressLine::update(const pipeline::JobProgress& p) {
  if (quiet_) return;
  const std::lock_guard lock(mutex_);
  const Clock::time_point now = Clock::now();
  const bool new_stage = p.stage != last_.stage;
  if (new_stage) stage_start_ = now;
  last_ = p;
  const bool stage_done = p.total > 0 && p.done == p.total;
  const auto since_print = now - last_print_;
  if (new_stage || stage_done || since_print > (terminal_ ? std::chrono::milliseconds(100) : std::chrono::seconds(10)))
    print(now);
}

void ProgressLine::print(Clock::time_point now) {
  last_print_ = now;
  const std::string line = format(last_, std::chrono::duration<double>(now - start_).count(),
                                  std::chrono::duration<double>(now - stage_start_).count());
  if (terminal_) {
    std::fprintf(stderr, "\r%s\x1b[K", line.c_str());  // rewritten in place, the rest of the old line cleared
    line_open_ = true;
  } else {
    std::fprintf(stderr, "mocapz: %s\n", line.c_str());
  }
}

}  // namespace mocapz::cli
