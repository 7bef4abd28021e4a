#pragma once
// `cellguard simulate`: the closed-loop simulation of the cell (tools/simulation/closed_loop.hpp), as fast
// as it runs, into a log (docs/log-format.md), with a summary of the run.

namespace CLI {
class App;
}

namespace cellguard::tools {

// Registers the subcommand on app. Bad options or files throw UsageError / ConfigError (exit 2); a log
// that cannot be written exits 1.
void add_simulate_command(CLI::App& app);

}  // namespace cellguard::tools
