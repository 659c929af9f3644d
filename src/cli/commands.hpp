// One function per subcommand: each registers its options on the CLI11 app and returns
// the action to run when the subcommand is chosen.
#pragma once
#include <CLI/CLI.hpp>
#include <functional>

namespace mocapz::cli {

using Action = std::function<int()>;

Action add_info(CLI::App& app);
Action add_convert(CLI::App& app);

}  // namespace mocapz::cli
