#pragma once
// Test helpers for the simulated DAQ: a clock that records its sleeps, a one-post cell with two spots whose
// distances are known analytically, and the configured cell (IRB 140, the 22 spots of config/cellguard.yaml).

#include <algorithm>
#include <cstdint>
#include <memory>
#include <numbers>
#include <vector>

#include "drivers/daq/monotonic_clock.hpp"
#include "drivers/simcell/scenario_yaml.hpp"
#include "drivers/simdaq/simulated_scan_source.hpp"
#include "tests/simcell/cell_fixture.hpp"

namespace cellguard::simdaq::testing {

// Moves only when slept on or told to; remembers every deadline it was asked to sleep until.
class RecordingClock final : public daq::MonotonicClock {
 public:
  explicit RecordingClock(std::int64_t start_ns = 5'000'000'000) : now_(start_ns) { deadlines_.reserve(64); }
  std::int64_t now_ns() noexcept override { return now_; }
  void sleep_until_ns(std::int64_t deadline_ns) noexcept override {
    ++sleeps_;
    if (deadlines_.size() < deadlines_.capacity()) {
      deadlines_.push_back(deadline_ns);
    }
    now_ = std::max(now_, deadline_ns);
  }
  void advance(std::int64_t ns) noexcept { now_ += ns; }
  long sleeps() const noexcept { return sleeps_; }
  const std::vector<std::int64_t>& deadlines() const noexcept { return deadlines_; }

 private:
  std::int64_t now_;
  long sleeps_ = 0;
  std::vector<std::int64_t> deadlines_;
};

// A post from the floor to 1.5 m (radius 0.1) standing at the base, with spot 1 (channel `front_channel`) at
// 1.1 m looking along +x and spot 2 (channel `back_channel`) looking along -x. All frames are the identity at
// q = 0, so a person standing at x on the +x axis is 1.1 m up at distance x - 0.14 - 0.1 from spot 1.
struct PostCell {
  control::RobotModel robot;
  control::SpotTable spots;

  explicit PostCell(int front_channel = 0, int back_channel = 1) {
    robot.capsules.push_back(
        {control::kBaseFrame, control::Vector3(0, 0, 0), control::Vector3(0, 0, 1.5), 0.1});
    spots.spots.push_back(spot(1, front_channel, 1.0));
    spots.spots.push_back(spot(2, back_channel, -1.0));
  }

 private:
  static control::Spot spot(int id, int channel, double side) {
    control::Spot s;
    s.id = id;
    s.channel = channel;
    s.frame = control::kBaseFrame;
    s.frame_to_spot.translation() = control::Vector3(0.1 * side, 0, 1.1);
    s.frame_to_spot.linear() =
        Eigen::AngleAxisd(side * std::numbers::pi / 2, control::Vector3::UnitY()).toRotationMatrix();
    return s;
  }
};

// Noise and spikes off, so that a distance maps to one code.
inline simcell::SensorParams quiet_sensor() {
  simcell::SensorParams params;
  params.noise_v = 0.0;
  params.daq_noise_v = 0.0;
  params.spike_probability = 0.0;
  return params;
}

inline const control::CellModel& configured_cell() { return simcell::testing::cell_config().cell; }

// fixed-pose.yaml with the cell's tables and floor, as the daemon would load it.
inline simcell::Scenario fixed_pose_scenario() {
  simcell::Scenario scenario = simcell::load_scenario(simcell::testing::scenario_path("fixed-pose.yaml"));
  simcell::add_fixtures(scenario, configured_cell().obstacles);
  return scenario;
}

inline control::JointVector some_pose(double phase) {
  control::JointVector q;
  q << 0.3 * phase, -0.2 + 0.1 * phase, 0.25, 0.1, -0.4 * phase, 0.2;
  return q;
}

}  // namespace cellguard::simdaq::testing
