#pragma once
// `cellguard demo`: the whole simulated cell in real time, in one process: the daemon (runtime::Daemon with
// the simulated DAQ), the simulated IRC5 on the ORCA-style link over loopback UDP, and a scenario (people,
// objects, task). Progress on stderr once per second; at the end a summary on stdout computed from the log
// the daemon wrote, and the plot of that log.

namespace CLI {
class App;
}

namespace cellguard::tools {

// Registers the subcommand on app. Bad options or files: one line, exit 2. A run that cannot start or
// fails: exit 1. Interrupted by SIGINT/SIGTERM: the cell is stopped, the summary still printed, exit 130.
void add_demo_command(CLI::App& app);

}  // namespace cellguard::tools
