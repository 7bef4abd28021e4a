#pragma once
// `cellguard calibrate --spot N --pairs FILE.csv --out FILE.yaml`: fits a spot's calibration table from
// measured (distance_m, volts) pairs, prints the residuals and writes the table.

namespace CLI {
class App;
}

namespace cellguard::tools {

// Registers the subcommand on app. On bad input the callback prints one line to stderr and throws
// CLI::RuntimeError(2), which CLI11_PARSE / App::exit turn into exit code 2 without printing more.
void add_calibrate_command(CLI::App& app);

}  // namespace cellguard::tools
