#pragma once
// `cellguard reload [--socket PATH] [--timeout S]`: asks the running daemon to reload its configuration
// and prints "applied" or "rejected: <reason>".

namespace CLI {
class App;
}

namespace cellguard::tools {

// Registers the subcommand. Exit code 0 when applied; 1 when rejected (the daemon keeps its running
// configuration) or when the daemon cannot be reached (one line on stderr).
void add_reload_command(CLI::App& app);

}  // namespace cellguard::tools
