#include "tools/cli/demo_command.hpp"

#include <pthread.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>
#include <stdlib.h>
#include <CLI/CLI.hpp>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "daemon/config/cell_config.hpp"
#include "daemon/config/controller_config.hpp"
#include "daemon/config/yaml_reader.hpp"
#include "daemon/runtime/daemon.hpp"
#include "drivers/cyclelog/log_error.hpp"
#include "drivers/cyclelog/log_reader.hpp"
#include "drivers/orca/joint_conversion.hpp"
#include "drivers/simcell/scenario_yaml.hpp"
#include "tools/cli/arguments.hpp"
#include "tools/cli/export_command.hpp"
#include "tools/cli/plot_command.hpp"
#include "tools/cli/scenario_choice.hpp"
#include "tools/safety/iso15066_oracle.hpp"
#include "tools/sim_controller/egm_controller.hpp"
#include "tools/sim_controller/simulated_controller.hpp"
#include "tools/simulation/run_summary.hpp"

namespace cellguard::tools {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

constexpr int kExitFailure = 1;
constexpr int kExitInterrupted = 130;  // 128 + SIGINT, as a shell reports an interrupted command
constexpr const char* kDefaultScenario = "pick-and-place";
constexpr const char* kLogName = "cellguard-demo.log";
constexpr const char* kPlotName = "cellguard-demo.png";
constexpr const char* kSummaryName = "summary.txt";
constexpr const char* kSocketName = "cellguard.sock";
constexpr std::size_t kMaxSocketPath = 100;  // sockaddr_un::sun_path holds 108 bytes with its NUL
constexpr int kMaxRotatedLogs = 100;         // PATH.1 .. PATH.n of the recorder's rotation
constexpr auto kStartTimeout = std::chrono::seconds(10);
constexpr auto kPollInterval = std::chrono::milliseconds(100);
constexpr double kMaxCycleGap_s = 1.0;        // a longer gap between two records is a stopped clock, not time
constexpr double kControllerMargin_s = 60.0;  // the demo stops the controller itself, after the daemon

struct DemoOptions {
  std::string config_path;
  std::string scenario;  // a file, or the name of one in the configuration's scenarios folder
  double duration_s = 0.0;
  std::string out_dir = "cellguard-demo";
  std::uint64_t seed = 1;
  bool quiet = false;
  bool no_plot = false;
  std::string protocol = "orca";  // or egm
};

[[noreturn]] void fail(const std::string& message, int code = kExitFailure) {
  std::cerr << "cellguard demo: " << message << '\n';
  throw CLI::RuntimeError(code);
}

// SIGINT and SIGTERM blocked in every thread (construct it before any thread starts) and taken here
// synchronously: the demo stops the cell in order instead of dying half-way.
class InterruptSignals {
 public:
  InterruptSignals() {
    sigemptyset(&set_);
    sigaddset(&set_, SIGINT);
    sigaddset(&set_, SIGTERM);
    pthread_sigmask(SIG_BLOCK, &set_, nullptr);
  }
  // Waits up to `timeout` for one of them; 0 when none came.
  int wait(std::chrono::nanoseconds timeout) const {
    const auto ns = std::max<std::int64_t>(0, timeout.count());
    const timespec ts{static_cast<std::time_t>(ns / 1'000'000'000), static_cast<long>(ns % 1'000'000'000)};
    for (;;) {
      const int signal = ::sigtimedwait(&set_, nullptr, &ts);
      if (signal > 0) return signal;
      if (errno != EINTR) return 0;
    }
  }

 private:
  sigset_t set_{};
};

// The daemon's logger, passed in (DaemonOptions::logger): quieter than cellguardd's, so that the daemon's
// routine lines (start, stop, per-thread figures, all in the summary) do not interleave with the progress.
std::shared_ptr<spdlog::logger> quiet_daemon_logger(bool quiet) {
  auto logger =
      std::make_shared<spdlog::logger>("cellguardd", std::make_shared<spdlog::sinks::stderr_color_sink_mt>());
  logger->set_pattern("cellguardd: %l: %v");
  logger->set_level(quiet ? spdlog::level::err : spdlog::level::warn);
  return logger;
}

std::vector<std::string> rotated_logs(const std::string& log_path) {
  std::vector<std::string> files;
  std::error_code error;
  for (int i = kMaxRotatedLogs; i >= 1; --i) {
    const std::string file = log_path + "." + std::to_string(i);
    if (fs::exists(file, error)) files.push_back(file);
  }
  return files;
}

// What the log says, cycle by cycle, from the first cycle with a fresh robot state (before it the daemon
// waits for the controller and holds in stop).
struct LogFigures {
  sim::RunSummary summary;
  safety::SafetyCase safety_case;  // the ISO/TS 15066 oracle over the same records
  std::vector<std::string> files;
  std::uint64_t bytes = 0;
  std::uint64_t records = 0;
  std::uint64_t waiting_cycles = 0;      // before the first robot state
  std::uint64_t missing_cycles = 0;      // gaps in the cycle counter: records the recorder dropped
  std::uint64_t unknown_separation = 0;  // cycles without simulator truth (no sensor frame yet)
  std::uint64_t events = 0;
  double period_s = 0.004;
  std::string problem;  // a truncated or damaged file
};

LogFigures read_log(const std::string& log_path, const safety::OracleParams& oracle_params) {
  LogFigures figures;
  std::unique_ptr<safety::Iso15066Oracle> oracle;
  auto blind = std::make_unique<cyclelog::CycleRecord>();
  figures.files = rotated_logs(log_path);
  figures.files.push_back(log_path);
  bool robot_seen = false;
  bool scan_seen = false;
  bool has_time = false;
  double previous_t_s = 0.0;
  bool has_previous = false;
  std::int64_t previous_cycle = 0;
  for (const std::string& file : figures.files) {
    try {
      cyclelog::LogReader reader(file);
      if (reader.header().period_s > 0.0) figures.period_s = reader.header().period_s;
      if (!oracle) oracle = std::make_unique<safety::Iso15066Oracle>(oracle_params, figures.period_s);
      for (cyclelog::LogReader::Item item; (item = reader.next()) != cyclelog::LogReader::Item::kEnd;) {
        if (item == cyclelog::LogReader::Item::kEvent) {
          ++figures.events;
          continue;
        }
        const cyclelog::CycleRecord& r = reader.record();
        ++figures.records;
        if (has_previous && r.cycle > previous_cycle + 1)
          figures.missing_cycles += static_cast<std::uint64_t>(r.cycle - previous_cycle - 1);
        has_previous = true;
        previous_cycle = r.cycle;
        robot_seen = robot_seen || r.robot_fresh;
        if (!robot_seen) {
          ++figures.waiting_cycles;
          continue;
        }
        sim::CycleFigures cycle;
        // The time since the previous cycle, not the nominal period: a late robot state makes the control
        // loop run a deadline cycle and then the fresh one, so cycles outnumber periods on a loaded host.
        cycle.period_s = has_time ? std::clamp(r.t_s - previous_t_s, 0.0, kMaxCycleGap_s) : figures.period_s;
        has_time = true;
        previous_t_s = r.t_s;
        cycle.level = static_cast<control::DangerLevel>(r.level);
        cycle.phase = static_cast<control::TaskPhase>(r.phase);
        cycle.task_time_s = r.task_time_s;
        cycle.e_pos_m = position_error_norm(r);
        cycle.e_ori_rad = orientation_error_norm(r);
        // The simulated cell has its truth from its first real scan on; before it (placeholder scans, all
        // codes 0, while the cell waits for a joint state) the recorded separation means nothing.
        scan_seen = scan_seen || std::any_of(r.counts.begin(), r.counts.end(), [](auto c) { return c != 0; });
        cycle.min_separation_m = scan_seen ? r.min_separation_m : NAN;
        if (std::isnan(cycle.min_separation_m)) {
          // A cycle without a sensor frame has no truth to add; counted, not allowed to hide the rest.
          ++figures.unknown_separation;
          cycle.min_separation_m = INFINITY;
        }
        cycle.override_reason = static_cast<control::OverrideReason>(r.override_reason);
        cycle.limited = r.limited;
        figures.summary.add(cycle);
        if (scan_seen) {
          oracle->add(r);
        } else {
          // No truth before the first real scan: the oracle reads this cycle as one of the real cell's.
          *blind = r;
          blind->min_separation_m = NAN;
          blind->truth.resize(0);
          blind->sep_region.fill(NAN);
          blind->approach_speed_mps = NAN;
          oracle->add(*blind);
        }
      }
      figures.bytes += reader.file_bytes();
      if (reader.truncated())
        figures.problem = file + " ends inside a sample (read up to its last whole one)";
    } catch (const cyclelog::LogError& e) {
      figures.problem = e.what();
    }
  }
  if (oracle) figures.safety_case = oracle->result();
  return figures;
}

struct LinkFigures {
  supervisor::LinkSummary last;           // the daemon's view, last sample while the cell ran
  std::map<std::string, double> state_s;  // time in each link state, sampled at kPollInterval
  sim::ControllerTotals controller;
  std::uint16_t port = 0;
};

struct DemoReport {
  std::string scenario_name;
  std::string scenario_path;
  std::uint64_t seed = 1;
  double planned_s = 0.0;
  double ran_s = 0.0;      // from the controller's start to the stop
  double wall_s = 0.0;     // with start-up, shutdown and the summary
  std::string stopped_by;  // empty: the duration ran out
  LogFigures log;
  LinkFigures link;
  std::vector<supervisor::ThreadTiming> threads;
  std::string realtime_report;
  std::string log_path;
  std::string plot;  // the PNG path, or why there is none
  std::string summary_path;
  std::vector<std::string> resets;  // link faults the demo acknowledged: when, and which
};

std::string format(const char* pattern, auto... values) {
  char line[256];
  std::snprintf(line, sizeof line, pattern, values...);
  return line;
}

unsigned long long n(std::uint64_t value) { return static_cast<unsigned long long>(value); }

void print_report(std::ostream& out, const DemoReport& r) {
  out << "cellguard demo: scenario " << r.scenario_name << " (" << r.scenario_path << "), seed " << r.seed
      << '\n';
  if (r.stopped_by.empty()) {
    out << format("ran %.1f s in real time\n", r.ran_s);
  } else {
    out << format("stopped after %.1f of %.1f s: %s\n", r.ran_s, r.planned_s, r.stopped_by.c_str());
  }
  const LogFigures& log = r.log;
  out << format(
      "recorded: %llu cycles; %.2f s waiting for the controller left out; %llu cycles lost; "
      "%llu events\n",
      n(log.records), static_cast<double>(log.waiting_cycles) * log.period_s, n(log.missing_cycles),
      n(log.events));
  if (!log.problem.empty()) out << "  warning: " << log.problem << '\n';
  log.summary.print(out);
  if (log.unknown_separation > 0)
    out << format("  (no simulator truth in %llu cycles without a sensor frame)\n",
                  n(log.unknown_separation));
  safety::print_safety_case(out, log.safety_case);

  const LinkFigures& link = r.link;
  const sim::ControllerTotals& c = link.controller;
  out << format("link: %s over loopback UDP (daemon port %u)\n", link.last.protocol.c_str(),
                static_cast<unsigned>(link.port));
  std::string states;
  for (const auto& [state, seconds] : link.state_s)
    states += (states.empty() ? "" : ", ") + format("%s %.1f s", state.c_str(), seconds);
  out << "  states: " << (states.empty() ? "none seen" : states) << '\n';
  out << format(
      "  at the end: %s, fault %s, quality %s (%.1f %% fresh states), %llu missed periods, %llu "
      "dropped datagrams\n",
      link.last.state.c_str(), link.last.fault.c_str(), link.last.quality.c_str(),
      100.0 * link.last.success_rate, n(link.last.missed_periods), n(link.last.dropped_datagrams));
  if (!r.resets.empty()) {
    std::string when;
    for (const std::string& reset : r.resets) when += (when.empty() ? "" : ", ") + reset;
    out << "  link faults acknowledged by the demo (cellguard reset): " << r.resets.size() << ", at " << when
        << '\n';
  }
  out << format(
      "  controller: %llu sessions, %llu robot states sent (%llu lost), %llu commands: %llu on "
      "time, %llu late, %llu missed\n",
      n(c.sessions), n(c.states_sent), n(c.states_lost), n(c.commands), n(c.commands_on_time), n(c.late),
      n(c.missed));
  if (c.commands > 0) {
    out << format("  round trip (state to command): min %.3f ms, mean %.3f ms, max %.3f ms\n",
                  static_cast<double>(c.rtt_min_us) * 1e-3, c.rtt_mean_us * 1e-3,
                  static_cast<double>(c.rtt_max_us) * 1e-3);
  } else {
    out << "  round trip: no command answered a state\n";
  }
  out << format("  controller clock: %llu cycles, %llu overruns, latest tick %.3f ms late\n", n(c.cycles),
                n(c.overruns), static_cast<double>(c.max_tick_late_us) * 1e-3);

  out << "timing of the daemon's threads (us):\n"
      << "  thread      cycles  wake-up mean    p99    max  compute mean    p99    max  overruns  missed  "
         "dropped\n";
  for (const supervisor::ThreadTiming& t : r.threads) {
    if (t.name == "recorder") {
      out << format("  %-8s %9llu records written %60llu\n", t.name.c_str(), n(t.cycles),
                    n(t.dropped_records));
      continue;
    }
    out << format("  %-8s %9llu %12.1f %6.1f %6.1f %12.1f %6.1f %6.1f %9llu %7llu %8llu\n", t.name.c_str(),
                  n(t.cycles), t.wakeup_latency.mean_s * 1e6, t.wakeup_latency.p99_s * 1e6,
                  t.wakeup_latency.max_s * 1e6, t.compute.mean_s * 1e6, t.compute.p99_s * 1e6,
                  t.compute.max_s * 1e6, n(t.overruns), n(t.missed_messages), n(t.dropped_records));
  }
  if (r.realtime_report.empty()) {
    out << "scheduling: as configured (SCHED_FIFO priorities, memory locked)\n";
  } else {
    out << "scheduling: degraded:\n";
    std::istringstream lines(r.realtime_report);
    for (std::string line; std::getline(lines, line);)
      if (!line.empty()) out << "  " << line << '\n';
  }
  out << format("log: %s (%llu bytes", r.log_path.c_str(), n(log.bytes))
      << (log.files.size() > 1 ? format(" in %zu files", log.files.size()) : std::string()) << ")\n";
  out << "plot: " << r.plot << '\n';
  out << "summary: " << r.summary_path << '\n';
}

std::string progress_line(double t_s, double duration_s, const supervisor::DaemonStatus& s) {
  std::string line =
      format("demo %6.1f/%.1f s  level %-6s  cdf_n %7.2f  m %.2f  f %.2f  link %s (%s)", t_s, duration_s,
             s.danger_level.c_str(), s.cdf_n, s.m, s.f, s.link.state.c_str(), s.link.quality.c_str());
  if (s.override_reason != "none") line += "  stop: " + s.override_reason;
  return line;
}

// Removes what an earlier demo left under these names, so that the summary reads this run only.
void clear_previous_outputs(const std::string& log_path, const std::string& plot_path) {
  std::error_code error;
  for (const std::string& file : rotated_logs(log_path)) fs::remove(file, error);
  fs::remove(log_path, error);
  fs::remove(plot_path, error);
}

// The control socket goes into the output folder unless its path is too long for a Unix socket; then into
// a private temporary folder, removed at the end.
class SocketPlace {
 public:
  explicit SocketPlace(const fs::path& out_dir) {
    const fs::path in_out = out_dir / kSocketName;
    if (in_out.string().size() <= kMaxSocketPath) {
      path_ = in_out.string();
      return;
    }
    const char* base = std::getenv("TMPDIR");
    std::string pattern =
        std::string(base != nullptr && *base != '\0' ? base : "/tmp") + "/cellguard-demo-XXXXXX";
    if (::mkdtemp(pattern.data()) == nullptr) fail("cannot create a temporary folder for the control socket");
    temporary_ = pattern;
    path_ = (fs::path(pattern) / kSocketName).string();
  }
  ~SocketPlace() {
    std::error_code error;
    fs::remove(path_, error);
    if (!temporary_.empty()) fs::remove_all(temporary_, error);
  }
  SocketPlace(const SocketPlace&) = delete;
  SocketPlace& operator=(const SocketPlace&) = delete;
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  std::string temporary_;
};

// The daemon and the controller on their own threads; stopping is always daemon first (its link leaves
// commanding and says bye while the controller still answers), then the controller.
struct CellThreads {
  runtime::Daemon* daemon = nullptr;
  std::function<sim::ControllerTotals()> run_controller;
  std::function<void()> stop_controller;
  std::thread daemon_thread;
  std::thread controller_thread;
  std::atomic<bool> daemon_finished{false};
  std::atomic<bool> controller_finished{false};
  int daemon_exit = 0;
  std::string daemon_error;
  sim::ControllerTotals controller_stats;
  std::string controller_error;

  void start_daemon(runtime::Daemon& d) {
    daemon = &d;
    daemon_thread = std::thread([this] {
      try {
        daemon_exit = daemon->run();
      } catch (const std::exception& e) {
        daemon_error = e.what();
        daemon_exit = kExitFailure;
      }
      daemon_finished = true;
    });
  }
  void start_controller(std::function<sim::ControllerTotals()> run, std::function<void()> stop) {
    run_controller = std::move(run);
    stop_controller = std::move(stop);
    controller_thread = std::thread([this] {
      try {
        controller_stats = run_controller();
      } catch (const std::exception& e) {
        controller_error = e.what();
      }
      controller_finished = true;
    });
  }
  void stop() {
    if (daemon != nullptr) daemon->request_stop();
    if (daemon_thread.joinable()) daemon_thread.join();
    if (stop_controller) stop_controller();
    if (controller_thread.joinable()) controller_thread.join();
  }
  ~CellThreads() { stop(); }
};

std::string make_plot(const std::string& log_path, const std::string& plot_path, const std::string& title) {
  PlotRequest request;
  request.log_path = log_path;
  request.out_path = plot_path;
  request.title = title;
  try {
    std::ostringstream notes;  // a truncated log or defaulted thresholds: the summary says so already
    (void)write_plot(request, notes, "cellguard demo");
    return plot_path;
  } catch (const PlotError& e) {
    if (e.failure() == PlotFailure::kNoGnuplot) return std::string("not written: ") + e.what();
    throw;
  }
}

// What the demo runs, checked before anything starts: the scenario, its duration, the controller's
// configuration and the output files.
struct DemoPlan {
  bool egm = false;
  std::string scenario_path;
  simcell::Scenario scenario;
  double duration_s = 0.0;
  control::ControllerConfig controller_config;
  fs::path out_dir;
  std::string log_path;
  std::string plot_path;
  std::string summary_path;
};

DemoPlan plan_demo(const DemoOptions& options) {
  DemoPlan plan;
  if (options.protocol != "orca" && options.protocol != "egm") {
    throw UsageError("demo: --protocol must be orca or egm, not '" + options.protocol + "'");
  }
  plan.egm = options.protocol == "egm";
  if (options.duration_s < 0.0 || !std::isfinite(options.duration_s))
    throw UsageError("demo: --duration must be a number of seconds >= 0");
  plan.scenario_path = resolve_scenario(options.scenario.empty() ? kDefaultScenario : options.scenario,
                                        options.config_path, "demo");
  try {
    plan.scenario = simcell::load_scenario(plan.scenario_path);
  } catch (const simcell::ScenarioError& e) {
    throw UsageError(std::string("demo: ") + e.what());
  }
  plan.duration_s = options.duration_s > 0.0 ? options.duration_s : plan.scenario.duration_s;
  if (!(plan.duration_s > 0.0))
    throw UsageError("demo: --duration: the scenario has no duration; give one (> 0 s)");
  plan.controller_config = config::load_controller_config(options.config_path, plan.scenario_path);

  std::error_code error;
  plan.out_dir = fs::absolute(options.out_dir, error);
  fs::create_directories(plan.out_dir, error);
  if (error || !fs::is_directory(plan.out_dir)) {
    fail("--out-dir " + options.out_dir + ": cannot create the folder" +
         (error ? ": " + error.message() : std::string()));
  }
  plan.log_path = (plan.out_dir / kLogName).string();
  plan.plot_path = (plan.out_dir / kPlotName).string();
  plan.summary_path = (plan.out_dir / kSummaryName).string();
  return plan;
}

std::unique_ptr<runtime::Daemon> make_daemon(const DemoOptions& options, const DemoPlan& plan,
                                             const std::string& socket_path) {
  runtime::DaemonOptions daemon_options;
  daemon_options.config_path = options.config_path;
  daemon_options.logger = quiet_daemon_logger(options.quiet);
  daemon_options.scenario_path = plan.scenario_path;
  daemon_options.socket_path = socket_path;
  daemon_options.log_path = plan.log_path;
  daemon_options.bind_any_port = true;  // next to a cellguardd on the default port
  daemon_options.simulation_seed = options.seed;
  daemon_options.egm = plan.egm;
  daemon_options.view = true;  // daemon.view, on any free port when its own is taken
  try {
    return std::make_unique<runtime::Daemon>(daemon_options);
  } catch (const config::ConfigError&) {
    throw;
  } catch (const std::exception& e) {
    fail(std::string("cannot start the daemon: ") + e.what());
  }
}

// The simulated IRC5 of the protocol, made before the daemon's threads start (its socket is bound, its
// configuration checked) and run on the cell's controller thread.
class SimulatedIrc5 {
 public:
  SimulatedIrc5(const DemoOptions& options, const DemoPlan& plan, std::uint16_t daemon_port) {
    sim::ControllerConfig cell;
    cell.daemon = udp::Address{udp::kLoopback, daemon_port};
    cell.duration_s = plan.duration_s + kControllerMargin_s;
    cell.seed = options.seed;
    cell.q0 = orca::to_wire(
        task_start_pose(plan.controller_config, options.quiet ? nullptr : &std::cerr, "cellguard demo"));
    try {
      if (plan.egm) {
        egm_ = std::make_unique<sim::EgmController>(cell);
      } else {
        orca_ = std::make_unique<sim::SimulatedController>(cell);
      }
    } catch (const std::exception& e) {
      fail(std::string("cannot start the simulated controller: ") + e.what());
    }
  }
  void start(CellThreads& threads) {
    if (egm_) {
      threads.start_controller([this] { return sim::ControllerTotals(egm_->run()); },
                               [this] { egm_->stop(); });
    } else {
      threads.start_controller([this] { return sim::ControllerTotals(orca_->run()); },
                               [this] { orca_->stop(); });
    }
  }

 private:
  std::unique_ptr<sim::SimulatedController> orca_;
  std::unique_ptr<sim::EgmController> egm_;
};

// Waits until the daemon is ready; an exit code when the demo must end instead (a signal), fail() when
// the daemon stopped or did not get ready in time.
std::optional<int> wait_until_ready(runtime::Daemon& daemon, CellThreads& threads,
                                    const InterruptSignals& signals) {
  const auto ready_by = Clock::now() + kStartTimeout;
  while (!daemon.ready()) {
    if (const int signal = signals.wait(std::chrono::milliseconds(10)); signal != 0) {
      threads.stop();
      std::cerr << "cellguard demo: " << ::strsignal(signal) << " while starting: stopped\n";
      return kExitInterrupted;
    }
    if (threads.daemon_finished) {
      threads.stop();
      const std::string realtime = daemon.realtime_report();
      fail("the daemon stopped while starting" +
           (threads.daemon_error.empty() ? " (exit code " + std::to_string(threads.daemon_exit) + ")"
                                         : ": " + threads.daemon_error) +
           (realtime.empty() ? std::string() : ":\n" + realtime));
    }
    if (Clock::now() > ready_by) {
      threads.stop();
      fail("the daemon did not get ready within 10 s");
    }
  }
  return std::nullopt;
}

void announce(const DemoPlan& plan, runtime::Daemon& daemon, const std::string& socket_path) {
  std::cerr << "cellguard demo: " << plan.scenario.name << " for " << plan.duration_s
            << " s in real time; daemon on 127.0.0.1:" << daemon.bound_port() << ", control socket "
            << socket_path << " (Ctrl-C stops)\n";
  if (const std::string view = daemon.view_url(); !view.empty()) {
    std::cerr << "cellguard demo: view " << view << " in a browser; Foxglove or Lichtblick: ws://"
              << view.substr(7, view.size() - 8) << " (docs/view.md)\n";
  }
}

// The cell runs until the duration is over, a signal comes, or the daemon or the controller stops: the
// link's states are sampled, progress is shown once a second, and a link fault is acknowledged as an
// operator would. Fills the report's link figures, resets, run time and why it stopped; true when
// interrupted.
bool run_cell(const DemoOptions& options, const DemoPlan& plan, runtime::Daemon& daemon, CellThreads& threads,
              const InterruptSignals& signals, DemoReport& report) {
  const auto start = Clock::now();
  const auto end =
      start + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(plan.duration_s));
  auto next_progress = start + std::chrono::seconds(1);
  auto last_sample = start;
  bool interrupted = false;
  for (;;) {
    // Wakes at each whole second and at the end exactly, so that the progress and the run time are on
    // the second.
    const Clock::time_point wake = std::min({Clock::now() + kPollInterval, next_progress, end});
    const int signal = signals.wait(wake - Clock::now());
    const auto now = Clock::now();
    const supervisor::DaemonStatus status = daemon.status();
    report.link.state_s[status.link.state] += std::chrono::duration<double>(now - last_sample).count();
    report.link.last = status.link;
    last_sample = now;
    const double t = std::chrono::duration<double>(now - start).count();
    if (signal != 0) {
      interrupted = true;
      report.stopped_by = std::string(::strsignal(signal)) + " (interrupted)";
      if (!options.quiet) std::cerr << "\ncellguard demo: " << ::strsignal(signal) << ": stopping the cell\n";
      break;
    }
    if (threads.daemon_finished) {
      // A clean stop that nobody asked for: the daemon's own signal handling took SIGINT or SIGTERM.
      interrupted = threads.daemon_exit == 0 && threads.daemon_error.empty();
      report.stopped_by = interrupted ? std::string("a stop signal (interrupted)")
                          : threads.daemon_error.empty()
                              ? "the daemon stopped (exit code " + std::to_string(threads.daemon_exit) + ")"
                              : "the daemon failed: " + threads.daemon_error;
      if (interrupted && !options.quiet) std::cerr << "\ncellguard demo: stop signal: stopping the cell\n";
      break;
    }
    if (threads.controller_finished) {
      report.stopped_by =
          "the simulated controller stopped" +
          (threads.controller_error.empty() ? std::string() : ": " + threads.controller_error);
      break;
    }
    if (now >= next_progress) {
      if (!options.quiet) std::cerr << progress_line(t, plan.duration_s, status) << '\n';
      // The demo plays the operator: a link fault (a host stall that made the control answers late or timed
      // the link out) is acknowledged with `cellguard reset` once a second until the daemon accepts it, and
      // every acknowledgement goes into the summary.
      if (status.link.state == "fault") {
        const supervisor::ResetOutcome reset = daemon.reset();
        if (reset.rearmed) {
          report.resets.push_back(format("%.1f s (%s)", t, status.link.fault.c_str()));
          if (!options.quiet) {
            std::cerr << "cellguard demo: link fault '" << status.link.fault
                      << "' acknowledged (cellguard reset): re-armed\n";
          }
        }
      }
      while (next_progress <= now) next_progress += std::chrono::seconds(1);  // a stalled host skips lines
    }
    if (now >= end) break;
  }
  report.ran_s = std::min(plan.duration_s, std::chrono::duration<double>(Clock::now() - start).count());
  return interrupted;
}

// The plot and the summary (printed and written) of a finished run; the exit code.
int finish_report(const DemoOptions& options, const DemoPlan& plan, DemoReport& report, int code,
                  Clock::time_point wall_start) {
  if (options.no_plot) {
    report.plot = "not written (--no-plot)";
  } else if (report.log.records == 0) {
    report.plot = "not written (no cycle records)";
  } else {
    try {
      report.plot = make_plot(plan.log_path, plan.plot_path, "cellguard demo: " + plan.scenario.name);
    } catch (const PlotError& e) {
      report.plot = std::string("failed: ") + e.what();
      code = kExitFailure;
    }
  }
  report.wall_s = std::chrono::duration<double>(Clock::now() - wall_start).count();

  std::ostringstream text;
  print_report(text, report);
  std::cout << text.str() << std::flush;
  std::ofstream summary_file(plan.summary_path);
  summary_file << text.str();
  if (!summary_file) {
    std::cerr << "cellguard demo: " << plan.summary_path << ": cannot write the summary\n";
    code = kExitFailure;
  }
  return code;
}

int run_demo(const DemoOptions& options) {
  const auto wall_start = Clock::now();
  const DemoPlan plan = plan_demo(options);
  clear_previous_outputs(plan.log_path, plan.plot_path);
  const SocketPlace socket(plan.out_dir);
  // Before any thread exists, so that every thread inherits the blocked signals.
  const InterruptSignals signals;
  std::unique_ptr<runtime::Daemon> daemon = make_daemon(options, plan, socket.path());
  SimulatedIrc5 controller(options, plan, daemon->bound_port());

  DemoReport report;
  CellThreads threads;
  threads.start_daemon(*daemon);
  if (const std::optional<int> code = wait_until_ready(*daemon, threads, signals)) return *code;
  controller.start(threads);
  if (!options.quiet) announce(plan, *daemon, socket.path());
  const bool interrupted = run_cell(options, plan, *daemon, threads, signals, report);
  threads.stop();
  const bool daemon_failed = threads.daemon_exit != 0 || !threads.daemon_error.empty();

  report.scenario_name = plan.scenario.name;
  report.scenario_path = plan.scenario_path;
  report.seed = options.seed;
  report.planned_s = plan.duration_s;
  report.link.controller = threads.controller_stats;
  report.link.port = daemon->bound_port();
  report.threads = daemon->status().threads;
  report.realtime_report = daemon->realtime_report();
  report.log_path = plan.log_path;
  report.summary_path = plan.summary_path;
  report.log = read_log(plan.log_path, safety::oracle_params(plan.controller_config));

  const int code = finish_report(
      options, plan, report, daemon_failed ? kExitFailure : (interrupted ? kExitInterrupted : 0), wall_start);
  if (daemon_failed) std::cerr << "cellguard demo: " << report.stopped_by << '\n';
  return code;
}

}  // namespace

void add_demo_command(CLI::App& app) {
  auto options = std::make_shared<DemoOptions>();
  options->config_path = config::default_config_path();
  CLI::App* command = app.add_subcommand(
      "demo",
      "Run the simulated cell in real time: the daemon with the simulated DAQ, the simulated IRC5 over "
      "loopback UDP and a scenario with people; progress, then a summary, the log and the plot");
  command->add_option("--scenario", options->scenario,
                      "scenario file, or the name of one in the configuration's scenarios folder (default: "
                      "pick-and-place)");
  command->add_option("--config", options->config_path, "cell configuration file")->capture_default_str();
  command->add_option("--duration", options->duration_s, "run time in s (default: the scenario's)")
      ->check(CLI::NonNegativeNumber);
  command->add_option("--out-dir", options->out_dir, "folder for the log, the plot and the summary")
      ->capture_default_str();
  command
      ->add_option(
          "--seed", options->seed,
          "seed of the simulated sensors (noise, update phases) and the controller's fault injection")
      ->capture_default_str();
  command->add_option("--protocol", options->protocol, "the controller link: orca (LabComm) or egm (ABB EGM)")
      ->capture_default_str();
  command->add_flag("--quiet", options->quiet, "no progress on stderr");
  command->add_flag("--no-plot", options->no_plot, "do not draw the plot (needs gnuplot)");
  command->footer(
      "Writes OUT-DIR/cellguard-demo.log (docs/log-format.md), OUT-DIR/cellguard-demo.png (cellguard plot)\n"
      "and OUT-DIR/summary.txt; the control socket is OUT-DIR/cellguard.sock while it runs (cellguard "
      "status\n"
      "--socket ...). Ctrl-C stops the cell cleanly and still prints the summary (exit code 130).\n"
      "The demo plays the operator: a latched link fault (a host stall made the control answers late or\n"
      "timed the link out) is acknowledged with cellguard reset once the daemon accepts it; the summary\n"
      "lists every such acknowledgement.");
  command->callback([options] {
    const int code = run_demo(*options);
    if (code != 0) throw CLI::RuntimeError(code);
  });
}

}  // namespace cellguard::tools
