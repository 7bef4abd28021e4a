#include "tools/cli/calibrate_command.hpp"

#include <CLI/CLI.hpp>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>

#include "daemon/supervisor/control_protocol.hpp"
#include "drivers/sensing/calibration_fit.hpp"
#include "drivers/sensing/calibration_pairs_csv.hpp"
#include "drivers/sensing/calibration_yaml.hpp"
#include "drivers/sensing/sensing_config.hpp"
#include "drivers/sensing/spot_count.hpp"
#include "tools/cli/calibration_recording.hpp"
#include "tools/cli/control_socket_options.hpp"

namespace cellguard::tools {
namespace {

constexpr int kExitBadInput = 2;

constexpr int kExitUnusable = 1;  // --record: the daemon or the spot gave nothing usable

struct CalibrateOptions {
  int spot = -1;
  std::string pairs_path;
  std::string out_path;
  sensing::FitOptions fit;
  // --record
  bool record = false;
  double distance_m = 0.0;
  double seconds = 3.0;
  std::string socket = supervisor::kDefaultSocketPath;
  double timeout_s = 10.0;
};

[[noreturn]] void refuse(const std::string& message) {
  std::cerr << "cellguard calibrate: " << message << '\n';
  throw CLI::RuntimeError(kExitBadInput);
}

std::string fixed(double value, int decimals) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*f", decimals, value);
  return buffer;
}

void print_report(const CalibrateOptions& options, const sensing::FitResult& fit) {
  std::cout << "spot " << options.spot << ": " << fit.residuals.size() << " pairs at " << fit.setpoints
            << " distances -> " << fit.table.size() << " table nodes (" << fit.pooled_setpoints
            << " pooled within the " << fixed(options.fit.monotone_tolerance_v, 3) << " V noise tolerance)\n";
  std::cout << "  line  distance_m    volts  table_m  residual_mm  volts_residual_mV\n";
  for (const sensing::PairResidual& r : fit.residuals) {
    std::printf("  %4d  %10.4f  %7.4f  %7.4f  %11.1f  %17.1f\n", r.pair.line, r.pair.distance_m, r.pair.volts,
                r.pair.distance_m + r.distance_residual_m, r.distance_residual_m * 1e3,
                r.volts_residual_v * 1e3);
  }
  std::cout << "RMS residual " << fixed(fit.rms_residual_m * 1e3, 1) << " mm, largest "
            << fixed(fit.max_abs_residual_m * 1e3, 1) << " mm\n";
  const sensing::SensingConfig defaults;
  if (fit.table.near_distance_m() > defaults.min_range_m ||
      fit.table.far_distance_m() < defaults.max_range_m) {
    std::cout << "note: the table covers " << fixed(fit.table.near_distance_m(), 3) << ".."
              << fixed(fit.table.far_distance_m(), 3) << " m; the sensing range (default "
              << fixed(defaults.min_range_m, 2) << ".." << fixed(defaults.max_range_m, 2)
              << " m) must lie inside it or the daemon refuses the table\n";
  }
}

// One pair from the running daemon: the spot's volts averaged while the target stands at --distance.
void run_record(const CalibrateOptions& options) {
  if (!(options.distance_m > 0.0 && options.distance_m <= 3.0)) {
    refuse("--distance " + fixed(options.distance_m, 3) + ": give the target's distance in metres, (0, 3]");
  }
  if (!(options.seconds >= 0.5 && options.seconds <= 600.0)) refuse("--seconds must be 0.5 to 600");
  if (!options.out_path.empty()) refuse("--out fits a table; with --record give --pairs only, then fit");
  RecordingRequest request;
  request.socket = options.socket;
  request.timeout_s = options.timeout_s;
  request.spot = options.spot;
  request.seconds = options.seconds;
  request.min_samples = std::max(3, static_cast<int>(options.seconds / request.sample_period_s / 2.0));
  std::cout << "spot " << options.spot << " at " << fixed(options.distance_m, 3)
            << " m: averaging its volts for " << fixed(options.seconds, 1) << " s\n";
  try {
    const RecordedVolts v = record_spot_volts(request, std::cout);
    append_pair(options.pairs_path, options.distance_m, v.mean_v);
    std::cout << "recorded " << fixed(options.distance_m, 4) << " m, " << fixed(v.mean_v, 4) << " V (sd "
              << fixed(v.stddev_v * 1e3, 1) << " mV over " << v.samples << " samples"
              << (v.faults > 0 ? ", " + std::to_string(v.faults) + " fault samples left out" : std::string())
              << ") -> " << options.pairs_path << '\n'
              << "next: another distance, or fit: cellguard calibrate --spot " << options.spot << " --pairs "
              << options.pairs_path << " --out TABLE.yaml\n";
  } catch (const RecordingError& e) {
    std::cerr << "cellguard calibrate: " << e.what() << '\n';
    throw CLI::RuntimeError(kExitUnusable);
  }
}

void run_calibrate(const CalibrateOptions& options) {
  if (options.spot < 0 || options.spot > sensing::kMaxSpotId) {
    refuse("--spot " + std::to_string(options.spot) + " is not a spot id 0.." +
           std::to_string(sensing::kMaxSpotId) + " (the spot table's id)");
  }
  if (options.record) {
    run_record(options);
    return;
  }
  if (options.out_path.empty()) refuse("--out: the calibration table to write is needed (or --record)");
  std::ifstream in(options.pairs_path);
  if (!in) {
    refuse(options.pairs_path + ": cannot be read");
  }
  std::vector<sensing::MeasuredPair> pairs;
  try {
    pairs = sensing::parse_pairs_csv(in, options.pairs_path);
  } catch (const sensing::PairsFileError& e) {
    refuse(e.what());
  }

  std::unique_ptr<sensing::FitResult> fit;
  try {
    fit = std::make_unique<sensing::FitResult>(sensing::fit_calibration(pairs, options.fit));
  } catch (const sensing::FitError& e) {
    refuse(options.pairs_path + ": " + e.what());
  }
  print_report(options, *fit);

  std::ostringstream text;
  const sensing::CalibrationFile file{options.spot, fit->table};
  sensing::write_calibration(text, file,
                             "Calibration of spot " + std::to_string(options.spot) +
                                 ", fitted by `cellguard " + "calibrate` from " + options.pairs_path + "\n" +
                                 std::to_string(fit->residuals.size()) + " pairs, RMS residual " +
                                 fixed(fit->rms_residual_m * 1e3, 1) + " mm");
  try {
    (void)sensing::parse_calibration(text.str(), options.out_path);  // what the daemon will read back
  } catch (const sensing::CalibrationFileError& e) {
    refuse(std::string("the fitted table would not load: ") + e.what());
  }

  // Write beside the target and rename, so that a failed write never leaves half a table behind.
  const std::string temporary = options.out_path + ".tmp";
  {
    std::ofstream out(temporary, std::ios::trunc);
    out << text.str();
    out.close();
    if (!out) {
      std::error_code ignored;
      std::filesystem::remove(temporary, ignored);
      refuse(options.out_path + ": cannot be written");
    }
  }
  std::error_code error;
  std::filesystem::rename(temporary, options.out_path, error);
  if (error) {
    std::error_code ignored;
    std::filesystem::remove(temporary, ignored);
    refuse(options.out_path + ": cannot be written (" + error.message() + ")");
  }
  std::cout << "wrote " << options.out_path << '\n';
}

}  // namespace

void add_calibrate_command(CLI::App& app) {
  auto options = std::make_shared<CalibrateOptions>();
  CLI::App* command = app.add_subcommand(
      "calibrate",
      "Fit a spot's calibration table from measured (distance, voltage) pairs; with --record, measure one "
      "pair on the running daemon first");
  command
      ->add_option("--spot", options->spot,
                   "the spot's id, as in the spot table (the table is refused for any other spot)")
      ->required();
  command
      ->add_option("--pairs", options->pairs_path,
                   "CSV: a header naming the columns (distance_m,volts or volts,distance_m), then one row "
                   "per measurement (--record appends to it, creating it with its header)")
      ->required();
  command->add_option("--out", options->out_path, "Calibration table to write (YAML)");
  command->add_flag("--record", options->record,
                    "Average the spot's live volts on the running daemon and append the pair to --pairs");
  command->add_option("--distance", options->distance_m, "--record: the target's distance from the spot (m)");
  command->add_option("--seconds", options->seconds, "--record: averaging time (s)")->capture_default_str();
  add_control_socket_options(*command, options->socket, options->timeout_s);
  command
      ->add_option("--bin-width", options->fit.bin_width_m,
                   "Pairs within this distance (m) of each other are one setpoint")
      ->capture_default_str();
  command
      ->add_option("--tolerance", options->fit.monotone_tolerance_v,
                   "Largest non-monotone deviation (V) put down to noise")
      ->capture_default_str();
  command->callback([options] { run_calibrate(*options); });
}

}  // namespace cellguard::tools
