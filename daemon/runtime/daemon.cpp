#include "daemon/runtime/daemon.hpp"

#include <spdlog/spdlog.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <thread>
#include <utility>

#include "control/build_info.hpp"
#include "daemon/config/controller_config.hpp"
#include "daemon/config/daemon_config.hpp"
#include "daemon/config/daq_wiring.hpp"
#include "daemon/config/sensing_setup.hpp"
#include "daemon/config/yaml_reader.hpp"
#include "daemon/handoff/latest_value.hpp"
#include "daemon/handoff/snapshot.hpp"
#include "daemon/handoff/spsc_ring.hpp"
#include "daemon/plant/metrics_server.hpp"
#include "daemon/plant/mqtt_publisher.hpp"
#include "daemon/plant/prometheus_text.hpp"
#include "daemon/rt/monotonic_clock.hpp"
#include "daemon/rt/realtime_setup.hpp"
#include "daemon/rt/thread_stats.hpp"
#include "daemon/rt/wake_signal.hpp"
#include "daemon/runtime/control_loop.hpp"
#include "daemon/runtime/daemon_logger.hpp"
#include "daemon/runtime/fault_injecting_source.hpp"
#include "daemon/runtime/handoff_types.hpp"
#include "daemon/runtime/link_loop.hpp"
#include "daemon/runtime/log_header.hpp"
#include "daemon/runtime/recorded_scans.hpp"
#include "daemon/runtime/recorder.hpp"
#include "daemon/runtime/sensor_loop.hpp"
#include "daemon/runtime/testing/daemon_test_access.hpp"
#include "daemon/supervisor/control_protocol.hpp"
#include "daemon/supervisor/control_server.hpp"
#include "daemon/supervisor/reload.hpp"
#include "daemon/supervisor/signal_set.hpp"
#include "daemon/supervisor/supervisor_loop.hpp"
#include "daemon/supervisor/systemd_notifier.hpp"
#include "daemon/supervisor/watchdog.hpp"
#include "daemon/view/view_frames.hpp"
#include "daemon/view/view_people.hpp"
#include "daemon/view/view_server.hpp"
#include "drivers/cyclelog/log_codes.hpp"
#include "drivers/daq/comedi_scan_source.hpp"
#include "drivers/daq/comedilib_api.hpp"
#include "drivers/daq/replay_scan_source.hpp"
#include "drivers/orca/joint_conversion.hpp"
#include "drivers/orca/link_quality.hpp"
#include "drivers/simcell/scenario_yaml.hpp"
#include "drivers/simdaq/joint_state_provider.hpp"
#include "drivers/simdaq/simulated_scan_source.hpp"
#include "drivers/udp/udp_socket.hpp"

namespace cellguard::runtime {
namespace {

using Clock = std::chrono::steady_clock;

// The simulated cell sees the robot where the controller last reported it.
class LinkJointState final : public simdaq::JointStateProvider {
 public:
  explicit LinkJointState(const handoff::LatestValue<RobotSample>& robot) : robot_(robot) {}
  bool latest(simdaq::JointState& out) const noexcept override {
    handoff::Sample<RobotSample> sample;
    if (!robot_.try_read(sample) || !sample.valid()) return false;
    out.q = orca::to_control(sample.value.state.q);
    out.qd = orca::to_control(sample.value.state.qd);
    out.timestamp_ns = sample.timestamp_ns;
    return true;
  }

 private:
  const handoff::LatestValue<RobotSample>& robot_;
};

rt::ThreadPolicy policy(const char* name, const config::ThreadSettings& settings) {
  rt::ThreadPolicy p;
  p.name = name;
  p.priority = settings.priority;
  if (settings.cpu >= 0) p.cpus = {settings.cpu};
  p.stack_size = std::max<std::size_t>(settings.stack_size, 128 * 1024);
  p.prefault_stack = p.stack_size / 2;
  return p;
}

orca::LinkConfig link_config(const config::LinkSettings& settings, const control::RobotModel& robot) {
  orca::LinkConfig c;
  c.controller_address = udp::parse_address(settings.peer_address, "0").ip;
  c.controller_port = settings.peer_port;
  c.period_us = static_cast<std::int32_t>(std::lround(settings.period * 1e6));
  c.timeout_periods = settings.timeout_periods();
  c.max_bad_in_a_row = settings.max_bad_in_a_row;
  for (std::size_t i = 0; i < orca::kJoints; ++i) c.max_joint_speed[i] = robot.joints[i].max_velocity;
  if (const std::string_view problem = orca::validate(c); !problem.empty()) {
    throw config::ConfigError("daemon.link: " + std::string(problem));
  }
  return c;
}

LinkLoopConfig link_loop_config(const config::LinkSettings& settings,
                                const control::ControllerConfig& config) {
  LinkLoopConfig c;
  c.link = link_config(settings, config.cell.robot);
  for (std::size_t i = 0; i < orca::kJoints; ++i) {
    c.max_acceleration[i] = config.params.max_acceleration[static_cast<Eigen::Index>(i)];
  }
  c.max_late_answers = settings.max_late_answers;
  c.wire.protocol = settings.protocol == config::LinkProtocol::egm ? WireProtocol::egm : WireProtocol::orca;
  c.wire.egm_speed_ref = settings.send_speed_ref;
  c.wire.egm_speed_filter_s = settings.speed_filter;
  return c;
}

daq::DaqConfig comedi_config(const config::DaqSettings& settings) {
  daq::DaqConfig c;
  const config::DaqDevice board = settings.boards().front();
  c.device = board.device;
  c.subdevice = settings.subdevice;
  c.channels = board.channels;
  c.period_ns = static_cast<std::int64_t>(std::llround(settings.sample_period * 1e9));
  c.scan_time_ns = static_cast<std::int64_t>(std::llround(board.scan_time * 1e9));
  c.aref = static_cast<daq::Aref>(settings.aref);
  c.range_min_v = settings.range_min;
  c.range_max_v = settings.range_max;
  if (settings.range_index >= 0) {
    c.range_policy = daq::RangePolicy::fixed_index;
    c.range_index = static_cast<unsigned>(settings.range_index);
  }
  return c;
}

supervisor::DurationStats durations(const rt::LatencyHistogram& h) {
  supervisor::DurationStats d;
  d.min_s = static_cast<double>(h.min_ns()) * 1e-9;
  d.mean_s = h.mean_ns() * 1e-9;
  d.max_s = static_cast<double>(h.max_ns()) * 1e-9;
  d.p99_s = static_cast<double>(h.percentile_ns(0.99)) * 1e-9;
  d.p50_s = static_cast<double>(h.percentile_ns(0.5)) * 1e-9;
  return d;
}

supervisor::StatePath state_path(const StatePathTiming& t) {
  supervisor::StatePath p;
  p.count = t.total.count();
  p.receive = durations(t.receive);
  p.to_control = durations(t.to_control);
  p.step = durations(t.step);
  p.to_link = durations(t.to_link);
  p.send = durations(t.send);
  p.total = durations(t.total);
  return p;
}

// status()'s parts, each from the hand-off its thread publishes.

// The link thread's state and counters; "idle" before its first status.
supervisor::LinkSummary link_summary(config::LinkProtocol protocol,
                                     const handoff::LatestValue<LinkStatusSample>& status) {
  supervisor::LinkSummary summary;
  summary.protocol = config::to_string(protocol);
  handoff::Sample<LinkStatusSample> link;
  if (!status.try_read(link) || !link.valid()) {
    summary.state = "idle";
    summary.fault = "none";
    summary.quality = "poor";
    return summary;
  }
  summary.state = std::string(orca::to_text(link.value.state));
  summary.fault = std::string(orca::to_text(link.value.fault));
  summary.quality = std::string(orca::to_text(link.value.quality.grade));
  summary.success_rate = link.value.quality.success_rate;
  summary.rtt_mean_s = link.value.quality.rtt_mean_us == orca::kNoRoundTrip
                           ? std::nan("")
                           : static_cast<double>(link.value.quality.rtt_mean_us) * 1e-6;
  summary.missed_periods = link.value.counters.missed_periods;
  const auto& c = link.value.counters;
  summary.dropped_datagrams =
      c.wrong_source + c.malformed + c.wrong_session + c.stale + c.seq_jumps + c.not_finite;
  summary.late_answers = link.value.late_answers;
  summary.held_answers = link.value.held_answers;
  summary.send_failures = link.value.send_failures;
  summary.peer_filter_failures = link.value.peer_filter_failures;
  summary.path = state_path(link.value.path);
  return summary;
}

// The control thread's level, factors and spots (named by their ids in `cell`'s spot table); danger level
// "stop" before its first status.
void add_control_status(supervisor::DaemonStatus& s, const handoff::LatestValue<ControlStatus>& status,
                        const control::CellModel& cell) {
  handoff::Sample<ControlStatus> control;
  if (!status.try_read(control) || !control.valid()) {
    s.danger_level = "stop";
    return;
  }
  const ControlStatus& c = control.value;
  s.danger_level = control::to_string(c.level);
  s.cdf_n = c.cdf_n;
  s.m = c.m;
  s.f = c.f;
  s.override_reason = control::to_string(c.override_reason);
  char reasons[32];
  control::limit_reasons_text(c.limit_reasons, reasons, sizeof reasons);
  s.limited = reasons;
  if (!c.robot_state_seen) s.state_detail = "waiting for the robot controller";
  const auto& spots = cell.spots.spots;
  s.override_spot = cell.spots.id_at(c.override_spot);
  s.cdf_n_spot = cell.spots.id_at(c.cdf_n_spot);
  for (std::uint32_t i = 0; i < c.spot_count && i < spots.size(); ++i) {
    supervisor::SpotHealth h;
    h.id = spots[i].id;
    h.link = cell.robot.frame_names[static_cast<std::size_t>(spots[i].frame)];
    h.channel = spots[i].channel;
    h.status = sensing::to_string(c.spots[i].status);
    h.reason = sensing::to_string(c.spots[i].reason);
    h.volts = c.spots[i].volts;
    h.distance_m = c.spots[i].distance_m;
    h.age_s = std::isfinite(c.spots[i].age_s) ? c.spots[i].age_s : std::nan("");
    h.fate = cyclelog::fate_name(static_cast<std::uint8_t>(c.fate[i]));
    h.expected_m = c.expected_m[i];
    s.spots.push_back(h);
  }
}

// A real-time thread's figures; zeros before its first publication.
supervisor::ThreadTiming thread_timing(const char* name, const handoff::LatestValue<rt::ThreadStats>& stats) {
  handoff::Sample<rt::ThreadStats> sample;
  supervisor::ThreadTiming t;
  t.name = name;
  if (stats.try_read(sample) && sample.valid()) {
    t.cycles = sample.value.cycles;
    t.wakeup_latency = durations(sample.value.wake_latency);
    t.compute = durations(sample.value.compute);
    t.overruns = sample.value.overruns;
    t.missed_messages = sample.value.missed_messages;
    t.dropped_records = sample.value.dropped_records;
    if (rt::mode_switches_counted()) {
      t.mode_switches = sample.value.mode_switches;
      t.last_mode_switch = rt::to_string(sample.value.last_mode_switch);
    }
  }
  return t;
}

supervisor::ThreadTiming recorder_timing(const RecorderCounters& rc) {
  supervisor::ThreadTiming t;
  t.name = "recorder";
  t.cycles = rc.records_written;
  t.dropped_records = rc.records_dropped + rc.records_lost;
  return t;
}

}  // namespace

struct Daemon::Impl {
  // Members are grouped by the thread that owns them; each group says who writes it and what guards it.
  // Declared in the order of their dependencies (the hand-offs outlive the loops and devices that refer to
  // them), so that they are destroyed in the reverse.

  // Written by the constructor (load_configuration), read-only afterwards: no guard needed.
  struct Configuration {
    config::DaemonConfig daemon;  // the file's daemon: section with the options' overrides
    std::string task_path;        // the robot's task: --scenario, else daemon.task, else daemon.daq.scenario
    std::shared_ptr<const control::ControllerConfig> first;  // as loaded at start (spot table, robot, period)
    supervisor::RestartPolicy restart_policy;                // what a reload may not change
  };

  // Between the threads (docs/architecture.md section 1, "Hand-offs"). Each has one writer, named below;
  // the mechanism itself (LatestValue, WakeSignal, SpscRing, SnapshotExchange, an atomic) is the guard.
  struct HandOffs {
    handoff::LatestValue<RobotSample> robot;      // cg-link; read by cg-control, the simulated cell, the view
    rt::WakeSignal state_ready;                   // posted by cg-link with every fresh state
    handoff::LatestValue<SensorSample> sensor;    // cg-sensor; read by cg-control and the view
    handoff::LatestValue<CommandSample> command;  // cg-control; read by cg-link
    rt::WakeSignal command_ready;                 // posted by cg-control with every answer
    handoff::LatestValue<ControlStatus> control_status;  // cg-control; read by the supervisor and the view
    handoff::LatestValue<LinkStatusSample> link_status;  // cg-link; read by the supervisor
    // The supervisor publishes under SupervisorState::reload_mutex and collects retired snapshots in its
    // tick; cg-control takes the newest at a cycle boundary.
    handoff::SnapshotExchange<control::ControllerConfig> controller_config;
    std::atomic<std::uint64_t> published_config_version{0};  // the supervisor's: controller_config's newest
    std::unique_ptr<handoff::SpscRing<cyclelog::CycleRecord>> records;  // cg-control -> the recorder
    std::unique_ptr<handoff::SpscRing<cyclelog::LogEvent>> events;      // cg-control -> the recorder
    std::atomic<std::uint64_t> heartbeat{0};       // cg-control, once per cycle; read by the watchdog
    std::atomic<std::uint32_t> rearm_requests{0};  // `cellguard reset` (any thread); taken by cg-link
    SensorHealth sensor_health;                    // cg-sensor; read by the supervisor (supervise_daq)
    std::atomic<bool> daq_lost{false};             // the supervisor's verdict (latched); read by cg-control
    // Each real-time thread's figures: its recorder is the thread's own, the supervisor reads the copies.
    handoff::LatestValue<rt::ThreadStats> sensor_stats, link_stats, control_stats;
    rt::ThreadStatsRecorder sensor_recorder{sensor_stats, 250};
    rt::ThreadStatsRecorder link_recorder{link_stats, 250};
    rt::ThreadStatsRecorder control_recorder{control_stats, 250};
    // Set by the supervisor (stop_threads), each read by its thread.
    std::atomic<bool> stop_sensor{false}, stop_link{false}, stop_control{false}, stop_recorder{false};
  };

  // Built by the constructor (build_runtime); afterwards each is used by the one thread named. The DAQ
  // source is started and stopped by run()'s thread while cg-sensor is not running.
  struct Devices {
    std::unique_ptr<LinkJointState> joint_state;  // the simulated cell's robot (reads HandOffs::robot)
    std::unique_ptr<daq::ScanSource> owned_source;
    daq::ScanSource* configured_source = nullptr;            // owned_source or options.scan_source
    std::unique_ptr<FaultInjectingSource> source;            // cg-sensor reads it: configured_source
    const simdaq::SimulatedScanSource* simulated = nullptr;  // owned_source when it is the simulated cell
    config::SensingChain sensing_chain;  // cg-sensor's, from start-up on; compared by reload() (read-only)
    std::unique_ptr<sensing::SpotProcessor> processor;  // cg-sensor
    std::unique_ptr<udp::UdpSocket> socket;             // cg-link
    std::string log_path;                               // the recorder's file
  };

  // The loop bodies, built by the constructor; each one's state belongs to its thread.
  struct Loops {
    std::unique_ptr<SensorLoop> sensor;    // cg-sensor
    std::unique_ptr<LinkLoop> link;        // cg-link
    std::unique_ptr<ControlLoop> control;  // cg-control
    std::unique_ptr<Recorder> recorder;    // the recorder thread; its counters are read by status()
  };

  // The supervisor's: run()'s thread (the main thread in cellguardd), except where a member says otherwise.
  struct SupervisorState {
    explicit SupervisorState(std::shared_ptr<spdlog::logger> log) : notifier(std::move(log)) {}
    std::unique_ptr<supervisor::SignalSet> signals;
    std::unique_ptr<supervisor::ControlServer> server;
    supervisor::SystemdNotifier notifier;
    std::unique_ptr<supervisor::Watchdog> watchdog;
    std::atomic<bool> stop_requested{false};  // set by any thread (request_stop, a signal)
    std::atomic<bool> ready{false};           // set by run(), read by any thread
    rt::SetupReport realtime;                 // run()'s, before `ready`
    std::uint64_t daq_errors_logged = 0;      // supervise_daq: the count of the last message, and its time
    Clock::time_point daq_errors_logged_at{};
    // reload() and status() may be called from any thread (the supervisor's control socket and SIGHUP, the
    // demo, tests): reloads run one at a time under reload_mutex, and what status() reads of them is read
    // and replaced under the short loaded_mutex.
    std::mutex reload_mutex;
    mutable std::mutex loaded_mutex;
    supervisor::LoadedConfig loaded;    // the running files (reload comparisons); replaced under both
    std::string daq_fault;              // supervise_daq's words for a lost DAQ; under loaded_mutex
    std::uint64_t reloads_applied = 0;  // under loaded_mutex
  };

  // The plant's interfaces (daemon.metrics, daemon.mqtt, daemon.view; docs/plant.md, docs/view.md): built
  // by the constructor, fed by the supervisor's tick once a second; the view reads the hand-offs from its
  // own thread.
  struct PlantInterfaces {
    std::unique_ptr<plant::MetricsServer> metrics;
    std::unique_ptr<plant::MqttPublisher> mqtt;
    std::unique_ptr<view::ViewServer> view;
  };

  // Test hooks (DaemonTestAccess): set from any thread, read by the thread they hold up.
  struct TestHooks {
    std::atomic<bool> sensor_stalled{false};   // cg-sensor sleeps in 1 ms steps instead of its cycle
    std::atomic<bool> control_stalled{false};  // cg-control likewise
    std::function<void()> on_threads_started;  // run()'s thread, once the threads started; set before run()
  };

  DaemonOptions options;
  // The supervisor's and the set-up's (never a real-time thread's), passed on to the parts that log.
  std::shared_ptr<spdlog::logger> log = options.logger != nullptr ? options.logger : make_daemon_logger();
  Clock::time_point started = Clock::now();
  // The one clock of the three real-time loops, the DAQ sources' pacing and every CLOCK_MONOTONIC time
  // they share with the supervisor (SensorHealth::last_scan_ns, the log's times).
  rt::MonotonicClock& clock = rt::system_monotonic_clock();
  Configuration configuration;
  HandOffs handoffs;
  Devices devices;
  Loops loops;
  SupervisorState supervision{log};
  PlantInterfaces plant_interfaces;
  TestHooks test_hooks;

  explicit Impl(const DaemonOptions& o) : options(o) {}

  void load_configuration();
  void build_runtime();
  void open_scan_source(const control::ControllerConfig& config);
  void open_recorder(const control::ControllerConfig& config);
  void open_control_server();
  void build_loops(const control::ControllerConfig& config);
  void open_plant_interfaces();
  void start_threads(std::vector<rt::RealtimeThread>& threads, std::thread& recorder_thread);
  void stop_threads(std::vector<rt::RealtimeThread>& threads, std::thread& recorder_thread) noexcept;
  void supervise_daq();
  void start_view();
  supervisor::DaemonStatus status() const;
  supervisor::ReloadOutcome reload();
  supervisor::ResetOutcome reset();
};

void Daemon::Impl::load_configuration() {
  configuration.daemon = config::load_daemon_config(options.config_path);
  if (!options.socket_path.empty()) configuration.daemon.control_socket.path = options.socket_path;
  if (!options.scenario_path.empty() && configuration.daemon.daq.source == config::DaqSource::simulated) {
    configuration.daemon.daq.scenario = options.scenario_path;
  }
  if (options.egm) configuration.daemon.link.protocol = config::LinkProtocol::egm;
  if (options.bind_port != 0) configuration.daemon.link.bind_port = options.bind_port;
  if (options.bind_any_port) configuration.daemon.link.bind_port = 0;
  if (options.realtime_cpu) {
    config::ThreadsSettings& threads = configuration.daemon.threads;
    for (config::ThreadSettings* t : {&threads.link, &threads.control, &threads.sensor}) {
      t->cpu = *options.realtime_cpu;
    }
  }
  // The task: --scenario on the command line, else daemon.task, else the simulated cell's scenario.
  configuration.task_path = !options.scenario_path.empty()       ? options.scenario_path
                            : !configuration.daemon.task.empty() ? configuration.daemon.task
                                                                 : configuration.daemon.daq.scenario;
  if (configuration.task_path.empty()) {
    throw config::ConfigError(options.config_path +
                              ": daemon.task: needed for the robot's task (a file with a task: section, "
                              "e.g. one of the scenarios), or give --scenario");
  }
  supervision.loaded = supervisor::load_config(options.config_path);
  configuration.restart_policy.main_keys.insert(
      configuration.restart_policy.main_keys.end(),
      {"daemon.threads", "daemon.control_socket", "daemon.recorder", "daemon.lock_memory",
       "daemon.allow_degraded", "daemon.metrics", "daemon.mqtt", "daemon.view"});
  auto config = config::load_controller_config(options.config_path, configuration.task_path);
  configuration.first = std::make_shared<const control::ControllerConfig>(config);
  handoffs.published_config_version = handoffs.controller_config.publish(std::move(config));
}

// The whole runtime from `configuration`, in this order (a failure is that of the first part that cannot be
// opened): the recorder's rings, the link's socket, the DAQ source and the sensing chain, the log, the
// control socket, the three loops, the plant's interfaces and the view, the watchdog.
void Daemon::Impl::build_runtime() {
  const control::ControllerConfig& config = *configuration.first;
  handoffs.records =
      std::make_unique<handoff::SpscRing<cyclelog::CycleRecord>>(configuration.daemon.recorder.ring_capacity);
  handoffs.events = std::make_unique<handoff::SpscRing<cyclelog::LogEvent>>(256);

  devices.socket = std::make_unique<udp::UdpSocket>(udp::parse_address(
      configuration.daemon.link.bind_address, std::to_string(configuration.daemon.link.bind_port)));

  open_scan_source(config);
  devices.source = std::make_unique<FaultInjectingSource>(*devices.configured_source);
  // Kept as read now: a reload compares against what the sensor thread really converts with.
  devices.sensing_chain = config::load_sensing_chain(config.cell);
  devices.processor = config::make_spot_processor(devices.sensing_chain);
  open_recorder(config);
  open_control_server();
  build_loops(config);
  open_plant_interfaces();
  start_view();
  supervision.watchdog = std::make_unique<supervisor::Watchdog>(
      supervision.notifier, handoffs.heartbeat,
      configuration.daemon.watchdog.enabled ? supervisor::SystemdNotifier::watchdog_interval()
                                            : std::nullopt);
}

// The DAQ source the configuration names (or the options' one): devices.configured_source.
void Daemon::Impl::open_scan_source(const control::ControllerConfig& config) {
  // Every source reads the spots as the boards are wired (daq.reference, daq.devices); the board itself
  // also scans them in the order of the table.
  config::check_spot_wiring(
      config.cell.spots, configuration.daemon.daq, options.config_path,
      options.scan_source == nullptr && configuration.daemon.daq.source == config::DaqSource::comedi);
  if (options.scan_source != nullptr) {
    devices.configured_source = options.scan_source;
  } else {
    switch (configuration.daemon.daq.source) {
      case config::DaqSource::simulated: {
        simcell::Scenario scenario = simcell::load_scenario(configuration.daemon.daq.scenario);
        simcell::add_fixtures(scenario, config.cell.obstacles);
        simdaq::SimulatedDaqConfig sim;
        sim.period_ns = static_cast<std::int64_t>(std::llround(configuration.daemon.daq.sample_period * 1e9));
        sim.seed = options.simulation_seed;
        sim.sensor = simdaq::sensor_params(static_cast<daq::Aref>(configuration.daemon.daq.aref));
        devices.joint_state = std::make_unique<LinkJointState>(handoffs.robot);
        auto simulated_source = std::make_unique<simdaq::SimulatedScanSource>(
            std::move(scenario), config.cell.spots, config.cell.robot, *devices.joint_state, sim, clock);
        devices.simulated = simulated_source.get();
        devices.owned_source = std::move(simulated_source);
        break;
      }
      case config::DaqSource::comedi: {
        // Boards read side by side need one scan clock (shared over RTSI), which this build does not set up.
        if (configuration.daemon.daq.boards().size() > 1) {
          throw config::ConfigError(
              options.config_path +
              ": daemon.daq.devices: the Comedi source reads one board; two boards need "
              "one scan clock shared over RTSI, which cellguardd does not set up (the "
              "simulated source reads them)");
        }
        auto comedi = std::make_unique<daq::ComediScanSource>(comedi_config(configuration.daemon.daq),
                                                              daq::make_comedilib_api(), clock);
        if (comedi->open() != daq::DaqError::ok) {
          throw DeviceError("DAQ: " + comedi->error_message());
        }
        devices.owned_source = std::move(comedi);
        break;
      }
      case config::DaqSource::replay: {
        // The recorded raw codes through this configuration's sensing chain, in real time, open loop: what
        // the spots saw does not follow the robot (docs/replay.md, "The daemon on recorded sensing").
        daq::SourceInfo info;
        info.channel_count = static_cast<std::uint8_t>(config.cell.spots.spots.size());
        info.period_ns =
            static_cast<std::int64_t>(std::llround(configuration.daemon.daq.sample_period * 1e9));
        info.has_counts = true;
        std::vector<daq::Scan> scans;
        try {
          scans = load_recorded_scans(configuration.daemon.daq.replay_file, config.cell.spots.spots.size());
        } catch (const std::runtime_error& e) {
          throw config::ConfigError(options.config_path + ": " + e.what());
        }
        devices.owned_source = std::make_unique<daq::ReplayScanSource>(std::move(scans), info, clock);
        break;
      }
    }
    devices.configured_source = devices.owned_source.get();
  }
}

// The log file and the recorder that writes it from the rings.
void Daemon::Impl::open_recorder(const control::ControllerConfig& config) {
  // A file named on the command line goes into a folder that exists: a typo must not make a new tree.
  // The configured folders (daemon.recorder.folder, the control socket's) are the daemon's own and are
  // created when missing.
  for (const auto& [given, what] :
       {std::pair{options.log_path, "--log"}, std::pair{options.socket_path, "--socket"}}) {
    const std::filesystem::path folder = std::filesystem::path(given).parent_path();
    if (!given.empty() && !folder.empty() && !std::filesystem::is_directory(folder)) {
      throw DeviceError(std::string(what) + " " + given + ": the folder " + folder.string() +
                        " does not exist");
    }
  }
  devices.log_path =
      !options.log_path.empty() ? options.log_path : new_log_path(configuration.daemon.recorder.folder);
  LogHeaderSources sources;
  sources.source =
      devices.simulated != nullptr ? cyclelog::LogSource::kSimulate : cyclelog::LogSource::kDaemon;
  sources.config_path = options.config_path;
  sources.scenario_path =
      configuration.task_path;  // the task's file (and the simulated cell's people): replay needs it
  sources.seed = devices.simulated != nullptr ? options.simulation_seed : 0;
  sources.start_time_s = static_cast<double>(clock.now_ns()) * 1e-9;
  const auto header = make_log_header(config, sources);
  RecorderOptions recorder_options;
  recorder_options.path = devices.log_path;
  recorder_options.max_file_bytes = configuration.daemon.recorder.max_file_size;
  recorder_options.files_kept = configuration.daemon.recorder.files_kept;
  recorder_options.compression_level = configuration.daemon.recorder.compression_level;
  loops.recorder = std::make_unique<Recorder>(recorder_options, *header, *handoffs.records, *handoffs.events);
}

void Daemon::Impl::open_control_server() {
  supervisor::ControlServerOptions server_options;
  server_options.path = configuration.daemon.control_socket.path;
  server_options.mode = static_cast<mode_t>(configuration.daemon.control_socket.mode);
  server_options.logger = log;
  supervision.server = std::make_unique<supervisor::ControlServer>(
      server_options, supervisor::ControlHandlers{[this] { return status(); }, [this] { return reload(); },
                                                  [this] { return reset(); }});
}

// The three real-time loops, each wired to its hand-offs by name (two hand-offs of one type cannot be
// swapped unnoticed) and to the one clock.
void Daemon::Impl::build_loops(const control::ControllerConfig& config) {
  loops.sensor = std::make_unique<SensorLoop>(*devices.source, *devices.processor, handoffs.sensor,
                                              handoffs.sensor_recorder, handoffs.sensor_health, clock,
                                              devices.simulated);
  loops.link =
      std::make_unique<LinkLoop>(link_loop_config(configuration.daemon.link, config), *devices.socket,
                                 LinkLoopIo{
                                     .robot = handoffs.robot,
                                     .state_ready = handoffs.state_ready,
                                     .command = handoffs.command,
                                     .command_ready = handoffs.command_ready,
                                     .status = handoffs.link_status,
                                     .stats = handoffs.link_recorder,
                                     .rearm_requests = handoffs.rearm_requests,
                                 },
                                 clock);
  loops.control = std::make_unique<ControlLoop>(
      ControlLoopIo{
          .robot = handoffs.robot,
          .state_ready = handoffs.state_ready,
          .sensor = handoffs.sensor,
          .command = handoffs.command,
          .command_ready = handoffs.command_ready,
          .config = handoffs.controller_config,
          .records = *handoffs.records,
          .events = *handoffs.events,
          .status = handoffs.control_status,
          .heartbeat = handoffs.heartbeat,
          .daq_lost = handoffs.daq_lost,
          .stats = handoffs.control_recorder,
      },
      clock, static_cast<std::int64_t>(std::llround(config.params.period_s * 1e9)));
}

// daemon.metrics and daemon.mqtt, when enabled.
void Daemon::Impl::open_plant_interfaces() {
  if (configuration.daemon.metrics.enabled) {
    try {
      plant_interfaces.metrics = std::make_unique<plant::MetricsServer>(configuration.daemon.metrics.address,
                                                                        configuration.daemon.metrics.port);
    } catch (const plant::PlantError& e) {
      throw DeviceError(std::string("daemon.metrics: ") + e.what());
    }
  }
  if (configuration.daemon.mqtt.enabled) {
    plant::MqttSettings mqtt_settings;
    mqtt_settings.host = configuration.daemon.mqtt.host;
    mqtt_settings.port = configuration.daemon.mqtt.port;
    mqtt_settings.topic_prefix = configuration.daemon.mqtt.topic_prefix;
    mqtt_settings.client_id = configuration.daemon.mqtt.client_id;
    mqtt_settings.qos = configuration.daemon.mqtt.qos;
    try {
      plant_interfaces.mqtt = std::make_unique<plant::MqttPublisher>(mqtt_settings);
    } catch (const plant::PlantError& e) {
      throw DeviceError(std::string("daemon.mqtt: ") + e.what());
    }
  }
}

// The view reads the same hand-offs as status() (a reader never holds up a writer) from its own thread.
void Daemon::Impl::start_view() {
  if (!configuration.daemon.view.enabled && !options.view) return;
  view::ViewServerSettings settings;
  settings.address = configuration.daemon.view.address;
  settings.port = configuration.daemon.view.port;
  settings.rate_hz = configuration.daemon.view.rate_hz;
  settings.max_clients = configuration.daemon.view.max_clients;
  // The simulated cell's people, at the simulator's time of the newest scan (drawn apart from the sensing).
  std::shared_ptr<const view::SimulatedPeople> people;
  if (devices.simulated != nullptr)
    people = std::make_shared<const view::SimulatedPeople>(devices.simulated->scenario());
  auto frame = [this, people]() -> std::optional<view::ViewFrame> {
    handoff::Sample<RobotSample> robot_sample;
    handoff::Sample<ControlStatus> control;
    if (!handoffs.robot.try_read(robot_sample) || !robot_sample.valid()) return std::nullopt;
    const bool control_known = handoffs.control_status.try_read(control) && control.valid();
    const auto q = orca::to_control(robot_sample.value.state.q);
    std::array<double, 6> joints{};
    for (std::size_t i = 0; i < joints.size(); ++i) joints[i] = q[static_cast<Eigen::Index>(i)];
    const double now_s =
        std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
    view::ViewFrame f = view::frame_from_status(
        status(), joints, control_known ? control::to_string(control.value.phase) : "", now_s);
    handoff::Sample<SensorSample> scan;
    if (people && handoffs.sensor.try_read(scan) && scan.valid()) {
      f.people = people->at(devices.simulated->scan_time_s(scan.value.frame.scan_number));
    }
    return f;
  };
  try {
    plant_interfaces.view = std::make_unique<view::ViewServer>(settings, configuration.first->cell, frame);
  } catch (const view::ViewError& e) {
    if (!options.view) throw DeviceError(std::string("daemon.view: ") + e.what());
    settings.port = 0;  // the demo: the configured port is taken
    plant_interfaces.view = std::make_unique<view::ViewServer>(settings, configuration.first->cell, frame);
  }
}

void Daemon::Impl::start_threads(std::vector<rt::RealtimeThread>& threads, std::thread& recorder_thread) {
  const bool degraded_ok = configuration.daemon.allow_degraded;
  if (configuration.daemon.lock_memory) supervision.realtime.merge(rt::lock_memory(degraded_ok));
  if (supervision.realtime.must_stop) return;

  if (devices.source->start() != daq::DaqError::ok) {
    throw DeviceError("DAQ: " + devices.source->error_message());
  }
  handoffs.sensor_health.last_scan_ns.store(clock.now_ns(), std::memory_order_relaxed);
  recorder_thread = std::thread([this] { loops.recorder->run(handoffs.stop_recorder); });
  // Each thread's switches to Cobalt's secondary mode are counted in its statistics.
  const auto mode_switch_counter_of = [this](std::string_view name) {
    return &(name == "cg-sensor" ? handoffs.sensor_recorder
             : name == "cg-link" ? handoffs.link_recorder
                                 : handoffs.control_recorder)
                .mode_switch_counter();
  };
  auto start = [&](const char* name, const config::ThreadSettings& settings, std::function<void()> body) {
    rt::ThreadPolicy thread_policy = policy(name, settings);
    thread_policy.mode_switches = mode_switch_counter_of(name);
    auto result = rt::RealtimeThread::start(thread_policy, degraded_ok, std::move(body));
    supervision.realtime.merge(result.report);
    if (result.thread.joinable()) threads.push_back(std::move(result.thread));
    return !result.report.must_stop;
  };
  const auto& t = configuration.daemon.threads;
  // The three bodies are the loops' own run(): the real-time rules apply from their first line
  // (daemon/runtime/sensor_loop.cpp, control_loop.cpp, link_loop.cpp).
  const bool ok = start("cg-sensor", t.sensor,
                        [this] { loops.sensor->run(handoffs.stop_sensor, test_hooks.sensor_stalled); }) &&
                  start("cg-control", t.control,
                        [this] { loops.control->run(handoffs.stop_control, test_hooks.control_stalled); }) &&
                  start("cg-link", t.link, [this] { loops.link->run(handoffs.stop_link); });
  if (!ok) supervision.realtime.must_stop = true;
}

void Daemon::Impl::stop_threads(std::vector<rt::RealtimeThread>& threads,
                                std::thread& recorder_thread) noexcept {
  // The link first: it leaves commanding and says bye while the control thread still runs.
  handoffs.stop_link = true;
  handoffs.stop_control = true;
  handoffs.stop_sensor = true;
  for (auto& thread : threads) thread.join();
  if (devices.source != nullptr) devices.source->stop();  // safe when not running
  handoffs.stop_recorder = true;
  if (recorder_thread.joinable()) recorder_thread.join();
}

// From the supervisor's tick: logs the sensor thread's read errors (it may not log itself), at most once a
// second, and declares
// the DAQ lost when no scan came for daemon.daq.lost_after.
void Daemon::Impl::supervise_daq() {
  const std::uint64_t errors = handoffs.sensor_health.read_errors.load(std::memory_order_relaxed);
  const auto last_error =
      static_cast<daq::DaqError>(handoffs.sensor_health.last_error.load(std::memory_order_relaxed));
  // At most one message a second: a DAQ that keeps failing must not flood the journal.
  if (errors != supervision.daq_errors_logged &&
      Clock::now() - supervision.daq_errors_logged_at >= std::chrono::seconds(1)) {
    supervision.daq_errors_logged_at = Clock::now();
    log->warn("DAQ: {} failed reads ({} in all; last: {})", errors - supervision.daq_errors_logged, errors,
              daq::message(last_error));
    supervision.daq_errors_logged = errors;
  }
  if (handoffs.daq_lost.load(std::memory_order_relaxed)) return;
  const double silent_s = static_cast<double>(clock.now_ns() - handoffs.sensor_health.last_scan_ns.load(
                                                                   std::memory_order_relaxed)) *
                          1e-9;
  if (silent_s < configuration.daemon.daq.lost_after) return;
  std::string fault = fmt::format("DAQ lost: no scan for {:.2f} s (daemon.daq.lost_after {} s); ", silent_s,
                                  configuration.daemon.daq.lost_after);
  fault += errors > 0 ? fmt::format("{} failed reads, last: {}", errors, daq::message(last_error))
                      : std::string("the read did not return");
  fault += "; robot stopped, watchdog no longer fed, restart cellguardd";
  {
    const std::lock_guard<std::mutex> lock(supervision.loaded_mutex);
    supervision.daq_fault = fault;
  }
  handoffs.daq_lost.store(true, std::memory_order_relaxed);
  log->error("{}", fault);
}

supervisor::ReloadOutcome Daemon::Impl::reload() {
  const std::lock_guard<std::mutex> serialised(supervision.reload_mutex);
  supervisor::ReloadAttempt attempt =
      supervisor::attempt_reload(supervision.loaded, configuration.restart_policy, options.config_path);
  if (!attempt.outcome.is_applied()) {
    log->warn("reload rejected: {}", attempt.outcome.reason);
    return attempt.outcome;
  }
  try {
    auto config = config::load_controller_config(options.config_path, configuration.task_path);
    // The sensor thread converts readings with the chain it was started with; a reload that changed it
    // would be reported as applied while the distances still came from the old tables.
    if (!config::same_sensing_chain(devices.sensing_chain, config::load_sensing_chain(config.cell))) {
      const std::string why = options.config_path +
                              ": the sensing chain (a spot's calibration table or the sensing thresholds) "
                              "changed; the sensor thread reads it at start only; this needs a restart of "
                              "cellguardd";
      log->warn("reload rejected: {}", why);
      return supervisor::ReloadOutcome::rejected(why);
    }
    // The log holds the new configuration before the first record that runs with it (replay goes on).
    LogHeaderSources files;
    files.config_path = options.config_path;
    files.scenario_path = configuration.task_path;
    if (!loops.recorder->add_config_snapshot(make_config_snapshot(
            static_cast<std::int64_t>(handoffs.controller_config.published_version() + 1),
            static_cast<double>(clock.now_ns()) * 1e-9, files))) {
      log->warn(
          "reload: the recorder has not written the earlier reloads yet; the log will not hold this "
          "configuration (a replay stops at it)");
    }
    handoffs.published_config_version = handoffs.controller_config.publish(std::move(config));
  } catch (const std::exception& e) {
    log->warn("reload rejected: {}", e.what());
    return supervisor::ReloadOutcome::rejected(e.what());
  }
  {
    const std::lock_guard<std::mutex> lock(supervision.loaded_mutex);
    supervision.loaded = std::move(*attempt.candidate);
    ++supervision.reloads_applied;
  }
  log->info("reload applied ({} changes)", attempt.outcome.changes.size());
  for (const std::string& change : attempt.outcome.changes) log->info("  {}", change);
  return attempt.outcome;
}

supervisor::ResetOutcome Daemon::Impl::reset() {
  const std::uint32_t request = handoffs.rearm_requests.fetch_add(1, std::memory_order_acq_rel) + 1;
  orca::RearmOutcome outcome = orca::RearmOutcome::no_answer;
  // The link thread takes the request within one pass (at most LinkLoop::kIdleWaitNs).
  const auto give_up = Clock::now() + std::chrono::milliseconds(200);
  while (Clock::now() < give_up) {
    handoff::Sample<LinkStatusSample> link;
    if (handoffs.link_status.try_read(link) && link.valid() && link.value.rearm_answered == request) {
      outcome = link.value.rearm_outcome;
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  const supervisor::ResetOutcome result{outcome == orca::RearmOutcome::rearmed,
                                        std::string(orca::to_text(outcome))};
  if (result.rearmed) {
    log->info("reset: {}", result.reason);
  } else {
    log->warn("reset refused: {}", result.reason);
  }
  return result;
}

supervisor::DaemonStatus Daemon::Impl::status() const {
  supervisor::DaemonStatus s;
  s.state = supervision.stop_requested
                ? supervisor::DaemonState::stopping
                : (supervision.ready ? supervisor::DaemonState::running : supervisor::DaemonState::starting);
  std::string fault;
  s.pid = static_cast<int>(::getpid());
  s.uptime_s = std::chrono::duration<double>(Clock::now() - started).count();
  s.version = build_info().version;
  s.realtime_platform = rt::realtime_platform_name();
  s.config_path = options.config_path;
  {
    const std::lock_guard<std::mutex> lock(supervision.loaded_mutex);
    s.config_hash = supervision.loaded.source.fingerprint;
    fault = supervision.daq_fault;
  }

  s.link = link_summary(configuration.daemon.link.protocol, handoffs.link_status);
  add_control_status(s, handoffs.control_status, configuration.first->cell);
  if (!fault.empty() && s.state == supervisor::DaemonState::running) {
    s.state = supervisor::DaemonState::fault;
    s.state_detail = fault;
  }
  s.threads.push_back(thread_timing("sensor", handoffs.sensor_stats));
  s.threads.push_back(thread_timing("link", handoffs.link_stats));
  s.threads.push_back(thread_timing("control", handoffs.control_stats));
  if (loops.recorder != nullptr) s.threads.push_back(recorder_timing(loops.recorder->counters()));
  return s;
}

Daemon::Daemon(const DaemonOptions& options) : impl_(std::make_unique<Impl>(options)) {
  // Signals are blocked before any thread exists, so that every thread inherits the mask and only the
  // supervisor takes them.
  impl_->supervision.signals = std::make_unique<supervisor::SignalSet>();
  impl_->load_configuration();
  impl_->build_runtime();
}

Daemon::~Daemon() {
  impl_->plant_interfaces.view.reset();  // its thread reads the daemon's state: gone before the rest is
}

int Daemon::run() {
  Impl& d = *impl_;
  // Every way out of run(), a throw included, stops and joins the threads started so far.
  struct RunningThreads {
    Impl& daemon;
    std::vector<rt::RealtimeThread> realtime;
    std::thread recorder;
    ~RunningThreads() { daemon.stop_threads(realtime, recorder); }
  } threads{d, {}, {}};
  d.start_threads(threads.realtime, threads.recorder);
  if (!d.supervision.realtime.ok()) {
    const std::string report = d.supervision.realtime.message();
    if (d.supervision.realtime.must_stop) {
      d.log->error("real-time set-up failed:\n{}", report);
      return 3;
    }
    d.log->warn("running degraded:\n{}", report);
  }
  if (d.test_hooks.on_threads_started) d.test_hooks.on_threads_started();
  d.supervision.ready = true;
  d.supervision.notifier.ready();
  d.log->info("running: config {}, log {}, control socket {}, link {}", d.options.config_path,
              d.devices.log_path, d.supervision.server->path(),
              udp::to_string(d.devices.socket->local_address()));
  if (d.plant_interfaces.metrics)
    d.log->info("metrics: http://{}:{}/metrics", d.configuration.daemon.metrics.address,
                d.plant_interfaces.metrics->port());
  if (d.plant_interfaces.view) d.log->info("view: {} (read-only)", d.plant_interfaces.view->url());
  if (d.plant_interfaces.mqtt) {
    d.log->info("mqtt: retained topics {}/... on {}:{}", d.configuration.daemon.mqtt.topic_prefix,
                d.configuration.daemon.mqtt.host, d.configuration.daemon.mqtt.port);
  }

  auto last_status = Clock::now() - std::chrono::seconds(10);
  supervisor::SupervisorHooks hooks;
  hooks.reload = [&d] { (void)d.reload(); };
  hooks.tick = [&d, &last_status] {
    d.supervise_daq();
    // A lost DAQ is a fault the daemon does not recover from: the service manager's watchdog expires.
    if (!d.handoffs.daq_lost.load(std::memory_order_relaxed))
      d.supervision.watchdog->tick(supervisor::Watchdog::Clock::now());
    {
      // The retained snapshots belong to the reload in progress (another thread's) until it is done.
      const std::unique_lock<std::mutex> reloading(d.supervision.reload_mutex, std::try_to_lock);
      if (reloading.owns_lock()) d.handoffs.controller_config.collect();
    }
    const auto now = Clock::now();
    if (now - last_status >= std::chrono::seconds(1)) {
      last_status = now;
      const supervisor::DaemonStatus status = d.status();
      d.supervision.notifier.status(supervisor::format_notify_status(status));
      if (d.plant_interfaces.metrics) d.plant_interfaces.metrics->publish(plant::prometheus_text(status));
      if (d.plant_interfaces.mqtt) d.plant_interfaces.mqtt->publish(status);
    }
  };
  const auto tick = d.supervision.watchdog->enabled()
                        ? std::min(d.supervision.watchdog->poll_interval(), std::chrono::milliseconds(100))
                        : std::chrono::milliseconds(100);
  const int signal = supervisor::run_supervisor_loop(*d.supervision.server, *d.supervision.signals, hooks,
                                                     tick, &d.supervision.stop_requested);
  d.supervision.stop_requested = true;
  d.supervision.notifier.stopping();
  d.log->info("stopping ({})", signal != 0 ? strsignal(signal) : "requested");
  d.stop_threads(threads.realtime, threads.recorder);

  const supervisor::DaemonStatus final_status = d.status();
  for (const auto& t : final_status.threads) {
    d.log->info(
        "{}: {} cycles, wake-up latency mean {:.1f} us max {:.1f} us, compute mean {:.1f} us max {:.1f} "
        "us, overruns {}, missed {}, dropped {}",
        t.name, t.cycles, t.wakeup_latency.mean_s * 1e6, t.wakeup_latency.max_s * 1e6, t.compute.mean_s * 1e6,
        t.compute.max_s * 1e6, t.overruns, t.missed_messages, t.dropped_records);
  }
  return 0;
}

void Daemon::request_stop() noexcept { impl_->supervision.stop_requested = true; }
bool Daemon::ready() const noexcept { return impl_->supervision.ready; }
std::uint16_t Daemon::bound_port() const noexcept { return impl_->devices.socket->local_address().port; }
const std::string& Daemon::socket_path() const noexcept { return impl_->supervision.server->path(); }
const std::string& Daemon::log_path() const noexcept { return impl_->devices.log_path; }
std::string Daemon::view_url() const {
  return impl_->plant_interfaces.view ? impl_->plant_interfaces.view->url() : std::string();
}
supervisor::DaemonStatus Daemon::status() const { return impl_->status(); }
supervisor::ReloadOutcome Daemon::reload() { return impl_->reload(); }
supervisor::ResetOutcome Daemon::reset() { return impl_->reset(); }
std::string Daemon::realtime_report() const { return impl_->supervision.realtime.message(); }

// The test seam (daemon/runtime/testing/daemon_test_access.hpp).
void DaemonTestAccess::stall_sensor(Daemon& daemon, bool stalled) noexcept {
  daemon.impl_->test_hooks.sensor_stalled = stalled;
}
void DaemonTestAccess::stall_control(Daemon& daemon, bool stalled) noexcept {
  daemon.impl_->test_hooks.control_stalled = stalled;
}
void DaemonTestAccess::make_control_late(Daemon& daemon, int cycles, std::int64_t late_ns) noexcept {
  daemon.impl_->loops.control->make_late(cycles, late_ns);
}
void DaemonTestAccess::inject_daq_error(Daemon& daemon, daq::DaqError error) noexcept {
  daemon.impl_->devices.source->fail_reads(error);
}
void DaemonTestAccess::inject_daq_start_error(Daemon& daemon, daq::DaqError error) noexcept {
  daemon.impl_->devices.source->fail_start(error);
}
void DaemonTestAccess::on_threads_started(Daemon& daemon, std::function<void()> hook) {
  daemon.impl_->test_hooks.on_threads_started = std::move(hook);
}
std::uint64_t DaemonTestAccess::daq_read_errors(const Daemon& daemon) noexcept {
  return daemon.impl_->handoffs.sensor_health.read_errors.load(std::memory_order_relaxed);
}
DaemonTestAccess::ConfigVersions DaemonTestAccess::config_versions(const Daemon& daemon) {
  const Daemon::Impl& d = *daemon.impl_;
  ConfigVersions v;
  // The control thread's first: it only uses published versions, so v.control <= v.published.
  handoff::Sample<ControlStatus> control;
  if (d.handoffs.control_status.try_read(control) && control.valid())
    v.control = control.value.config_version;
  v.published = d.handoffs.published_config_version.load();
  return v;
}

}  // namespace cellguard::runtime
