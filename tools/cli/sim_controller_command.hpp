#pragma once
// `cellguard sim-controller`: plays the IRC5 for the daemon over the ORCA-style link (docs/protocol.md,
// "Simulated controller"), with seeded fault injection, for a bounded time.

namespace CLI {
class App;
}

namespace cellguard::tools {

// Registers the subcommand on app. Bad options throw UsageError (exit 2); a socket that cannot be bound
// throws udp::UdpError (exit 1).
void add_sim_controller_command(CLI::App& app);

}  // namespace cellguard::tools
