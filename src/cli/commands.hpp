// One function per subcommand: each registers its options on the CLI11 app and returns
// the action to run when the subcommand is chosen.
#pragma once
#include <CLI/CLI.hpp>
#include <exception>
#include <functional>
#include <memory>
#include <tbb/global_control.h>

namespace mocapz::cli {

using Action = std::function<int()>;

Action add_info(CLI::App& app);
Action add_convert(CLI::App& app);
Action add_compress(CLI::App& app);
Action add_extract(CLI::App& app);
Action add_verify(CLI::App& app);
Action add_sweep(CLI::App& app);
Action add_view(CLI::App& app);

// `--threads N` (0: every core); the limit holds while the returned object lives (threads.cpp).
void add_threads_option(CLI::App& app, int& threads);
std::unique_ptr<tbb::global_control> limit_threads(int threads);
// `--max-memory SIZE` (bytes, or with a unit: 512MB, 4GB; 1 KB = 1024 bytes): the most one
// archive may make extract, info or verify allocate at once (archive::ArchiveReader).
void add_max_memory_option(CLI::App& app, std::uint64_t& bytes);

// `mocapz --version`: the program and its libraries' versions, as linked (version.cpp).
std::string version_text();

// Keeps `object` (an archive reader: its open HDF5 file, caches, bases) to the process's end, for
// a command that reads archives: it leaves with _exit once its work is done (main.cpp), so
// taking the object apart would be work for nothing (≈ 0.4 ms of a one-motion extract).
// Destroyed normally where the process ends normally (under AddressSanitizer).
void keep_until_exit(std::shared_ptr<void> object);

// The error that left a command, on stderr; its exit code (docs/STRUCTURE.md "Errors"; main.cpp).
int report_error(const std::exception_ptr& error);

// `info` on an archive (cmd_info_archive.cpp).
int run_archive_info(const std::string& path, bool json, std::uint64_t max_memory);

}  // namespace mocapz::cli
