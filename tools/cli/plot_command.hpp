#pragma once
// `cellguard plot LOG --out FILE.png`: the paper's Fig. 11/13 layout drawn with gnuplot, four panels over
// a shared time axis: (a) spot distances, (b) CDF_n with the two release thresholds, (c) |e_ori|,
// (d) |e_pos|; medium danger shaded yellow, high red, protective stop grey.

#include <string>

namespace CLI {
class App;
}

namespace cellguard::cyclelog {
struct LogHeader;
}

namespace cellguard::tools {

// Registers the subcommand on app. Bad input prints one line and throws CLI::RuntimeError(2); a missing
// or failing gnuplot, CLI::RuntimeError(1).
void add_plot_command(CLI::App& app);

struct ReleaseThresholds {
  double delta_th = 0.0;
  double epsilon = 0.0;
  double delta_th_f = 0.0;
  double epsilon_f = 0.0;
  std::string origin;      // where they came from, in words
  bool defaulted = false;  // neither the header nor its configuration text gave them
};

// From the header's threshold fields when they are set, else from the `controller:` section of the
// recorded configuration text (its defaults for keys it leaves out), else, when that text does not parse,
// the controller's defaults (defaulted = true).
ReleaseThresholds release_thresholds(const cyclelog::LogHeader& header);

}  // namespace cellguard::tools
