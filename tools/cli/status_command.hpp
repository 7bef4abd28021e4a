#pragma once
// `cellguard status [--json] [--socket PATH] [--timeout S]`: asks the running daemon for its status over
// the control socket and prints it for a person, or as JSON (schema cellguard-status/1).

namespace CLI {
class App;
}

namespace cellguard::tools {

// Registers the subcommand. Exit code 0 with the status printed; when the daemon cannot be reached or
// answers badly, one line on stderr and CLI::RuntimeError(1).
void add_status_command(CLI::App& app);

}  // namespace cellguard::tools
