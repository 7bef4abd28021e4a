#pragma once
// A status with every member set to a distinct value, for round trips.

#include <limits>

#include "daemon/supervisor/daemon_status.hpp"

namespace cellguard::supervisor::testing {

inline DaemonStatus sample_status() {
  DaemonStatus s;
  s.state = DaemonState::running;
  s.state_detail = "";
  s.pid = 4242;
  s.uptime_s = 3725.5;
  s.version = "0.1.0";
  s.realtime_platform = "xenomai";
  s.config_path = "/etc/cellguard/cellguard.yaml";
  s.config_hash = "0123456789abcdef";
  s.link = {"orca", "commanding", "none", "good", 0.97, 0.0012, 17, 3, 4, 9, 2, 1, {}};
  s.link.path.count = 12345;
  s.link.path.receive = {8e-6, 11e-6, 60e-6, 25e-6, 10e-6};
  s.link.path.to_control = {3e-6, 6e-6, 41e-6, 15e-6, 5e-6};
  s.link.path.step = {20e-6, 35e-6, 120e-6, 60e-6, 33e-6};
  s.link.path.to_link = {2e-6, 5e-6, 33e-6, 8e-6, 4e-6};
  s.link.path.send = {18e-6, 27e-6, 90e-6, 50e-6, 25e-6};
  s.link.path.total = {60e-6, 84e-6, 300e-6, 150e-6, 80e-6};
  s.danger_level = "medium";
  s.cdf_n = 9.25;
  s.cdf_n_spot = 6;
  s.m = 1.0;
  s.f = 0.625;
  s.override_reason = "none";
  s.override_spot = -1;
  s.limited = "presence";
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double none = std::numeric_limits<double>::infinity();
  s.spots.push_back({1, "link_2", 0, "valid", "none", 1.25, 0.412, 0.004, "cell", 0.418});
  s.spots.push_back({7, "link_3", 6, "fault", "open wire", nan, nan, nan, "fault", 0.9});
  s.spots.push_back(
      {20, "link_6", 19, "nothing in range", "beyond maximum range", 0.41, 1.6, 0.012, "none", none});
  ThreadTiming control;
  control.name = "control";
  control.cycles = 900001;
  control.wakeup_latency = {2e-6, 8e-6, 61e-6, 23e-6, 7e-6};
  control.compute = {40e-6, 55e-6, 180e-6, 90e-6, 52e-6};
  control.overruns = 2;
  control.missed_messages = 5;
  control.dropped_records = 11;
  control.mode_switches = 3;
  control.last_mode_switch = "syscall";
  s.threads.push_back(control);
  ThreadTiming sensor;
  sensor.name = "sensor";
  sensor.cycles = 899990;
  sensor.wakeup_latency = {3e-6, 9e-6, 70e-6, 30e-6};
  sensor.compute = {10e-6, 12e-6, 40e-6, 20e-6};
  sensor.mode_switches = 0;
  sensor.last_mode_switch = "none";
  s.threads.push_back(sensor);
  return s;
}

}  // namespace cellguard::supervisor::testing
