// The whole daemon over loopback, against the transport's floor, measured in the same run:
//   1. cellguardd's runtime (runtime::Daemon, config/cellguard.yaml: simulated DAQ, ORCA link) in this
//      process, driven by the simulated IRC5 (sim::SimulatedController), which times every robot state k
//      until the command answering k arrives;
//   2. a minimal UDP echo on the same loopback: one thread at the link thread's priority answers each
//      datagram of the robot_state's size with one of the joint_command's size, timed by a client that
//      sends at the same 250 Hz, waits on its socket the same way and runs with the same scheduling as the
//      simulated IRC5.
// During the daemon's steady window it also records what the daemon costs in memory: resident size, the
// page faults of each of its threads (/proc/self/task/TID/stat minflt and majflt: the counters that
// getrusage(RUSAGE_THREAD) reports to the thread itself), heap allocations per real-time thread (the
// replaced global allocator of tests/support/thread_allocation_counter), and the bytes of its cycle log.
//
// The daemon runs twice: with the thread layout of its configuration (the link, control and sensor threads
// on one CPU) and with the three threads on any CPU, so that the cost of the layout shows in the same run.
// The link thread's own breakdown of the path by stage (runtime::StatePathTiming) comes with each.
//
//   bench_round_trip --seconds 20 --settle 2 [--protocol orca|egm]
//
// Prints one JSON object on stdout (round trips in us); tools/bench turns it into table rows.
#include <dirent.h>
#include <pthread.h>
#include <sched.h>
#include <stdlib.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "daemon/config/controller_config.hpp"
#include "daemon/rt/realtime_setup.hpp"
#include "daemon/runtime/daemon.hpp"
#include "drivers/cyclelog/log_reader.hpp"
#include "drivers/cyclelog/log_writer.hpp"
#include "drivers/labcomm/labcomm.hpp"
#include "drivers/orca/samples.hpp"
#include "drivers/udp/udp_socket.hpp"
#include "tests/support/thread_allocation_counter.hpp"
#include "tools/sim_controller/egm_controller.hpp"
#include "tools/sim_controller/simulated_controller.hpp"
#include "tools/simulation/start_pose.hpp"

namespace {

using namespace cellguard;
using Json = nlohmann::json;
using cellguard::testing::ThreadAllocationCounter;

const std::string kSource = CELLGUARD_SOURCE_DIR;
const std::string kConfig = kSource + "/config/cellguard.yaml";
const std::string kScenario = kSource + "/config/scenarios/pick-and-place.yaml";
constexpr std::int64_t kPeriodUs = 4000;
constexpr int kClientPriority = 10;  // the simulated IRC5's scheduling in the daemon tests
constexpr int kLinkPriority = 80;    // daemon.threads.link.priority of config/cellguard.yaml
constexpr double kEndMargin_s = 0.3;
const std::vector<std::string> kRealtimeThreads{"cg-sensor", "cg-link", "cg-control"};

struct Options {
  double seconds = 20.0;
  double settle_s = 2.0;
  bool egm = false;  // --protocol egm: ABB EGM instead of the ORCA-style link
};

Options parse(int argc, char** argv) {
  Options o;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string arg = argv[i];
    const double value = std::atof(argv[i + 1]);
    if (arg == "--protocol" && (std::string(argv[i + 1]) == "orca" || std::string(argv[i + 1]) == "egm")) {
      o.egm = std::string(argv[i + 1]) == "egm";
    } else if (arg == "--seconds") {
      o.seconds = value;
    } else if (arg == "--settle") {
      o.settle_s = value;
    } else {
      std::fprintf(stderr,
                   "bench_round_trip: unknown argument %s\nusage: bench_round_trip [--seconds S] "
                   "[--settle S] [--protocol orca|egm]\n",
                   argv[i]);
      std::exit(2);
    }
  }
  if (argc % 2 == 0 || !(o.seconds > 0.0) || o.settle_s < 0.0) {
    std::fprintf(stderr, "bench_round_trip: --seconds > 0 and --settle >= 0, each with a value\n");
    std::exit(2);
  }
  return o;
}

std::int64_t monotonic_us() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return std::int64_t{ts.tv_sec} * 1'000'000 + ts.tv_nsec / 1000;
}

bool set_fifo(int priority) {
  sched_param p{};
  p.sched_priority = priority;
  return pthread_setschedparam(pthread_self(), SCHED_FIFO, &p) == 0;
}

// p50 / p99 / max of a set of round trips (us), exact order statistics.
Json percentiles(std::vector<std::int64_t> samples) {
  Json out{{"count", samples.size()}};
  if (samples.empty()) return out;
  std::sort(samples.begin(), samples.end());
  const auto at = [&](double q) {
    const auto rank = static_cast<std::size_t>(std::ceil(q * static_cast<double>(samples.size())));
    return samples[std::clamp<std::size_t>(rank, 1, samples.size()) - 1];
  };
  out["min_us"] = samples.front();
  out["p50_us"] = at(0.5);
  out["p99_us"] = at(0.99);
  out["p99.9_us"] = at(0.999);
  out["max_us"] = samples.back();
  return out;
}

// The encoded sizes of the link's two datagrams, as the encoders of both sides write them.
std::pair<std::size_t, std::size_t> datagram_sizes() {
  labcomm::Encoder encoder;
  const auto state_sample = encoder.add<orca::RobotState>();
  const auto command_sample = encoder.add<orca::JointCommand>();
  std::array<std::uint8_t, 512> buffer{};
  const std::size_t state = encoder.write(state_sample, orca::RobotState{}, buffer).size;
  const std::size_t command = encoder.write(command_sample, orca::JointCommand{}, buffer).size;
  return {state, command};
}

// Per-thread fault counters of this process, by thread name (several threads of one name are summed).
struct Faults {
  std::uint64_t minor = 0;
  std::uint64_t major = 0;
};
std::map<std::string, Faults> thread_faults() {
  std::map<std::string, Faults> out;
  DIR* tasks = ::opendir("/proc/self/task");
  if (tasks == nullptr) return out;
  while (const dirent* entry = ::readdir(tasks)) {
    if (entry->d_name[0] == '.') continue;
    std::ifstream in(std::string("/proc/self/task/") + entry->d_name + "/stat");
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const std::size_t open = text.find('('), close = text.rfind(')');
    if (open == std::string::npos || close == std::string::npos) continue;
    const std::string name = text.substr(open + 1, close - open - 1);
    std::istringstream fields(text.substr(close + 2));
    std::vector<std::string> f;
    for (std::string field; fields >> field;) f.push_back(field);
    // After the name: state(3) ppid pgrp session tty_nr tpgid flags minflt(10) cminflt majflt(12).
    if (f.size() < 10) continue;
    out[name].minor += std::stoull(f[7]);
    out[name].major += std::stoull(f[9]);
  }
  ::closedir(tasks);
  return out;
}

// A line of /proc/self/status in kB ("VmRSS", "VmHWM", "VmLck").
long status_kb(const std::string& key) {
  std::ifstream in("/proc/self/status");
  for (std::string line; std::getline(in, line);) {
    if (line.rfind(key + ":", 0) == 0) return std::atol(line.c_str() + key.size() + 1);
  }
  return -1;
}

orca::JointVector start_pose() {
  const control::ControllerConfig c = config::load_controller_config(kConfig, kScenario);
  const sim::StartPoseResult pose = sim::solve_start_pose(c, sim::default_seed());
  orca::JointVector q{};
  for (int i = 0; i < control::kNumJoints; ++i) q[static_cast<std::size_t>(i)] = pose.q[i];
  return q;
}

double thread_cpu_s() {
  timespec t{};
  ::clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + static_cast<double>(t.tv_nsec) * 1e-9;
}

// The daemon's log, its samples written again beside it plain and compressed (the recorder's level and
// flush interval): bytes per record of each, and the writer's CPU time per second of log for each, in the
// same process.
Json log_figures(const std::string& path, double seconds, int level) {
  constexpr std::size_t kRecordsPerFlush = 125;  // the recorder flushes every 0.5 s
  cyclelog::LogReader reader(path);
  std::vector<std::uint8_t> plain_buffer(1 << 20);
  std::vector<std::uint8_t> packed_buffer(1 << 20);
  cyclelog::LogWriter plain(plain_buffer);
  cyclelog::WriterOptions packed_options;
  packed_options.compression_level = level;
  cyclelog::LogWriter packed(packed_buffer, packed_options);
  const std::string plain_path = path + ".plain";
  const std::string packed_path = path + ".packed";
  (void)plain.open(plain_path, reader.header());
  (void)packed.open(packed_path, reader.header());
  const std::uint64_t plain_header = plain.file_bytes();
  const std::uint64_t packed_header = packed.file_bytes();
  double plain_cpu = 0.0;
  double packed_cpu = 0.0;
  std::size_t since_flush = 0;
  for (cyclelog::LogReader::Item item; (item = reader.next()) != cyclelog::LogReader::Item::kEnd;) {
    const bool record = item == cyclelog::LogReader::Item::kRecord;
    const bool flush = record && ++since_flush == kRecordsPerFlush;
    double t0 = thread_cpu_s();
    (void)(record ? plain.write(reader.record()) : plain.write(reader.event()));
    if (flush) (void)plain.flush();
    double t1 = thread_cpu_s();
    plain_cpu += t1 - t0;
    t0 = thread_cpu_s();
    (void)(record ? packed.write(reader.record()) : packed.write(reader.event()));
    if (flush) (void)packed.flush();
    t1 = thread_cpu_s();
    packed_cpu += t1 - t0;
    if (flush) since_flush = 0;
  }
  (void)plain.close();
  (void)packed.close();
  const std::uint64_t records = reader.records_read();
  const double log_seconds = static_cast<double>(records) * reader.header().period_s;
  Json out{{"records", records},
           {"events", reader.events_read()},
           {"compressed", reader.compressed()},
           {"level", level},
           {"header_bytes", plain_header},
           {"compressed_header_bytes", packed_header},
           {"file_bytes", reader.file_bytes()},
           {"spot_count", reader.header().spot_count},
           {"seconds", seconds}};
  if (records > 0 && log_seconds > 0.0) {
    const auto per_record = [&](std::uint64_t file, std::uint64_t header) {
      return static_cast<double>(file - header) / static_cast<double>(records);
    };
    out["bytes_per_record"] = per_record(std::filesystem::file_size(plain_path), plain_header);
    out["compressed_bytes_per_record"] = per_record(std::filesystem::file_size(packed_path), packed_header);
    out["writer_cpu_per_log_s"] = plain_cpu / log_seconds;
    out["compressed_writer_cpu_per_log_s"] = packed_cpu / log_seconds;
  }
  std::filesystem::remove(plain_path);
  std::filesystem::remove(packed_path);
  return out;
}

// The simulated controller of the protocol, with the totals both kinds report.
sim::ControllerTotals run_controller(const sim::ControllerConfig& cell, bool egm) {
  if (egm) return sim::EgmController(cell).run();
  return sim::SimulatedController(cell).run();
}

// realtime_cpu: as configured (nullopt) or this CPU for all three real-time threads (-1: any).
Json run_daemon(const Options& o, const std::string& dir, std::size_t expected_samples,
                std::optional<int> realtime_cpu, const std::string& run_name) {
  runtime::DaemonOptions options;
  options.config_path = kConfig;
  options.scenario_path = kScenario;
  options.socket_path = dir + "/" + run_name + ".sock";
  options.log_path = dir + "/" + run_name + ".cglog";
  options.bind_any_port = true;
  options.egm = o.egm;
  options.realtime_cpu = realtime_cpu;
  runtime::Daemon daemon(options);
  int exit_code = -1;
  std::thread daemon_thread([&] { exit_code = daemon.run(); });
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (!daemon.ready() && std::chrono::steady_clock::now() < give_up) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  Json out;
  if (!daemon.ready()) {
    daemon.request_stop();
    daemon_thread.join();
    out["error"] = "the daemon did not become ready in 20 s";
    return out;
  }

  std::vector<std::int64_t> rtt;
  rtt.reserve(expected_samples);
  sim::ControllerConfig cell;
  cell.daemon = udp::Address{udp::kLoopback, daemon.bound_port()};
  cell.duration_s = o.settle_s + o.seconds;
  cell.q0 = start_pose();
  cell.rtt_samples = &rtt;
  sim::ControllerTotals stats;
  bool client_fifo = false;
  std::thread controller_thread([&] {
    client_fifo = set_fifo(kClientPriority);
    stats = run_controller(cell, o.egm);
  });

  // The steady window: start-up (session, first commands, mlockall, pre-faulted stacks) is over.
  std::this_thread::sleep_for(std::chrono::duration<double>(o.settle_s));
  const std::map<std::string, Faults> faults_before = thread_faults();
  const long rss_start_kb = status_kb("VmRSS");
  ThreadAllocationCounter::arm({"cg-sensor", "cg-link", "cg-control"});
  // The window ends shortly before the simulated IRC5 ends its session, so that it is all commanding.
  std::this_thread::sleep_for(std::chrono::duration<double>(std::max(0.1, o.seconds - kEndMargin_s)));
  ThreadAllocationCounter::disarm();
  const std::map<std::string, Faults> faults_after = thread_faults();
  const supervisor::DaemonStatus status = daemon.status();
  const long rss_end_kb = status_kb("VmRSS");
  const long hwm_kb = status_kb("VmHWM");
  const long locked_kb = status_kb("VmLck");
  controller_thread.join();
  daemon.request_stop();
  daemon_thread.join();

  // The first commands of the settle time are start-up, not steady state.
  const auto settle_samples = static_cast<std::size_t>(o.settle_s * 1e6 / kPeriodUs);
  rtt.erase(rtt.begin(), rtt.begin() + static_cast<std::ptrdiff_t>(std::min(settle_samples, rtt.size())));
  out["round_trip"] = percentiles(rtt);
  out["client_scheduling"] = client_fifo ? "SCHED_FIFO" : "SCHED_OTHER";
  out["states_sent"] = stats.states_sent;
  out["commands"] = stats.commands;
  out["commands_on_time"] = stats.commands_on_time;
  out["link_state"] = status.link.state;
  out["window_s"] = std::max(0.1, o.seconds - kEndMargin_s);
  out["exit_code"] = exit_code;
  out["memory"] = {{"rss_start_kb", rss_start_kb},
                   {"rss_end_kb", rss_end_kb},
                   {"rss_peak_kb", hwm_kb},
                   {"locked_kb", locked_kb}};
  Json threads = Json::object();
  for (const auto& [name, after] : faults_after) {
    const auto was = faults_before.find(name);
    const Faults before = was == faults_before.end() ? Faults{} : was->second;
    threads[name] = {{"minor_faults", after.minor - before.minor},
                     {"major_faults", after.major - before.major}};
  }
  for (const std::string& name : kRealtimeThreads) {
    if (!threads.contains(name)) threads[name] = Json::object();
    threads[name]["allocations"] = ThreadAllocationCounter::count(name);
  }
  out["threads"] = threads;
  Json timing = Json::object();
  for (const supervisor::ThreadTiming& t : status.threads) {
    timing[t.name] = {{"cycles", t.cycles},
                      {"wakeup_p99_us", t.wakeup_latency.p99_s * 1e6},
                      {"wakeup_max_us", t.wakeup_latency.max_s * 1e6},
                      {"compute_mean_us", t.compute.mean_s * 1e6},
                      {"compute_p99_us", t.compute.p99_s * 1e6}};
  }
  out["daemon_thread_timing"] = timing;
  // The daemon's share of each round trip, by stage (the link thread's StatePathTiming, docs/performance.md).
  const supervisor::StatePath& path = status.link.path;
  const auto stage = [](const supervisor::DurationStats& d) {
    return Json{{"p50_us", d.p50_s * 1e6}, {"p99_us", d.p99_s * 1e6}, {"mean_us", d.mean_s * 1e6}};
  };
  out["path"] = {
      {"count", path.count},       {"receive", stage(path.receive)}, {"to_control", stage(path.to_control)},
      {"step", stage(path.step)},  {"to_link", stage(path.to_link)}, {"send", stage(path.send)},
      {"total", stage(path.total)}};
  if (!realtime_cpu) out["log"] = log_figures(options.log_path, o.settle_s + o.seconds, 3);
  return out;
}

// The floor: the same datagram sizes, the same rate, the same waiting, nothing but an echo behind it.
Json run_echo(const Options& o, std::size_t state_bytes, std::size_t command_bytes,
              std::size_t expected_samples) {
  udp::UdpSocket server(udp::Address{udp::kLoopback, 0});
  udp::UdpSocket client(udp::Address{udp::kLoopback, 0});
  std::atomic<bool> stop{false};
  rt::ThreadPolicy policy;
  policy.name = "cg-bench-echo";
  policy.priority = kLinkPriority;
  rt::RealtimeThread::StartResult echo = rt::RealtimeThread::start(policy, true, [&] {
    std::array<std::uint8_t, 512> in{};
    std::array<std::uint8_t, 512> reply{};
    while (!stop.load(std::memory_order_relaxed)) {
      if (!server.wait_readable_until((monotonic_us() + 100'000) * 1000)) continue;
      const udp::RecvResult r = server.try_receive(in);
      if (r.status != udp::RecvStatus::datagram) continue;
      std::memcpy(reply.data(), in.data(), 4);  // the sequence number, as the command echoes the state's
      (void)server.send_to(std::span(reply).first(command_bytes), r.from);
    }
  });
  Json out;
  if (echo.report.must_stop) {
    out["error"] = echo.report.message("cg-bench-echo");
    return out;
  }
  out["server_setup_issues"] = echo.report.message();

  std::vector<std::int64_t> rtt;
  rtt.reserve(expected_samples);
  bool client_fifo = false;
  std::thread client_thread([&] {
    client_fifo = set_fifo(kClientPriority);
    std::array<std::uint8_t, 512> state{};
    std::array<std::uint8_t, 512> in{};
    const std::int64_t start = monotonic_us();
    const std::int64_t end = start + static_cast<std::int64_t>((o.settle_s + o.seconds) * 1e6);
    const std::int64_t measure_from = start + static_cast<std::int64_t>(o.settle_s * 1e6);
    std::uint32_t seq = 0;
    std::int64_t next_tick = start;
    std::int64_t sent_us = 0;
    bool awaiting = false;
    for (std::int64_t now = monotonic_us(); now < end; now = monotonic_us()) {
      if (now >= next_tick) {
        ++seq;
        std::memcpy(state.data(), &seq, 4);
        sent_us = monotonic_us();
        awaiting = client.send_to(std::span(state).first(state_bytes), server.local_address()).status ==
                   udp::SendStatus::sent;
        next_tick += kPeriodUs;
      }
      for (;;) {
        const udp::RecvResult r = client.try_receive(in);
        if (r.status == udp::RecvStatus::no_data) break;
        std::uint32_t answered = 0;
        std::memcpy(&answered, in.data(), 4);
        if (r.status == udp::RecvStatus::datagram && awaiting && answered == seq) {
          if (now >= measure_from && rtt.size() < rtt.capacity()) rtt.push_back(now - sent_us);
          awaiting = false;
        }
      }
      client.wait_readable_until(std::min(next_tick, end) * 1000);
    }
  });
  client_thread.join();
  stop = true;
  echo.thread.join();
  out["round_trip"] = percentiles(rtt);
  out["client_scheduling"] = client_fifo ? "SCHED_FIFO" : "SCHED_OTHER";
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  const Options o = parse(argc, argv);
  char pattern[] = "/tmp/cg-bench-XXXXXX";
  const char* made = ::mkdtemp(pattern);
  if (made == nullptr) {
    std::perror("bench_round_trip: mkdtemp");
    return 1;
  }
  const std::string dir = made;
  const auto [state_bytes, command_bytes] = o.egm ? sim::EgmController::datagram_sizes() : datagram_sizes();
  const auto expected = static_cast<std::size_t>((o.settle_s + o.seconds) * 1e6 / kPeriodUs) + 1000;
  Json out{{"protocol", o.egm ? "egm" : "orca"},
           {"seconds", o.seconds},
           {"settle_s", o.settle_s},
           {"state_bytes", state_bytes},
           {"command_bytes", command_bytes}};
  int code = 0;
  try {
    out["daemon"] = run_daemon(o, dir, expected, std::nullopt, "configured");
    out["daemon_any_cpu"] = run_daemon(o, dir, expected, -1, "any-cpu");
    out["echo"] = run_echo(o, state_bytes, command_bytes, expected);
  } catch (const std::exception& e) {
    out["error"] = e.what();
    code = 1;
  }
  std::error_code ignored;
  std::filesystem::remove_all(dir, ignored);
  std::cout << out.dump() << '\n';
  return code;
}
