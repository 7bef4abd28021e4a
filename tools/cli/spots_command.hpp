#pragma once

#include <CLI/CLI.hpp>

namespace cellguard::tools {

// `cellguard spots [--watch] [--count N] [--json]`: per spot of the running daemon its id, link, channel,
// volts, distance, fate and the range the cell model expects, for commissioning.
void add_spots_command(CLI::App& app);

}  // namespace cellguard::tools
