#include "drivers/simdaq/simulated_scan_source.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>
#include <stdexcept>
#include <vector>

#include "tests/simdaq/simdaq_fixture.hpp"

namespace cellguard::simdaq {
namespace {

using testing::configured_cell;
using testing::PostCell;
using testing::quiet_sensor;
using testing::RecordingClock;

SimulatedDaqConfig free_running(std::uint64_t seed = 42) {
  SimulatedDaqConfig config;
  config.pacing = Pacing::free_running;
  config.seed = seed;
  return config;
}

std::unique_ptr<SimulatedScanSource> configured_source(const JointStateProvider& joints,
                                                       SimulatedDaqConfig config,
                                                       daq::MonotonicClock& clock) {
  const control::CellModel& cell = configured_cell();
  return std::make_unique<SimulatedScanSource>(testing::fixed_pose_scenario(), cell.spots, cell.robot, joints,
                                               std::move(config), clock);
}

TEST(SimdaqSource, InfoDescribesTheSimulatedBoard) {
  SettableJointState joints;
  RecordingClock clock;
  auto source = configured_source(joints, {}, clock);
  const daq::SourceInfo& info = source->info();
  EXPECT_EQ(info.channel_count, 22);
  EXPECT_EQ(info.period_ns, 4'000'000);
  EXPECT_TRUE(info.has_counts);
  EXPECT_TRUE(info.has_volts);
  EXPECT_EQ(info.maxdata, 4095u);
  EXPECT_EQ(info.range_min_v, 0.0);
  EXPECT_EQ(info.range_max_v, 5.0);
  EXPECT_EQ(info.calibration, daq::Calibration::linear);
  for (std::size_t i = 0; i < 22; ++i) {
    EXPECT_EQ(source->spot_of_channel(i), static_cast<int>(i)) << "scan channel " << i;
  }
}

TEST(SimdaqSource, CountsEqualTheSimulatedCellAtTheSameTimeAndPose) {
  const control::CellModel& model = configured_cell();
  const simcell::Scenario scenario = testing::fixed_pose_scenario();
  SettableJointState joints;
  RecordingClock clock;
  SimulatedScanSource source(scenario, model.spots, model.robot, joints, free_running(42), clock);
  simcell::SimulatedCell reference(scenario, model.spots, model.robot, 42);
  const daq::ConversionPolynomial linear = daq::linear_polynomial(0.0, 5.0, 4095);

  ASSERT_EQ(source.start(), daq::DaqError::ok);
  daq::Scan scan;
  long live_codes = 0;
  for (std::uint64_t n = 0; n < 3000; ++n) {  // 12 s: the person walks in with the board
    const control::JointVector q = testing::some_pose(static_cast<double>(n / 250) * 0.2);
    joints.set(q, control::JointVector::Zero());
    ASSERT_EQ(source.read_scan(scan), daq::DaqError::ok);
    ASSERT_TRUE(scan.valid);
    ASSERT_EQ(scan.channel_count, 22);
    EXPECT_DOUBLE_EQ(source.scan_time_s(n), 0.004 * static_cast<double>(n));
    const simcell::CellSample& expected =
        reference.step(source.scan_time_s(n), simcell::testing::kinematics_at(q));
    for (std::size_t i = 0; i < 22; ++i) {
      ASSERT_EQ(scan.counts[i], expected.counts[i]) << "scan " << n << " channel " << i;
      ASSERT_EQ(scan.volts[i], daq::to_physical(scan.counts[i], linear)) << "scan " << n << " channel " << i;
      live_codes += scan.counts[i] > 0 ? 1 : 0;
    }
    ASSERT_EQ(source.cell().true_min_separation(), reference.true_min_separation());
  }
  EXPECT_GT(live_codes, 3000 * 22 / 2);  // the comparison was not of empty scans
}

TEST(SimdaqSource, TimestampsAndNumbersAdvanceByThePeriod) {
  SettableJointState joints;
  joints.set(control::JointVector::Zero(), control::JointVector::Zero());
  RecordingClock clock(7'000'000'000);
  SimulatedDaqConfig config;
  config.period_ns = 2'000'000;
  auto source = configured_source(joints, config, clock);
  ASSERT_EQ(source->start(), daq::DaqError::ok);
  daq::Scan scan;
  for (std::uint64_t n = 0; n < 100; ++n) {
    ASSERT_EQ(source->read_scan(scan), daq::DaqError::ok);
    EXPECT_EQ(scan.scan_number, n);
    EXPECT_EQ(scan.timestamp_ns, 7'000'000'000 + static_cast<std::int64_t>(n) * 2'000'000);
    EXPECT_FALSE(scan.lost_before);
    EXPECT_FALSE(scan.overrun_recovery);
  }
  EXPECT_EQ(source->counters().scans_delivered, 100u);
  EXPECT_DOUBLE_EQ(source->scan_time_s(99), 0.198);
}

TEST(SimdaqSource, NoJointStateGivesInvalidScansNeverCounts) {
  SettableJointState joints;
  RecordingClock clock;
  auto source = configured_source(joints, free_running(), clock);
  ASSERT_EQ(source->start(), daq::DaqError::ok);
  daq::Scan scan;
  // Stale data in out must not survive into the placeholder.
  scan.counts.fill(1234);
  for (int n = 0; n < 50; ++n) {
    ASSERT_EQ(source->read_scan(scan), daq::DaqError::ok);
    EXPECT_FALSE(scan.valid);
    EXPECT_EQ(scan.scan_number, static_cast<std::uint64_t>(n));
    for (std::size_t i = 0; i < 22; ++i) {
      EXPECT_EQ(scan.counts[i], 0);
      EXPECT_TRUE(std::isnan(scan.volts[i]));
    }
  }
  EXPECT_EQ(source->scans_without_joint_state(), 50u);

  joints.set(control::JointVector::Zero(), control::JointVector::Zero());
  ASSERT_EQ(source->read_scan(scan), daq::DaqError::ok);
  EXPECT_TRUE(scan.valid);
  EXPECT_EQ(scan.scan_number, 50u);

  joints.clear();
  ASSERT_EQ(source->read_scan(scan), daq::DaqError::ok);
  EXPECT_FALSE(scan.valid);

  // A corrupt pose is no pose: NaN joint angles would make every ray miss ("nothing in range").
  control::JointVector q = control::JointVector::Zero();
  q[2] = std::numeric_limits<double>::quiet_NaN();
  joints.set(q, control::JointVector::Zero());
  ASSERT_EQ(source->read_scan(scan), daq::DaqError::ok);
  EXPECT_FALSE(scan.valid);
  control::JointVector qd = control::JointVector::Zero();
  qd[0] = std::numeric_limits<double>::infinity();
  joints.set(control::JointVector::Zero(), qd);
  ASSERT_EQ(source->read_scan(scan), daq::DaqError::ok);
  EXPECT_FALSE(scan.valid);
  EXPECT_EQ(source->scans_without_joint_state(), 53u);
  EXPECT_EQ(source->counters().scans_delivered, 54u);
}

TEST(SimdaqSource, PersonWalkingIntoARayRaisesThatChannel) {
  PostCell post;
  simcell::Scenario scenario;
  simcell::PersonSpec person = simcell::testing::standing_person("walker", {3.0, 0.0});
  person.path.start_s = 1.0;
  person.path.speed_mps = 0.5;
  person.path.waypoints.push_back({Eigen::Vector2d(0.5, 0.0), 0.0, 0.0});  // arrives at t = 6 s
  scenario.people.push_back(person);
  SettableJointState joints;
  joints.set(control::JointVector::Zero(), control::JointVector::Zero());
  RecordingClock clock;
  SimulatedDaqConfig config = free_running();
  config.sensor = quiet_sensor();
  SimulatedScanSource source(scenario, post.spots, post.robot, joints, config, clock);
  ASSERT_EQ(source.start(), daq::DaqError::ok);

  // Channel 0 (spot 1, facing the walker) at these times; the person is at x = 3 - 0.5 (t - 1).
  const std::vector<double> times = {0.5, 4.6, 5.4, 6.5};
  const std::vector<double> distances = {simcell::kNoHit, 1.2 - 0.24, 0.8 - 0.24, 0.5 - 0.24};
  std::vector<std::uint16_t> front;
  std::vector<double> front_volts;
  std::uint16_t back_first = 0;
  daq::Scan scan;
  for (std::uint64_t n = 0; front.size() < times.size(); ++n) {
    ASSERT_EQ(source.read_scan(scan), daq::DaqError::ok);
    ASSERT_TRUE(scan.valid);
    if (n == 0) {
      back_first = scan.counts[1];
    }
    EXPECT_EQ(scan.counts[1], back_first) << "the back spot sees nobody, scan " << n;
    if (std::abs(source.scan_time_s(n) - times[front.size()]) < 1e-9) {
      const double truth = source.cell().last().true_distance_m[0];
      if (std::isinf(distances[front.size()])) {
        EXPECT_TRUE(std::isinf(truth));
      } else {
        EXPECT_NEAR(truth, distances[front.size()], 1e-9);
      }
      front.push_back(scan.counts[0]);
      front_volts.push_back(scan.volts[0]);
    }
  }
  for (std::size_t k = 1; k < front.size(); ++k) {
    EXPECT_GT(front[k], front[k - 1]) << "closer must read higher, t = " << times[k];
    EXPECT_GT(front_volts[k], front_volts[k - 1]);
  }
  EXPECT_NEAR(front_volts.front(), 0.40, 0.01);  // nothing in range
  EXPECT_GT(front_volts.back(), 1.8);            // 26 cm: near the top of the curve
}

TEST(SimdaqSource, ChannelsFollowTheSpotTableWiring) {
  // Spot 1 (front) on board channel 5, spot 2 (back) on channel 2, nothing on channel 7.
  PostCell post(5, 2);
  simcell::Scenario scenario;
  scenario.people.push_back(simcell::testing::standing_person("p", {1.0, 0.0}));
  SettableJointState joints;
  joints.set(control::JointVector::Zero(), control::JointVector::Zero());
  RecordingClock clock;
  SimulatedDaqConfig config = free_running();
  config.sensor = quiet_sensor();
  config.channels = {2, 5, 7};
  SimulatedScanSource wired(scenario, post.spots, post.robot, joints, config, clock);
  EXPECT_EQ(wired.info().channel_count, 3);
  EXPECT_EQ(wired.spot_of_channel(0), 1);
  EXPECT_EQ(wired.spot_of_channel(1), 0);
  EXPECT_EQ(wired.spot_of_channel(2), -1);

  config.channels.clear();  // default: spot table order
  SimulatedScanSource in_spot_order(scenario, post.spots, post.robot, joints, config, clock);
  EXPECT_EQ(in_spot_order.info().channel_count, 2);
  EXPECT_EQ(in_spot_order.spot_of_channel(0), 0);

  ASSERT_EQ(wired.start(), daq::DaqError::ok);
  ASSERT_EQ(in_spot_order.start(), daq::DaqError::ok);
  daq::Scan a;
  daq::Scan b;
  for (int n = 0; n < 20; ++n) {  // past the sensors' first update
    ASSERT_EQ(wired.read_scan(a), daq::DaqError::ok);
    ASSERT_EQ(in_spot_order.read_scan(b), daq::DaqError::ok);
  }
  EXPECT_EQ(a.counts[1], b.counts[0]);  // the front spot, which sees the person
  EXPECT_EQ(a.counts[0], b.counts[1]);  // the back spot
  EXPECT_GT(a.counts[1], a.counts[0]);
  EXPECT_EQ(a.counts[2], 0);  // an unwired input reads like an open wire
  EXPECT_EQ(a.volts[2], 0.0);
}

TEST(SimdaqSource, SameSeedSameScansOtherSeedOtherScans) {
  const auto run = [](std::uint64_t seed) {
    SettableJointState joints;
    RecordingClock clock;
    auto source = configured_source(joints, free_running(seed), clock);
    EXPECT_EQ(source->start(), daq::DaqError::ok);
    std::vector<std::uint16_t> all;
    daq::Scan scan;
    for (int n = 0; n < 2000; ++n) {
      joints.set(testing::some_pose(n * 0.001), control::JointVector::Zero());
      EXPECT_EQ(source->read_scan(scan), daq::DaqError::ok);
      all.insert(all.end(), scan.counts.begin(), scan.counts.begin() + scan.channel_count);
      all.push_back(static_cast<std::uint16_t>(scan.timestamp_ns / 1'000'000));
    }
    return all;
  };
  const auto a = run(42);
  EXPECT_EQ(a, run(42));
  EXPECT_NE(a, run(43));
}

TEST(SimdaqSource, RestartRepeatsTheRunFromScanZero) {
  SettableJointState joints;
  joints.set(testing::some_pose(0.5), control::JointVector::Zero());
  RecordingClock clock;
  auto source = configured_source(joints, free_running(), clock);
  const auto run = [&] {
    EXPECT_EQ(source->start(), daq::DaqError::ok);
    std::vector<std::uint16_t> all;
    daq::Scan scan;
    for (int n = 0; n < 500; ++n) {
      EXPECT_EQ(source->read_scan(scan), daq::DaqError::ok);
      EXPECT_EQ(scan.scan_number, static_cast<std::uint64_t>(n));
      all.insert(all.end(), scan.counts.begin(), scan.counts.begin() + scan.channel_count);
    }
    return all;
  };
  const auto first = run();
  clock.advance(1'000'000'000);
  EXPECT_EQ(first, run());
}

TEST(SimdaqSource, NotRunningBeforeStartAndAfterStop) {
  SettableJointState joints;
  joints.set(control::JointVector::Zero(), control::JointVector::Zero());
  RecordingClock clock;
  auto source = configured_source(joints, free_running(), clock);
  daq::Scan scan;
  EXPECT_EQ(source->read_scan(scan), daq::DaqError::not_running);
  ASSERT_EQ(source->start(), daq::DaqError::ok);
  EXPECT_EQ(source->read_scan(scan), daq::DaqError::ok);
  source->stop();
  EXPECT_EQ(source->read_scan(scan), daq::DaqError::not_running);
  source->stop();  // harmless twice
  EXPECT_EQ(source->counters().scans_delivered, 1u);
  EXPECT_EQ(source->error_message(), "simulated DAQ: no error");
}

TEST(SimdaqSource, RefusesInconsistentConfiguration) {
  PostCell post;
  SettableJointState joints;
  RecordingClock clock;
  const auto build = [&](SimulatedDaqConfig config, control::SpotTable spots) {
    SimulatedScanSource source(simcell::Scenario{}, std::move(spots), post.robot, joints, config, clock);
  };
  SimulatedDaqConfig zero_period;
  zero_period.period_ns = 0;
  EXPECT_THROW(build(zero_period, post.spots), std::invalid_argument);
  SimulatedDaqConfig twice;
  twice.channels = {0, 1, 0};
  EXPECT_THROW(build(twice, post.spots), std::invalid_argument);
  SimulatedDaqConfig no_such_channel;
  no_such_channel.channels = {0, 64};
  EXPECT_THROW(build(no_such_channel, post.spots), std::invalid_argument);
  SimulatedDaqConfig too_many;
  for (unsigned c = 0; c <= daq::kMaxChannels; ++c) {
    too_many.channels.push_back(c);
  }
  EXPECT_THROW(build(too_many, post.spots), std::invalid_argument);
  EXPECT_THROW(build({}, control::SpotTable{}), std::invalid_argument);  // no spots, no channels
  EXPECT_NO_THROW(build({}, post.spots));
}

}  // namespace
}  // namespace cellguard::simdaq
