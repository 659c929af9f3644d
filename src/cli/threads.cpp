// Options several commands share: `--threads N` (every command that runs TBB work) and
// `--max-memory` (every command that reads an archive).
#include <tbb/global_control.h>

#include "commands.hpp"

namespace mocapz::cli {

void add_threads_option(CLI::App& app, int& threads) {
  app.add_option("--threads", threads, "Worker threads (default: all cores)")->check(CLI::NonNegativeNumber);
}

void add_max_memory_option(CLI::App& app, std::uint64_t& bytes) {
  app.add_option("--max-memory", bytes,
                 "Most memory one archive may make this allocate at once (bytes, or 512MB, 4GB); default 4GB")
      ->transform(CLI::AsSizeValue(false))
      ->check(CLI::PositiveNumber);
}

std::unique_ptr<tbb::global_control> limit_threads(int threads) {
  if (threads <= 0) return nullptr;
  return std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, threads);
}

}  // namespace mocapz::cli
