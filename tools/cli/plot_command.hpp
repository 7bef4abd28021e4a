#pragma once
// `cellguard plot LOG --out FILE.png`: the paper's Fig. 11/13 layout drawn with gnuplot, four panels over
// a shared time axis: (a) spot distances, (b) CDF_n with the two release thresholds, (c) |e_ori|,
// (d) |e_pos|; medium danger shaded yellow, high red, protective stop grey.

#include <cstdint>
#include <ostream>
#include <stdexcept>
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

// The plot itself, for `cellguard plot` and `cellguard demo`.
struct PlotRequest {
  std::string log_path;
  std::string out_path;  // PNG
  int width = 1000;      // pixels, 200..10000
  int height = 1200;
  std::string title;  // empty: none
};

enum class PlotFailure : std::uint8_t {
  kBadInput,   // the log cannot be read or has no records, or the size is out of range
  kNoGnuplot,  // gnuplot is not on the PATH
  kFailed,     // gnuplot or the file system failed
};

class PlotError : public std::runtime_error {
 public:
  PlotError(PlotFailure failure, const std::string& message);
  PlotFailure failure() const noexcept { return failure_; }
  // The command's exit code: 2 for bad input, 1 otherwise.
  int exit_code() const noexcept { return failure_ == PlotFailure::kBadInput ? 2 : 1; }

 private:
  PlotFailure failure_;
};

struct PlotResult {
  std::uint64_t cycles = 0;       // records plotted
  std::string terminal;           // gnuplot's: pngcairo or png
  std::string thresholds_origin;  // where the release thresholds came from, in words
};

// Reads the log and draws the PNG with gnuplot. Notes and warnings (defaulted thresholds, a truncated or
// damaged log that is plotted up to the damage) go to `notes`, one line each, starting with `who`.
// Throws PlotError.
PlotResult write_plot(const PlotRequest& request, std::ostream& notes, const std::string& who);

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
