#include "tools/cli/calibration_recording.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <sstream>
#include <thread>

#include "daemon/supervisor/control_client.hpp"
#include "daemon/supervisor/daemon_status.hpp"
#include "drivers/sensing/calibration_pairs_csv.hpp"

namespace cellguard::tools {
namespace {

const supervisor::SpotHealth* find_spot(const supervisor::DaemonStatus& status, int id) {
  for (const supervisor::SpotHealth& s : status.spots) {
    if (s.id == id) return &s;
  }
  return nullptr;
}

}  // namespace

RecordedVolts record_spot_volts(const RecordingRequest& request, std::ostream& progress) {
  const auto timeout = std::chrono::milliseconds(static_cast<long long>(request.timeout_s * 1000.0));
  const auto period = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(request.sample_period_s));
  const auto start = std::chrono::steady_clock::now();
  const auto end = start + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                               std::chrono::duration<double>(request.seconds));
  double sum = 0.0;
  double sum_sq = 0.0;
  RecordedVolts r;
  auto next_progress = start + std::chrono::seconds(1);
  for (auto next = start; next < end; next += period) {
    std::this_thread::sleep_until(next);
    supervisor::DaemonStatus status;
    try {
      status = supervisor::request_status(request.socket, timeout);
    } catch (const supervisor::ControlClientError& e) {
      throw RecordingError(e.what());
    }
    const supervisor::SpotHealth* spot = find_spot(status, request.spot);
    if (spot == nullptr) {
      throw RecordingError("spot " + std::to_string(request.spot) + " is not in the daemon's spot table" +
                           (status.spots.empty() ? " (the daemon has no spot readings yet)" : ""));
    }
    if (spot->status == "fault" || !std::isfinite(spot->volts)) {
      ++r.faults;
    } else {
      sum += spot->volts;
      sum_sq += spot->volts * spot->volts;
      ++r.samples;
    }
    if (std::chrono::steady_clock::now() >= next_progress) {
      char line[128];
      std::snprintf(line, sizeof line, "  %.0f of %.0f s: %d samples, now %.3f V (%s)\n",
                    std::chrono::duration<double>(next_progress - start).count(), request.seconds, r.samples,
                    spot->volts, spot->status.c_str());
      progress << line << std::flush;
      next_progress += std::chrono::seconds(1);
    }
  }
  if (r.samples < request.min_samples) {
    throw RecordingError("spot " + std::to_string(request.spot) + ": only " + std::to_string(r.samples) +
                         " usable samples in " + std::to_string(r.samples + r.faults) + " (" +
                         std::to_string(r.faults) + " while the spot reported a fault); nothing recorded");
  }
  r.mean_v = sum / r.samples;
  r.stddev_v = std::sqrt(std::max(0.0, sum_sq / r.samples - r.mean_v * r.mean_v));
  return r;
}

void append_pair(const std::string& path, double distance_m, double volts) {
  sensing::PairsCsv existing;
  bool needs_newline = false;
  if (std::ifstream in(path); in) {
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::istringstream lines(text);
    try {
      existing = sensing::read_pairs_csv(lines, path);  // a file calibrate could not fit gets no more rows
    } catch (const sensing::PairsFileError& e) {
      throw RecordingError(std::string(e.what()) + " (nothing appended)");
    }
    needs_newline = !text.empty() && text.back() != '\n';
  }
  std::ofstream out(path, std::ios::app);
  if (needs_newline) out << '\n';
  if (!existing.has_header) out << "distance_m,volts\n";
  char row[64];
  std::snprintf(row, sizeof row, "%.4f,%.4f\n", existing.volts_first ? volts : distance_m,
                existing.volts_first ? distance_m : volts);
  out << row;
  out.close();
  if (!out) throw RecordingError(path + ": cannot be written");
}

}  // namespace cellguard::tools
