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
  return d;
}

}  // namespace

struct Daemon::Impl {
  DaemonOptions options;
  // The supervisor's and the set-up's (never a real-time thread's), passed on to the parts that log.
  std::shared_ptr<spdlog::logger> log = options.logger != nullptr ? options.logger : make_daemon_logger();
  Clock::time_point started = Clock::now();
  // The one clock of the three real-time loops, the DAQ sources' pacing and every CLOCK_MONOTONIC time
  // they share with the supervisor (SensorHealth::last_scan_ns, the log's times).
  rt::MonotonicClock& clock = rt::system_monotonic_clock();

  // Configuration.
  config::DaemonConfig daemon_config;
  supervisor::LoadedConfig loaded;  // the running configuration's files (for reload comparisons)
  std::string task_path;
  handoff::SnapshotExchange<control::ControllerConfig> controller_config;  // written under reload_mutex
  std::atomic<std::uint64_t> published_config_version{0};                  // its newest version
  std::shared_ptr<const control::ControllerConfig> first_config;           // set-up copy (spot table, robot)
  supervisor::RestartPolicy restart_policy;

  // Hand-offs.
  handoff::LatestValue<RobotSample> robot;
  handoff::LatestValue<SensorSample> sensor;
  handoff::LatestValue<CommandSample> command;
  handoff::LatestValue<ControlStatus> control_status;
  handoff::LatestValue<LinkStatusSample> link_status;
  rt::WakeSignal state_ready;
  rt::WakeSignal command_ready;
  std::unique_ptr<handoff::SpscRing<cyclelog::CycleRecord>> records;
  std::unique_ptr<handoff::SpscRing<cyclelog::LogEvent>> events;
  std::atomic<std::uint64_t> heartbeat{0};
  handoff::LatestValue<rt::ThreadStats> sensor_stats, link_stats, control_stats;
  rt::ThreadStatsRecorder sensor_recorder{sensor_stats, 250};
  rt::ThreadStatsRecorder link_recorder{link_stats, 250};
  rt::ThreadStatsRecorder control_recorder{control_stats, 250};

  // Devices and loops.
  std::unique_ptr<LinkJointState> joint_state;
  std::unique_ptr<daq::ScanSource> owned_source;
  daq::ScanSource* configured_source = nullptr;  // owned_source or options.scan_source
  std::unique_ptr<FaultInjectingSource> source;  // the one the sensor thread reads: configured_source
  const simdaq::SimulatedScanSource* simulated = nullptr;
  config::SensingChain sensing_chain;  // the sensor thread's, from start-up on
  std::unique_ptr<sensing::SpotProcessor> processor;
  std::unique_ptr<udp::UdpSocket> socket;
  std::unique_ptr<SensorLoop> sensor_loop;
  std::unique_ptr<LinkLoop> link_loop;
  std::unique_ptr<ControlLoop> control_loop;
  std::unique_ptr<Recorder> recorder;
  std::string log_path;

  // Supervisor.
  std::unique_ptr<supervisor::SignalSet> signals;
  std::unique_ptr<supervisor::ControlServer> server;
  supervisor::SystemdNotifier notifier{log};
  std::unique_ptr<supervisor::Watchdog> watchdog;
  // Plant interfaces (daemon.metrics, daemon.mqtt): fed by the supervisor's tick once a second.
  std::unique_ptr<plant::MetricsServer> metrics;
  std::unique_ptr<plant::MqttPublisher> mqtt;
  std::unique_ptr<view::ViewServer> view_server;  // daemon.view: its own thread, reads the hand-offs

  std::atomic<bool> stop_requested{false};
  std::atomic<bool> stop_sensor{false}, stop_link{false}, stop_control{false}, stop_recorder{false};
  // Test hooks (DaemonTestAccess): set from any thread, read by the thread they hold up.
  std::atomic<bool> sensor_stalled{false};
  std::atomic<bool> control_stalled{false};
  std::function<void()> on_threads_started;      // run()'s thread, once every thread has started
  std::atomic<std::uint32_t> rearm_requests{0};  // `cellguard reset`, taken by the link thread
  // The DAQ's health: the sensor thread's figures, the supervisor's verdict (latched) and its words.
  SensorHealth sensor_health;
  std::atomic<bool> daq_lost{false};
  std::uint64_t daq_errors_logged = 0;  // supervisor only: the count of the last message, and its time
  Clock::time_point daq_errors_logged_at{};
  std::string daq_fault;  // guarded by loaded_mutex
  std::atomic<bool> ready{false};
  rt::SetupReport realtime;
  std::uint64_t reloads_applied = 0;
  // reload() and status() may be called from any thread (the supervisor's control socket and SIGHUP, the
  // demo, tests): reloads run one at a time, and the running configuration's fingerprint is read and
  // replaced under a short lock.
  std::mutex reload_mutex;
  mutable std::mutex loaded_mutex;

  explicit Impl(const DaemonOptions& o) : options(o) {}

  void load_configuration();
  void open_devices();
  void start_threads(std::vector<rt::RealtimeThread>& threads, std::thread& recorder_thread);
  void stop_threads(std::vector<rt::RealtimeThread>& threads, std::thread& recorder_thread) noexcept;
  void supervise_daq();
  void start_view();
  supervisor::DaemonStatus status() const;
  supervisor::ReloadOutcome reload();
  supervisor::ResetOutcome reset();
};

void Daemon::Impl::load_configuration() {
  daemon_config = config::load_daemon_config(options.config_path);
  if (!options.socket_path.empty()) daemon_config.control_socket.path = options.socket_path;
  if (!options.scenario_path.empty() && daemon_config.daq.source == config::DaqSource::simulated) {
    daemon_config.daq.scenario = options.scenario_path;
  }
  if (options.egm) daemon_config.link.protocol = config::LinkProtocol::egm;
  if (options.bind_port != 0) daemon_config.link.bind_port = options.bind_port;
  if (options.bind_any_port) daemon_config.link.bind_port = 0;
  // The task: --scenario on the command line, else daemon.task, else the simulated cell's scenario.
  task_path = !options.scenario_path.empty() ? options.scenario_path
              : !daemon_config.task.empty()  ? daemon_config.task
                                             : daemon_config.daq.scenario;
  if (task_path.empty()) {
    throw config::ConfigError(options.config_path +
                              ": daemon.task: needed for the robot's task (a file with a task: section, "
                              "e.g. one of the scenarios), or give --scenario");
  }
  loaded = supervisor::load_config(options.config_path);
  restart_policy.main_keys.insert(
      restart_policy.main_keys.end(),
      {"daemon.threads", "daemon.control_socket", "daemon.recorder", "daemon.lock_memory",
       "daemon.allow_degraded", "daemon.metrics", "daemon.mqtt", "daemon.view"});
  auto config = config::load_controller_config(options.config_path, task_path);
  first_config = std::make_shared<const control::ControllerConfig>(config);
  published_config_version = controller_config.publish(std::move(config));
}

void Daemon::Impl::open_devices() {
  const control::ControllerConfig& config = *first_config;
  records = std::make_unique<handoff::SpscRing<cyclelog::CycleRecord>>(daemon_config.recorder.ring_capacity);
  events = std::make_unique<handoff::SpscRing<cyclelog::LogEvent>>(256);

  socket = std::make_unique<udp::UdpSocket>(
      udp::parse_address(daemon_config.link.bind_address, std::to_string(daemon_config.link.bind_port)));

  // Every source reads the spots as the boards are wired (daq.reference, daq.devices); the board itself
  // also scans them in the order of the table.
  config::check_spot_wiring(
      config.cell.spots, daemon_config.daq, options.config_path,
      options.scan_source == nullptr && daemon_config.daq.source == config::DaqSource::comedi);
  if (options.scan_source != nullptr) {
    configured_source = options.scan_source;
  } else {
    switch (daemon_config.daq.source) {
      case config::DaqSource::simulated: {
        simcell::Scenario scenario = simcell::load_scenario(daemon_config.daq.scenario);
        simcell::add_fixtures(scenario, config.cell.obstacles);
        simdaq::SimulatedDaqConfig sim;
        sim.period_ns = static_cast<std::int64_t>(std::llround(daemon_config.daq.sample_period * 1e9));
        sim.seed = options.simulation_seed;
        sim.sensor = simdaq::sensor_params(static_cast<daq::Aref>(daemon_config.daq.aref));
        joint_state = std::make_unique<LinkJointState>(robot);
        auto simulated_source = std::make_unique<simdaq::SimulatedScanSource>(
            std::move(scenario), config.cell.spots, config.cell.robot, *joint_state, sim, clock);
        simulated = simulated_source.get();
        owned_source = std::move(simulated_source);
        break;
      }
      case config::DaqSource::comedi: {
        // Boards read side by side need one scan clock (shared over RTSI), which this build does not set up.
        if (daemon_config.daq.boards().size() > 1) {
          throw config::ConfigError(
              options.config_path +
              ": daemon.daq.devices: the Comedi source reads one board; two boards need "
              "one scan clock shared over RTSI, which cellguardd does not set up (the "
              "simulated source reads them)");
        }
        auto comedi = std::make_unique<daq::ComediScanSource>(comedi_config(daemon_config.daq),
                                                              daq::make_comedilib_api(), clock);
        if (comedi->open() != daq::DaqError::ok) {
          throw DeviceError("DAQ: " + comedi->error_message());
        }
        owned_source = std::move(comedi);
        break;
      }
      case config::DaqSource::replay: {
        // The recorded raw codes through this configuration's sensing chain, in real time, open loop: what
        // the spots saw does not follow the robot (docs/replay.md, "The daemon on recorded sensing").
        daq::SourceInfo info;
        info.channel_count = static_cast<std::uint8_t>(config.cell.spots.spots.size());
        info.period_ns = static_cast<std::int64_t>(std::llround(daemon_config.daq.sample_period * 1e9));
        info.has_counts = true;
        std::vector<daq::Scan> scans;
        try {
          scans = load_recorded_scans(daemon_config.daq.replay_file, config.cell.spots.spots.size());
        } catch (const std::runtime_error& e) {
          throw config::ConfigError(options.config_path + ": " + e.what());
        }
        owned_source = std::make_unique<daq::ReplayScanSource>(std::move(scans), info, clock);
        break;
      }
    }
    configured_source = owned_source.get();
  }
  source = std::make_unique<FaultInjectingSource>(*configured_source);
  // Kept as read now: a reload compares against what the sensor thread really converts with.
  sensing_chain = config::load_sensing_chain(config.cell);
  processor = config::make_spot_processor(sensing_chain);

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
  log_path = !options.log_path.empty() ? options.log_path : new_log_path(daemon_config.recorder.folder);
  LogHeaderSources sources;
  sources.source = simulated != nullptr ? cyclelog::LogSource::kSimulate : cyclelog::LogSource::kDaemon;
  sources.config_path = options.config_path;
  sources.scenario_path = task_path;  // the task's file (and the simulated cell's people): replay needs it
  sources.seed = simulated != nullptr ? options.simulation_seed : 0;
  sources.start_time_s = static_cast<double>(clock.now_ns()) * 1e-9;
  const auto header = make_log_header(config, sources);
  RecorderOptions recorder_options;
  recorder_options.path = log_path;
  recorder_options.max_file_bytes = daemon_config.recorder.max_file_size;
  recorder_options.files_kept = daemon_config.recorder.files_kept;
  recorder_options.compression_level = daemon_config.recorder.compression_level;
  recorder = std::make_unique<Recorder>(recorder_options, *header, *records, *events);

  supervisor::ControlServerOptions server_options;
  server_options.path = daemon_config.control_socket.path;
  server_options.mode = static_cast<mode_t>(daemon_config.control_socket.mode);
  server_options.logger = log;
  server = std::make_unique<supervisor::ControlServer>(
      server_options, supervisor::ControlHandlers{[this] { return status(); }, [this] { return reload(); },
                                                  [this] { return reset(); }});

  sensor_loop = std::make_unique<SensorLoop>(*source, *processor, sensor, sensor_recorder, sensor_health,
                                             clock, simulated);
  LinkLoopConfig link_loop_config;
  link_loop_config.link = link_config(daemon_config.link, config.cell.robot);
  for (std::size_t i = 0; i < orca::kJoints; ++i) {
    link_loop_config.max_acceleration[i] = config.params.max_acceleration[static_cast<Eigen::Index>(i)];
  }
  link_loop_config.max_late_answers = daemon_config.link.max_late_answers;
  link_loop_config.wire.protocol =
      daemon_config.link.protocol == config::LinkProtocol::egm ? WireProtocol::egm : WireProtocol::orca;
  link_loop_config.wire.egm_speed_ref = daemon_config.link.send_speed_ref;
  link_loop_config.wire.egm_speed_filter_s = daemon_config.link.speed_filter;
  link_loop = std::make_unique<LinkLoop>(
      link_loop_config, *socket,
      LinkLoopIo{robot, state_ready, command, command_ready, link_status, link_recorder, rearm_requests},
      clock);
  control_loop = std::make_unique<ControlLoop>(
      ControlLoopIo{robot, state_ready, sensor, command, command_ready, controller_config, *records, *events,
                    control_status, heartbeat, daq_lost, control_recorder},
      clock, static_cast<std::int64_t>(std::llround(config.params.period_s * 1e9)));
  if (daemon_config.metrics.enabled) {
    try {
      metrics =
          std::make_unique<plant::MetricsServer>(daemon_config.metrics.address, daemon_config.metrics.port);
    } catch (const plant::PlantError& e) {
      throw DeviceError(std::string("daemon.metrics: ") + e.what());
    }
  }
  if (daemon_config.mqtt.enabled) {
    plant::MqttSettings mqtt_settings;
    mqtt_settings.host = daemon_config.mqtt.host;
    mqtt_settings.port = daemon_config.mqtt.port;
    mqtt_settings.topic_prefix = daemon_config.mqtt.topic_prefix;
    mqtt_settings.client_id = daemon_config.mqtt.client_id;
    mqtt_settings.qos = daemon_config.mqtt.qos;
    try {
      mqtt = std::make_unique<plant::MqttPublisher>(mqtt_settings);
    } catch (const plant::PlantError& e) {
      throw DeviceError(std::string("daemon.mqtt: ") + e.what());
    }
  }
  start_view();
  watchdog = std::make_unique<supervisor::Watchdog>(
      notifier, heartbeat,
      daemon_config.watchdog.enabled ? supervisor::SystemdNotifier::watchdog_interval() : std::nullopt);
}

// The view reads the same hand-offs as status() (a reader never holds up a writer) from its own thread.
void Daemon::Impl::start_view() {
  if (!daemon_config.view.enabled && !options.view) return;
  view::ViewServerSettings settings;
  settings.address = daemon_config.view.address;
  settings.port = daemon_config.view.port;
  settings.rate_hz = daemon_config.view.rate_hz;
  settings.max_clients = daemon_config.view.max_clients;
  // The simulated cell's people, at the simulator's time of the newest scan (drawn apart from the sensing).
  std::shared_ptr<const view::SimulatedPeople> people;
  if (simulated != nullptr) people = std::make_shared<const view::SimulatedPeople>(simulated->scenario());
  auto frame = [this, people]() -> std::optional<view::ViewFrame> {
    handoff::Sample<RobotSample> robot_sample;
    handoff::Sample<ControlStatus> control;
    if (!robot.try_read(robot_sample) || !robot_sample.valid()) return std::nullopt;
    const bool control_known = control_status.try_read(control) && control.valid();
    const auto q = orca::to_control(robot_sample.value.state.q);
    std::array<double, 6> joints{};
    for (std::size_t i = 0; i < joints.size(); ++i) joints[i] = q[static_cast<Eigen::Index>(i)];
    const double now_s =
        std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
    view::ViewFrame f = view::frame_from_status(
        status(), joints, control_known ? control::to_string(control.value.phase) : "", now_s);
    handoff::Sample<SensorSample> scan;
    if (people && sensor.try_read(scan) && scan.valid()) {
      f.people = people->at(simulated->scan_time_s(scan.value.frame.scan_number));
    }
    return f;
  };
  try {
    view_server = std::make_unique<view::ViewServer>(settings, first_config->cell, frame);
  } catch (const view::ViewError& e) {
    if (!options.view) throw DeviceError(std::string("daemon.view: ") + e.what());
    settings.port = 0;  // the demo: the configured port is taken
    view_server = std::make_unique<view::ViewServer>(settings, first_config->cell, frame);
  }
}

void Daemon::Impl::start_threads(std::vector<rt::RealtimeThread>& threads, std::thread& recorder_thread) {
  const bool degraded_ok = daemon_config.allow_degraded;
  if (daemon_config.lock_memory) realtime.merge(rt::lock_memory(degraded_ok));
  if (realtime.must_stop) return;

  if (source->start() != daq::DaqError::ok) {
    throw DeviceError("DAQ: " + source->error_message());
  }
  sensor_health.last_scan_ns.store(clock.now_ns(), std::memory_order_relaxed);
  recorder_thread = std::thread([this] { recorder->run(stop_recorder); });
  // Each thread's switches to Cobalt's secondary mode are counted in its statistics.
  const auto mode_switch_counter_of = [this](std::string_view name) {
    return &(name == "cg-sensor" ? sensor_recorder
             : name == "cg-link" ? link_recorder
                                 : control_recorder)
                .mode_switch_counter();
  };
  auto start = [&](const char* name, const config::ThreadSettings& settings, std::function<void()> body) {
    rt::ThreadPolicy thread_policy = policy(name, settings);
    thread_policy.mode_switches = mode_switch_counter_of(name);
    auto result = rt::RealtimeThread::start(thread_policy, degraded_ok, std::move(body));
    realtime.merge(result.report);
    if (result.thread.joinable()) threads.push_back(std::move(result.thread));
    return !result.report.must_stop;
  };
  const auto& t = daemon_config.threads;
  // A thread stalled by its test hook sleeps in 1 ms steps instead of running its cycle.
  const auto stalled = [this](const std::atomic<bool>& hook) noexcept {
    if (!hook.load(std::memory_order_relaxed)) return false;
    clock.sleep_until_ns(clock.now_ns() + 1'000'000);
    return true;
  };
  const bool ok = start("cg-sensor", t.sensor,
                        [this, stalled] {
                          while (!stop_sensor.load(std::memory_order_relaxed)) {
                            if (stalled(sensor_stalled)) continue;
                            if (sensor_loop->cycle() == SensorLoop::Outcome::kSourceEnded) break;
                          }
                          // The final figures, for the status after the stop.
                          sensor_recorder.publish(clock.now_ns());
                        }) &&
                  start("cg-control", t.control,
                        [this, stalled] {
                          while (!stop_control.load(std::memory_order_relaxed)) {
                            if (!stalled(control_stalled)) control_loop->cycle();
                          }
                          // The final figures, for the status after the stop.
                          control_recorder.publish(clock.now_ns());
                        }) &&
                  start("cg-link", t.link, [this] { link_loop->run(stop_link); });
  if (!ok) realtime.must_stop = true;
}

void Daemon::Impl::stop_threads(std::vector<rt::RealtimeThread>& threads,
                                std::thread& recorder_thread) noexcept {
  // The link first: it leaves commanding and says bye while the control thread still runs.
  stop_link = true;
  stop_control = true;
  stop_sensor = true;
  for (auto& thread : threads) thread.join();
  if (source != nullptr) source->stop();  // safe when not running
  stop_recorder = true;
  if (recorder_thread.joinable()) recorder_thread.join();
}

// From the supervisor's tick: logs the sensor thread's read errors (it may not log itself), at most once a
// second, and declares
// the DAQ lost when no scan came for daemon.daq.lost_after.
void Daemon::Impl::supervise_daq() {
  const std::uint64_t errors = sensor_health.read_errors.load(std::memory_order_relaxed);
  const auto last_error =
      static_cast<daq::DaqError>(sensor_health.last_error.load(std::memory_order_relaxed));
  // At most one message a second: a DAQ that keeps failing must not flood the journal.
  if (errors != daq_errors_logged && Clock::now() - daq_errors_logged_at >= std::chrono::seconds(1)) {
    daq_errors_logged_at = Clock::now();
    log->warn("DAQ: {} failed reads ({} in all; last: {})", errors - daq_errors_logged, errors,
              daq::message(last_error));
    daq_errors_logged = errors;
  }
  if (daq_lost.load(std::memory_order_relaxed)) return;
  const double silent_s =
      static_cast<double>(clock.now_ns() - sensor_health.last_scan_ns.load(std::memory_order_relaxed)) * 1e-9;
  if (silent_s < daemon_config.daq.lost_after) return;
  std::string fault = fmt::format("DAQ lost: no scan for {:.2f} s (daemon.daq.lost_after {} s); ", silent_s,
                                  daemon_config.daq.lost_after);
  fault += errors > 0 ? fmt::format("{} failed reads, last: {}", errors, daq::message(last_error))
                      : std::string("the read did not return");
  fault += "; robot stopped, watchdog no longer fed, restart cellguardd";
  {
    const std::lock_guard<std::mutex> lock(loaded_mutex);
    daq_fault = fault;
  }
  daq_lost.store(true, std::memory_order_relaxed);
  log->error("{}", fault);
}

supervisor::ReloadOutcome Daemon::Impl::reload() {
  const std::lock_guard<std::mutex> serialised(reload_mutex);
  supervisor::ReloadAttempt attempt = supervisor::attempt_reload(loaded, restart_policy, options.config_path);
  if (!attempt.outcome.is_applied()) {
    log->warn("reload rejected: {}", attempt.outcome.reason);
    return attempt.outcome;
  }
  try {
    auto config = config::load_controller_config(options.config_path, task_path);
    // The sensor thread converts readings with the chain it was started with; a reload that changed it
    // would be reported as applied while the distances still came from the old tables.
    if (!config::same_sensing_chain(sensing_chain, config::load_sensing_chain(config.cell))) {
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
    files.scenario_path = task_path;
    if (!recorder->add_config_snapshot(
            make_config_snapshot(static_cast<std::int64_t>(controller_config.published_version() + 1),
                                 static_cast<double>(clock.now_ns()) * 1e-9, files))) {
      log->warn(
          "reload: the recorder has not written the earlier reloads yet; the log will not hold this "
          "configuration (a replay stops at it)");
    }
    published_config_version = controller_config.publish(std::move(config));
  } catch (const std::exception& e) {
    log->warn("reload rejected: {}", e.what());
    return supervisor::ReloadOutcome::rejected(e.what());
  }
  {
    const std::lock_guard<std::mutex> lock(loaded_mutex);
    loaded = std::move(*attempt.candidate);
    ++reloads_applied;
  }
  log->info("reload applied ({} changes)", attempt.outcome.changes.size());
  for (const std::string& change : attempt.outcome.changes) log->info("  {}", change);
  return attempt.outcome;
}

supervisor::ResetOutcome Daemon::Impl::reset() {
  const std::uint32_t request = rearm_requests.fetch_add(1, std::memory_order_acq_rel) + 1;
  orca::RearmOutcome outcome = orca::RearmOutcome::no_answer;
  // The link thread takes the request within one pass (at most LinkLoop::kIdleWaitNs).
  const auto give_up = Clock::now() + std::chrono::milliseconds(200);
  while (Clock::now() < give_up) {
    handoff::Sample<LinkStatusSample> link;
    if (link_status.try_read(link) && link.valid() && link.value.rearm_answered == request) {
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
  s.state = stop_requested ? supervisor::DaemonState::stopping
                           : (ready ? supervisor::DaemonState::running : supervisor::DaemonState::starting);
  std::string fault;
  s.pid = static_cast<int>(::getpid());
  s.uptime_s = std::chrono::duration<double>(Clock::now() - started).count();
  s.version = build_info().version;
  s.realtime_platform = rt::realtime_platform_name();
  s.config_path = options.config_path;
  {
    const std::lock_guard<std::mutex> lock(loaded_mutex);
    s.config_hash = loaded.source.fingerprint;
    fault = daq_fault;
  }

  handoff::Sample<LinkStatusSample> link;
  s.link.protocol = config::to_string(daemon_config.link.protocol);
  if (link_status.try_read(link) && link.valid()) {
    s.link.state = std::string(orca::to_text(link.value.state));
    s.link.fault = std::string(orca::to_text(link.value.fault));
    s.link.quality = std::string(orca::to_text(link.value.quality.grade));
    s.link.success_rate = link.value.quality.success_rate;
    s.link.rtt_mean_s = link.value.quality.rtt_mean_us == orca::kNoRoundTrip
                            ? std::nan("")
                            : static_cast<double>(link.value.quality.rtt_mean_us) * 1e-6;
    s.link.missed_periods = link.value.counters.missed_periods;
    const auto& c = link.value.counters;
    s.link.dropped_datagrams =
        c.wrong_source + c.malformed + c.wrong_session + c.stale + c.seq_jumps + c.not_finite;
    s.link.late_answers = link.value.late_answers;
    s.link.held_answers = link.value.held_answers;
    s.link.send_failures = link.value.send_failures;
    s.link.peer_filter_failures = link.value.peer_filter_failures;
  } else {
    s.link.state = "idle";
    s.link.fault = "none";
    s.link.quality = "poor";
  }

  handoff::Sample<ControlStatus> control;
  if (control_status.try_read(control) && control.valid()) {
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
    const auto& spots = first_config->cell.spots.spots;
    // A person reads spot ids (the spot table's `id`), never table positions.
    const auto spot_id = [&spots](int index) {
      return index >= 0 && static_cast<std::size_t>(index) < spots.size()
                 ? spots[static_cast<std::size_t>(index)].id
                 : -1;
    };
    s.override_spot = spot_id(c.override_spot);
    s.cdf_n_spot = spot_id(c.cdf_n_spot);
    for (std::uint32_t i = 0; i < c.spot_count && i < spots.size(); ++i) {
      supervisor::SpotHealth h;
      h.id = spots[i].id;
      h.link = first_config->cell.robot.frame_names[static_cast<std::size_t>(spots[i].frame)];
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
  } else {
    s.danger_level = "stop";
  }
  if (!fault.empty() && s.state == supervisor::DaemonState::running) {
    s.state = supervisor::DaemonState::fault;
    s.state_detail = fault;
  }

  auto timing = [&](const char* name, const handoff::LatestValue<rt::ThreadStats>& stats) {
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
    s.threads.push_back(t);
  };
  timing("sensor", sensor_stats);
  timing("link", link_stats);
  timing("control", control_stats);
  if (recorder != nullptr) {
    const RecorderCounters rc = recorder->counters();
    supervisor::ThreadTiming t;
    t.name = "recorder";
    t.cycles = rc.records_written;
    t.dropped_records = rc.records_dropped + rc.records_lost;
    s.threads.push_back(t);
  }
  return s;
}

Daemon::Daemon(const DaemonOptions& options) : impl_(std::make_unique<Impl>(options)) {
  // Signals are blocked before any thread exists, so that every thread inherits the mask and only the
  // supervisor takes them.
  impl_->signals = std::make_unique<supervisor::SignalSet>();
  impl_->load_configuration();
  impl_->open_devices();
}

Daemon::~Daemon() {
  impl_->view_server.reset();  // its thread reads the daemon's state: gone before the rest is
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
  if (!d.realtime.ok()) {
    const std::string report = d.realtime.message();
    if (d.realtime.must_stop) {
      d.log->error("real-time set-up failed:\n{}", report);
      return 3;
    }
    d.log->warn("running degraded:\n{}", report);
  }
  if (d.on_threads_started) d.on_threads_started();
  d.ready = true;
  d.notifier.ready();
  d.log->info("running: config {}, log {}, control socket {}, link {}", d.options.config_path, d.log_path,
              d.server->path(), udp::to_string(d.socket->local_address()));
  if (d.metrics)
    d.log->info("metrics: http://{}:{}/metrics", d.daemon_config.metrics.address, d.metrics->port());
  if (d.view_server) d.log->info("view: {} (read-only)", d.view_server->url());
  if (d.mqtt) {
    d.log->info("mqtt: retained topics {}/... on {}:{}", d.daemon_config.mqtt.topic_prefix,
                d.daemon_config.mqtt.host, d.daemon_config.mqtt.port);
  }

  auto last_status = Clock::now() - std::chrono::seconds(10);
  supervisor::SupervisorHooks hooks;
  hooks.reload = [&d] { (void)d.reload(); };
  hooks.tick = [&d, &last_status] {
    d.supervise_daq();
    // A lost DAQ is a fault the daemon does not recover from: the service manager's watchdog expires.
    if (!d.daq_lost.load(std::memory_order_relaxed)) d.watchdog->tick(supervisor::Watchdog::Clock::now());
    {
      // The retained snapshots belong to the reload in progress (another thread's) until it is done.
      const std::unique_lock<std::mutex> reloading(d.reload_mutex, std::try_to_lock);
      if (reloading.owns_lock()) d.controller_config.collect();
    }
    const auto now = Clock::now();
    if (now - last_status >= std::chrono::seconds(1)) {
      last_status = now;
      const supervisor::DaemonStatus status = d.status();
      d.notifier.status(supervisor::format_notify_status(status));
      if (d.metrics) d.metrics->publish(plant::prometheus_text(status));
      if (d.mqtt) d.mqtt->publish(status);
    }
  };
  const auto tick = d.watchdog->enabled()
                        ? std::min(d.watchdog->poll_interval(), std::chrono::milliseconds(100))
                        : std::chrono::milliseconds(100);
  const int signal = supervisor::run_supervisor_loop(*d.server, *d.signals, hooks, tick, &d.stop_requested);
  d.stop_requested = true;
  d.notifier.stopping();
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

void Daemon::request_stop() noexcept { impl_->stop_requested = true; }
bool Daemon::ready() const noexcept { return impl_->ready; }
std::uint16_t Daemon::bound_port() const noexcept { return impl_->socket->local_address().port; }
const std::string& Daemon::socket_path() const noexcept { return impl_->server->path(); }
const std::string& Daemon::log_path() const noexcept { return impl_->log_path; }
std::string Daemon::view_url() const {
  return impl_->view_server ? impl_->view_server->url() : std::string();
}
supervisor::DaemonStatus Daemon::status() const { return impl_->status(); }
supervisor::ReloadOutcome Daemon::reload() { return impl_->reload(); }
supervisor::ResetOutcome Daemon::reset() { return impl_->reset(); }
std::string Daemon::realtime_report() const { return impl_->realtime.message(); }

// The test seam (daemon/runtime/testing/daemon_test_access.hpp).
void DaemonTestAccess::stall_sensor(Daemon& daemon, bool stalled) noexcept {
  daemon.impl_->sensor_stalled = stalled;
}
void DaemonTestAccess::stall_control(Daemon& daemon, bool stalled) noexcept {
  daemon.impl_->control_stalled = stalled;
}
void DaemonTestAccess::make_control_late(Daemon& daemon, int cycles, std::int64_t late_ns) noexcept {
  daemon.impl_->control_loop->make_late(cycles, late_ns);
}
void DaemonTestAccess::inject_daq_error(Daemon& daemon, daq::DaqError error) noexcept {
  daemon.impl_->source->fail_reads(error);
}
void DaemonTestAccess::inject_daq_start_error(Daemon& daemon, daq::DaqError error) noexcept {
  daemon.impl_->source->fail_start(error);
}
void DaemonTestAccess::on_threads_started(Daemon& daemon, std::function<void()> hook) {
  daemon.impl_->on_threads_started = std::move(hook);
}
std::uint64_t DaemonTestAccess::daq_read_errors(const Daemon& daemon) noexcept {
  return daemon.impl_->sensor_health.read_errors.load(std::memory_order_relaxed);
}
DaemonTestAccess::ConfigVersions DaemonTestAccess::config_versions(const Daemon& daemon) {
  const Daemon::Impl& d = *daemon.impl_;
  ConfigVersions v;
  // The control thread's first: it only uses published versions, so v.control <= v.published.
  handoff::Sample<ControlStatus> control;
  if (d.control_status.try_read(control) && control.valid()) v.control = control.value.config_version;
  v.published = d.published_config_version.load();
  return v;
}

}  // namespace cellguard::runtime
