#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <exception>
#include <ios>
#include <map>
#include <memory>
#include <vector>

#include "archive/archive_error.hpp"
#include "mocap/error.hpp"
#include "pipeline/job_config.hpp"
#include "commands.hpp"
#include "exit_codes.hpp"
#include "heap.hpp"

namespace {

// Under AddressSanitizer the exit handlers are where it checks for leaks: kept.
#if defined(__SANITIZE_ADDRESS__)
constexpr bool kLeaveQuickly = false;
#else
constexpr bool kLeaveQuickly = true;
#endif

std::vector<std::shared_ptr<void>>& kept_until_exit() {
  static std::vector<std::shared_ptr<void>> kept;
  return kept;
}

int failed(const std::exception& e, int code) {
  std::fprintf(stderr, code == mocapz::exit_code::kInternal ? "mocapz: internal error: %s\n" : "mocapz: error: %s\n",
               e.what());
  return code;
}

}  // namespace

void mocapz::cli::keep_until_exit(std::shared_ptr<void> object) { kept_until_exit().push_back(std::move(object)); }

// docs/STRUCTURE.md "Errors": each error type that leaves a command, and its exit code.
int mocapz::cli::report_error(const std::exception_ptr& error) {
  namespace code = mocapz::exit_code;
  try {
    std::rethrow_exception(error);
  } catch (const mocapz::InputError& e) {
    return failed(e, code::kInput);
  } catch (const mocapz::archive::ArchiveError& e) {
    return failed(e, code::kCorrupt);
  } catch (const std::ios_base::failure& e) {  // an output file (cli/output_folder.cpp)
    return failed(e, code::kOutput);
  } catch (const mocapz::ScratchError& e) {  // the scratch file of a memory bound
    return failed(e, code::kOutput);
  } catch (const mocapz::pipeline::ConfigError& e) {
    return failed(e, code::kUsage);
  } catch (const mocapz::cli::UsageError& e) {
    return failed(e, code::kUsage);
  } catch (const mocapz::FormatLimitError& e) {  // the chosen output cannot hold the motion
    return failed(e, code::kUsage);
  } catch (const std::exception& e) {  // ContractViolation and anything unforeseen: a bug
    return failed(e, code::kInternal);
  }
}

int main(int argc, char** argv) {
  mocapz::cli::back_heap_with_huge_pages();
  CLI::App app{"mocapz: compress whole motion-capture databases (ASF/AMC, BVH)"};
  app.require_subcommand(1);
  app.set_version_flag("--version", mocapz::cli::version_text);
  // The subcommands: name, help, what sets up its options, whether it writes an archive.
  struct Subcommand {
    const char* name;
    const char* help;
    mocapz::cli::Action (*make)(CLI::App&);
    bool writes_archive;
  };
  static constexpr Subcommand kSubcommands[] = {
      {"info", "Describe motion files, folders of them, or an archive", mocapz::cli::add_info, false},
      {"convert", "Convert a motion between AMC, BVH and joint-position CSV", mocapz::cli::add_convert, false},
      {"compress", "Compress every motion under folders/files into one archive", mocapz::cli::add_compress, true},
      {"extract", "Decode motions from an archive to AMC, BVH or CSV", mocapz::cli::add_extract, false},
      {"verify", "Check an archive (checksums, decoding; --against originals)", mocapz::cli::add_verify, false},
      {"sweep", "Run a grid of settings and write a results table and a rate-distortion plot", mocapz::cli::add_sweep, true},
      {"view", "Write a web page that plays a decoded motion, its joints coloured by their error", mocapz::cli::add_view, false},
  };
  struct Command {
    mocapz::cli::Action action;
    bool writes_archive;
  };
  std::map<CLI::App*, Command> commands;
  // `mocapz NAME …` with a known NAME sets up that subcommand alone (its options, checks and
  // help are the same); anything else (--help, --version, a typo) sets up all seven. All of
  // them took ≈ 0.3 ms of a one-motion extract (docs/PIPELINE.md "Process start").
  const auto named = [&](const Subcommand& c) { return argc > 1 && std::strcmp(c.name, argv[1]) == 0; };
  const bool one = std::any_of(std::begin(kSubcommands), std::end(kSubcommands), named);
  for (const Subcommand& c : kSubcommands) {
    if (one && !named(c)) continue;
    CLI::App* sub = app.add_subcommand(c.name, c.help);
    commands[sub] = {c.make(*sub), c.writes_archive};
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? mocapz::exit_code::kOk : mocapz::exit_code::kUsage;
  }
  try {
    for (auto& [sub, command] : commands) {
      if (!sub->parsed()) continue;
      const int code = command.action();
      // A command that wrote no archive leaves without the exit handlers once its work is
      // done: its files are written and closed (cli/output_folder.cpp), and the library
      // shutdowns (HDF5's, TBB's) and destructors of the process's objects took ≈ 1 ms of a
      // one-motion extract (docs/PIPELINE.md "Process start"). An archive writer's HDF5
      // file is left to HDF5's own close.
      if (kLeaveQuickly && !command.writes_archive && std::fflush(nullptr) == 0) _exit(code);
      kept_until_exit().clear();  // (before the libraries' exit handlers: HDF5's closes its files)
      return code;
    }
  } catch (const std::exception&) {
    return mocapz::cli::report_error(std::current_exception());
  }
  return mocapz::exit_code::kUsage;
}
