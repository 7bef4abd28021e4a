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
  s.link = {"orca", "commanding", "none", "good", 0.97, 0.0012, 17, 3, 4, 9, 2, 1};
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
  control.wakeup_latency = {2e-6, 8e-6, 61e-6, 23e-6};
  control.compute = {40e-6, 55e-6, 180e-6, 90e-6};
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
