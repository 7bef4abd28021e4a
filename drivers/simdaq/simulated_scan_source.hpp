#pragma once
// The simulated DAQ backend: a ScanSource whose scans are the counts the PCI-6071E would read from the
// simulated cell (people, objects, the robot's own links, the Sharp sensor model) with the robot at its
// latest joint state. Paced like the board (scan n due at start + n x period, absolute sleeps on a
// MonotonicClock) or free-running for the offline closed-loop simulator (no sleeping; time advances one
// period per scan).

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "control/kinematics.hpp"
#include "control/robot_model.hpp"
#include "control/spot_geometry.hpp"
#include "drivers/daq/conversion.hpp"
#include "drivers/daq/daq_config.hpp"
#include "drivers/daq/monotonic_clock.hpp"
#include "drivers/daq/scan_source.hpp"
#include "drivers/simcell/scenario.hpp"
#include "drivers/simcell/simulated_cell.hpp"
#include "drivers/simdaq/joint_state_provider.hpp"

namespace cellguard::simdaq {

enum class Pacing : std::uint8_t {
  real_time,     // read_scan sleeps until the scan is due, like the board's scan clock
  free_running,  // read_scan never sleeps: as fast as the consumer asks (`cellguard simulate`)
};

struct SimulatedDaqConfig {
  std::int64_t period_ns = 4'000'000;  // 250 Hz, as the board
  Pacing pacing = Pacing::real_time;
  // Board channels in scan order, as DaqConfig::channels: scan channel i reads the spot wired to
  // channels[i]. Empty: the spots' channels in spot table order, so that scan channel i is spot i (the
  // order sensing::SpotProcessor expects). A channel no spot is wired to reads 0 V, an open input.
  std::vector<unsigned> channels;
  // A paced scan read more than this after it was due is flagged late (the consumer fell behind).
  std::int64_t late_threshold_ns = 8'000'000;
  std::uint64_t seed = 1;          // of the sensor model's noise, spikes and update phases
  simcell::SensorParams sensor{};  // sensor model and the DAQ range (0..5 V, 12 bit)
};

// The board's noise per sample by its analogue reference (docs/daq.md, "Wiring"). The reference facts of the
// PCI-6071E (docs/hardware.md) give its modes, not its noise; these are the model's figures. RSE reads each
// spot against the board's analogue ground, so the voltage between the robot's and the cell PC's ground
// (the LED's pulsed return current in the shared cable ground) adds to every sample: the 1.5 mV the model
// has always used (1.2 LSB of the 0..5 V range). NRSE reads against AISENSE, tied to the spots' ground at the
// robot, which removes the ground offset between the two ends but not the return current's drop along the
// shared ground. Differential reads each output against its own sensor's ground: what remains is the
// board's own input noise and quantisation (0.35 mV rms at 1.22 mV per code), 0.5 LSB.
inline constexpr double kNoiseRse = 0.0015;   // V rms per sample
inline constexpr double kNoiseNrse = 0.0011;  // V rms per sample
inline constexpr double kNoiseDiff = 0.0006;  // V rms per sample
[[nodiscard]] simcell::SensorParams sensor_params(daq::Aref reference) noexcept;

class SimulatedScanSource final : public daq::ScanSource {
 public:
  // Builds the simulated cell (scenario, spot table and robot are copied). joints and clock must outlive
  // the source. Throws std::invalid_argument when the configuration is inconsistent (period, channels) or
  // the cell cannot be built (see SimulatedCell). Large: construct it on the heap, off the real-time path.
  SimulatedScanSource(simcell::Scenario scenario, control::SpotTable spots, control::RobotModel robot,
                      const JointStateProvider& joints, SimulatedDaqConfig config = {},
                      daq::MonotonicClock& clock = daq::system_monotonic_clock());

  // Scan 0 is due now; the scenario starts again at simulated time 0 (the cell is rebuilt, so a restart
  // repeats the same noise).
  daq::DaqError start() override;
  void stop() noexcept override { running_ = false; }
  // Scan n: sleeps until start + n x period (real_time), reads the latest joint state and steps the cell to
  // simulated time n x period. Without a joint state (or with a non-finite one) it hands out the invalid
  // placeholder: counts computed for some other pose would look like a clear cell.
  daq::DaqError read_scan(daq::Scan& out) noexcept override;

  const daq::SourceInfo& info() const noexcept override { return info_; }
  const daq::SourceCounters& counters() const noexcept override { return counters_; }
  std::string error_message() const override;

  // Scenario time of scan n, in seconds.
  double scan_time_s(std::uint64_t scan_number) const noexcept {
    return static_cast<double>(static_cast<std::int64_t>(scan_number) * config_.period_ns) * 1e-9;
  }
  // Placeholders handed out because no usable joint state was available.
  std::uint64_t scans_without_joint_state() const noexcept { return scans_without_joint_state_; }
  // The scenario the cell runs (its people, objects, faults, and the cell's fixtures added).
  const simcell::Scenario& scenario() const noexcept { return scenario_; }
  // The cell as of the last scan (ground truth for tests and the simulator's reports).
  const simcell::SimulatedCell& cell() const noexcept { return *cell_; }
  // Scan channel -> spot table index, -1 for a channel without a spot.
  int spot_of_channel(std::size_t scan_channel) const noexcept { return spot_of_channel_[scan_channel]; }

 private:
  void fill_counts(const simcell::CellSample& sample, daq::Scan& out) const noexcept;

  simcell::Scenario scenario_;
  control::SpotTable spots_;
  control::RobotModel robot_;
  const JointStateProvider& joints_;
  SimulatedDaqConfig config_;
  daq::MonotonicClock& clock_;

  std::optional<simcell::SimulatedCell> cell_;
  std::array<int, daq::kMaxChannels> spot_of_channel_{};
  daq::ConversionPolynomial to_volts_{};
  daq::SourceInfo info_{};
  daq::SourceCounters counters_{};

  control::KinematicsData kinematics_{};
  JointState joint_state_{};
  std::int64_t start_ns_ = 0;
  std::uint64_t next_scan_ = 0;
  std::uint64_t scans_without_joint_state_ = 0;
  bool running_ = false;
  bool started_before_ = false;
  daq::DaqError last_error_ = daq::DaqError::ok;
  std::string last_error_detail_;
};

}  // namespace cellguard::simdaq
