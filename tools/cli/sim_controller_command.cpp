#include "tools/cli/sim_controller_command.hpp"

#include <CLI/CLI.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <memory>
#include <string>

#include "daemon/config/cell_config.hpp"
#include "daemon/config/controller_config.hpp"
#include "drivers/orca/joint_conversion.hpp"
#include "tools/cli/arguments.hpp"
#include "tools/cli/scenario_choice.hpp"
#include "tools/sim_controller/egm_controller.hpp"
#include "tools/sim_controller/simulated_controller.hpp"

namespace cellguard::tools {
namespace {

struct SimControllerOptions {
  std::string protocol = "orca";
  int port = 0;
  std::string daemon;  // empty: 127.0.0.1 on the protocol's default port
  std::string bind = "127.0.0.1";
  double duration_s = 10.0;
  std::uint64_t seed = 1;
  std::string burst;    // AT:N
  std::string silence;  // AT:DURATION
  bool quiet = false;
  sim::FaultPlan faults;
  // Where the robot starts: --q0, else the first pose of the scenario's task in this cell.
  std::string q0;
  std::string config_path;
  std::string scenario = "pick-and-place";
};

// The joints the simulated robot starts at.
orca::JointVector start_joints(const SimControllerOptions& o) {
  if (!o.q0.empty()) {
    const std::vector<double> q = parse_numbers(o.q0, orca::kJoints, "sim-controller: --q0");
    orca::JointVector out{};
    std::copy(q.begin(), q.end(), out.begin());
    return out;
  }
  const std::string scenario = resolve_scenario(o.scenario, o.config_path, "sim-controller");
  const control::ControllerConfig config = config::load_controller_config(o.config_path, scenario);
  return orca::to_wire(task_start_pose(config, &std::cerr, "cellguard sim-controller"));
}

// One finite number, the whole text.
double parse_number(const std::string& text, const std::string& what) {
  char* end = nullptr;
  const double value = std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size() || !std::isfinite(value)) {
    throw UsageError("sim-controller: " + what + ": '" + text + "' is not a number");
  }
  return value;
}

// "A:B" -> {A, B}, both finite numbers.
std::pair<double, double> parse_pair(const std::string& text, const std::string& what) {
  const auto colon = text.find(':');
  if (colon == std::string::npos) {
    throw UsageError("sim-controller: " + what + " expects AT:VALUE, got '" + text + "'");
  }
  return {parse_number(text.substr(0, colon), what), parse_number(text.substr(colon + 1), what)};
}

void print_start(const sim::ControllerConfig& c, const SimControllerOptions& o) {
  std::printf("start q = %.6f,%.6f,%.6f,%.6f,%.6f,%.6f rad (%s)\n", c.q0[0], c.q0[1], c.q0[2], c.q0[3],
              c.q0[4], c.q0[5],
              o.q0.empty() ? ("the first pose of " + o.scenario + "'s task").c_str() : "--q0");
  std::fflush(stdout);
}

void run_egm(const sim::ControllerConfig& c, const SimControllerOptions& o) {
  std::unique_ptr<sim::EgmController> controller;
  try {
    controller = std::make_unique<sim::EgmController>(c);
  } catch (const std::invalid_argument& e) {
    throw UsageError(std::string("sim-controller: ") + e.what());
  }
  std::cout << "sim-controller: egm on " << udp::to_string(controller->local_address()) << " -> daemon "
            << udp::to_string(c.daemon) << ", " << c.duration_s << " s, seed " << c.seed << std::endl;
  print_start(c, o);
  const sim::EgmControllerStats s = controller->run();
  const auto n = [](std::uint64_t v) { return static_cast<unsigned long long>(v); };
  std::printf(
      "total: %llu cycles, %llu sessions, %llu EgmRobot sent, %llu lost, %llu replies (%llu on time, "
      "%llu late, %llu missed, %llu stale), rtt min/mean/max %.2f/%.2f/%.2f ms, %llu speed violations, "
      "%llu wrong source, %llu malformed, %llu send errors, %llu overruns\n",
      n(s.cycles), n(s.sessions), n(s.states_sent), n(s.states_lost), n(s.commands), n(s.commands_on_time),
      n(s.late), n(s.missed), n(s.stale), static_cast<double>(s.rtt_min_us) * 1e-3, s.rtt_mean_us * 1e-3,
      static_cast<double>(s.rtt_max_us) * 1e-3, n(s.speed_violations), n(s.wrong_source), n(s.malformed),
      n(s.send_errors), n(s.overruns));
}

void run(const SimControllerOptions& o) {
  const bool egm = o.protocol == "egm";
  if (!egm && o.protocol != "orca") {
    throw UsageError("sim-controller: unknown --protocol '" + o.protocol + "' (orca or egm)");
  }
  sim::ControllerConfig c;
  try {
    c.daemon = udp::parse_host_port(
        !o.daemon.empty()
            ? o.daemon
            : "127.0.0.1:" + std::to_string(egm ? sim::kDefaultEgmDaemonPort : sim::kDefaultDaemonPort));
    c.local = udp::parse_address(o.bind, std::to_string(o.port));
  } catch (const udp::UdpError& e) {
    throw UsageError(std::string("sim-controller: ") + e.what());
  }
  c.duration_s = o.duration_s;
  c.seed = o.seed;
  c.q0 = start_joints(o);
  c.faults = o.faults;
  if (!o.burst.empty()) {
    const auto [at, n] = parse_pair(o.burst, "--burst");
    if (n < 0 || n != static_cast<int>(n))
      throw UsageError("sim-controller: --burst N must be a whole number >= 0");
    c.faults.burst_at_s = at;
    c.faults.burst_length = static_cast<int>(n);
  }
  if (!o.silence.empty()) {
    const auto [at, duration] = parse_pair(o.silence, "--silence");
    c.faults.silence_at_s = at;
    c.faults.silence_s = duration;
  }
  c.report = o.quiet ? nullptr : &std::cout;
  if (egm) {
    run_egm(c, o);
    return;
  }

  std::unique_ptr<sim::SimulatedController> controller;
  try {
    controller = std::make_unique<sim::SimulatedController>(c);
  } catch (const std::invalid_argument& e) {
    throw UsageError(std::string("sim-controller: ") + e.what());
  }
  std::cout << "sim-controller: orca on " << udp::to_string(controller->local_address()) << " -> daemon "
            << udp::to_string(c.daemon) << ", " << c.duration_s << " s, seed " << c.seed << std::endl;
  print_start(c, o);
  const sim::ControllerStats s = controller->run();
  const auto n = [](std::uint64_t v) { return static_cast<unsigned long long>(v); };
  std::printf(
      "total: %llu cycles, %llu sessions, %llu states sent, %llu lost, %llu commands (%llu on time, "
      "%llu late, %llu missed), rtt min/mean/max %.2f/%.2f/%.2f ms, %llu speed violations, "
      "%llu wrong source, %llu malformed, %llu send errors, %llu overruns\n",
      n(s.cycles), n(s.sessions), n(s.states_sent), n(s.states_lost), n(s.commands), n(s.commands_on_time),
      n(s.late), n(s.missed), static_cast<double>(s.rtt_min_us) * 1e-3, s.rtt_mean_us * 1e-3,
      static_cast<double>(s.rtt_max_us) * 1e-3, n(s.speed_violations), n(s.wrong_source), n(s.malformed),
      n(s.send_errors), n(s.overruns));
}

}  // namespace

void add_sim_controller_command(CLI::App& app) {
  auto options = std::make_shared<SimControllerOptions>();
  CLI::App* cmd = app.add_subcommand(
      "sim-controller",
      "Play the IRC5 for the daemon: 250 Hz robot_state (orca) or EgmRobot (egm), servo model, seeded fault "
      "injection (loopback)");
  SimControllerOptions& o = *options;
  cmd->add_option("--protocol", o.protocol, "orca or egm")->capture_default_str();
  cmd->add_option("--port", o.port, "local UDP port (0: any)")
      ->capture_default_str()
      ->check(CLI::Range(0, 65535));
  cmd->add_option("--bind", o.bind, "local IPv4 address")->capture_default_str();
  cmd->add_option("--daemon", o.daemon,
                  "the daemon's HOST:PORT (default 127.0.0.1:6510, egm: 127.0.0.1:6511)");
  cmd->add_option("--duration", o.duration_s, "run time, s")->capture_default_str();
  o.config_path = config::default_config_path();
  cmd->add_option("--config", o.config_path, "cell configuration (for the task's start pose)")
      ->capture_default_str();
  cmd->add_option("--scenario", o.scenario,
                  "scenario file or name whose task's first pose the robot starts at")
      ->capture_default_str();
  cmd->add_option("--q0", o.q0, "start joints q1,...,q6 (rad) instead of the task's first pose");
  cmd->add_option("--seed", o.seed, "seed of the fault injection")->capture_default_str();
  cmd->add_option("--loss", o.faults.loss, "probability that a state is lost");
  cmd->add_option("--burst", o.burst, "AT:N  lose N consecutive states from AT s");
  cmd->add_option("--delay-ms", o.faults.delay_ms, "delay of every datagram, ms");
  cmd->add_option("--jitter-ms", o.faults.jitter_ms, "extra uniform 0..J ms delay per datagram");
  cmd->add_option("--duplicate", o.faults.duplicate, "probability that a state is sent twice");
  cmd->add_option("--reorder", o.faults.reorder, "probability that a state goes out after the next one");
  cmd->add_option("--corrupt", o.faults.corrupt, "probability that a byte of a state is flipped");
  cmd->add_option("--truncate", o.faults.truncate, "probability that a state is cut short");
  cmd->add_option("--silence", o.silence, "AT:S  send nothing for S seconds from AT s");
  cmd->add_option("--restart-at", o.faults.restart_at_s, "start a new session at this time, s");
  cmd->add_option("--estop-at", o.faults.estop_at_s, "emergency stop at this time, s");
  cmd->add_option("--motors-off-at", o.faults.motors_off_at_s, "motors off at this time, s");
  cmd->add_flag("--quiet", o.quiet, "no per-second statistics");
  cmd->callback([options] { run(*options); });
}

}  // namespace cellguard::tools
