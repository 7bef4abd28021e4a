#pragma once

// Shared by the daemon integration tests: a temporary folder, configuration copies, the daemon and the
// simulated controller on their own threads, a host stall monitor, polling with a guard timeout, the CPU
// time of the daemon's threads and a fake service manager. Every test process ends with its parent
// (tests/support/process_guard.hpp).
#include <dirent.h>
#include <gtest/gtest.h>
#include <pthread.h>
#include <sched.h>
#include <stdlib.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <optional>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "daemon/config/controller_config.hpp"
#include "daemon/config/daemon_config.hpp"
#include "daemon/runtime/daemon.hpp"
#include "daemon/runtime/testing/daemon_test_access.hpp"
#include "tests/support/fake_service_manager.hpp"
#include "tests/support/process_guard.hpp"
#include "tools/sim_controller/simulated_controller.hpp"
#include "tools/simulation/start_pose.hpp"

namespace cellguard::daemon_test {

inline std::string source_path(const std::string& relative) {
  return std::string(CELLGUARD_SOURCE_DIR) + "/" + relative;
}
inline const std::string kConfig = source_path("config/cellguard.yaml");
inline const std::string kScenario = source_path("config/scenarios/pick-and-place.yaml");

// A fresh folder under /tmp (short: a socket path has at most 107 bytes), removed at the end.
class TempDir {
 public:
  TempDir() {
    char pattern[] = "/tmp/cg-dt-XXXXXX";
    const char* made = ::mkdtemp(pattern);
    path_ = made != nullptr ? made : "";
  }
  ~TempDir() {
    std::error_code ignored;
    std::filesystem::remove_all(path_, ignored);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::string& path() const { return path_; }
  std::string file(const std::string& name) const { return path_ + "/" + name; }

 private:
  std::string path_;
};

inline std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

inline void write_text(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::trunc);
  out << text;
}

// The repository's configuration, with its relative file names made absolute so that the copy can live in
// a temporary folder.
inline std::string absolute_config_text() {
  const std::string text = read_text(kConfig);
  static const std::regex relative(R"(^(\s*(urdf|spots|scenario|thresholds):\s+)([^/\s#][^\s#]*))",
                                   std::regex::multiline);
  return std::regex_replace(text, relative, "$1" + source_path("config/") + "$3");
}

// Replaces the first occurrence of `from` (which must exist) in `text`.
inline bool replace_once(std::string& text, const std::string& from, const std::string& to) {
  const std::size_t at = text.find(from);
  if (at == std::string::npos) return false;
  text.replace(at, from.size(), to);
  return true;
}

// The 1-based line of the first occurrence of `needle`.
inline int line_of(const std::string& text, const std::string& needle) {
  const std::size_t at = text.find(needle);
  if (at == std::string::npos) return 0;
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(at), '\n'));
}

// Polls `done` every 5 ms until it holds or `limit` passes (a guard against hanging, not a timing
// assertion). Returns whether it held.
inline bool wait_for(const std::function<bool()>& done, std::chrono::milliseconds limit) {
  const auto end = std::chrono::steady_clock::now() + limit;
  while (!done()) {
    if (std::chrono::steady_clock::now() >= end) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return true;
}

inline std::int64_t monotonic_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return std::int64_t{ts.tv_sec} * 1'000'000'000 + ts.tv_nsec;
}

// SCHED_FIFO at `priority` where allowed.
inline bool try_realtime(int priority = 10) noexcept {
  sched_param p{};
  p.sched_priority = priority;
  return pthread_setschedparam(pthread_self(), SCHED_FIFO, &p) == 0;
}

// A thread sleeping in 1 ms steps records how late it woke: when the host (a shared VM) stalls, even the
// SCHED_FIFO threads stop, and a timing figure says nothing about the daemon. It runs above every daemon
// thread (cg-link 80 by default), so a daemon thread that runs too long is not counted as a host stall.
constexpr int kStallMonitorPriority = 90;
class StallMonitor {
 public:
  StallMonitor()
      : thread_([this] {
          try_realtime(kStallMonitorPriority);
          std::int64_t next = monotonic_ns();
          while (!done_.load()) {
            next += 1'000'000;
            timespec ts{static_cast<time_t>(next / 1'000'000'000), static_cast<long>(next % 1'000'000'000)};
            clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr);
            const std::int64_t late = monotonic_ns() - next;
            if (late > worst_ns_.load()) worst_ns_.store(late);
            if (late > 1'000'000) next = monotonic_ns();
          }
        }) {}
  StallMonitor(const StallMonitor&) = delete;
  StallMonitor& operator=(const StallMonitor&) = delete;
  ~StallMonitor() { stop(); }

  // The longest stall so far, in ms.
  double worst_ms() const { return static_cast<double>(worst_ns_.load()) * 1e-6; }
  double stop() {
    done_ = true;
    if (thread_.joinable()) thread_.join();
    return worst_ms();
  }

 private:
  std::atomic<bool> done_{false};
  std::atomic<std::int64_t> worst_ns_{0};
  std::thread thread_;
};

// A stall this long stops the link by itself: with the default daemon.link.max_late_answers (3), the answers
// to three states in a row are late once the control thread stalls for two periods plus the link's 1.5 ms
// answer deadline, a controlled stop with fault "control answers late". Timing checks of such a run are
// inconclusive (skipped, and counted by tools/run-tests).
constexpr double kInconclusiveStallMs = 2 * 4.0 + 1.5;

// Skips (reported as skipped) when `failed` (a check the test is about to make would fail) and the host
// stalled for `worst_stall_ms` (a stopped StallWitness' figure), long enough to explain it.
#define CG_SKIP_IF_A_STALL_EXPLAINS(failed, worst_stall_ms, what)                                 \
  if ((failed) && (worst_stall_ms) >= ::cellguard::daemon_test::kInconclusiveStallMs) {           \
    GTEST_SKIP() << what << "; the host stalled " << (worst_stall_ms) << " ms: run inconclusive"; \
  }

// Skips (reported as skipped) when the host stalled long enough to explain what the test saw.
#define CG_SKIP_IF_HOST_STALLED(stalls, what) CG_SKIP_IF_A_STALL_EXPLAINS(true, (stalls).worst_ms(), what)

// Waits up to `limit` for `done`; when it does not come, a host stall that explains it skips the test,
// else it fails with `what`. A stall can time the link out, or fault it ("control answers late") so that
// the fault a test waits for never shows.
#define CG_ASSERT_WITHIN(stalls, done, limit, what)       \
  if (!::cellguard::daemon_test::wait_for(done, limit)) { \
    CG_SKIP_IF_HOST_STALLED(stalls, what);                \
    FAIL() << what;                                       \
  }

// Waits for the link to command; a host stall that timed the session out skips the test.
#define CG_ASSERT_COMMANDING(daemon, stalls, limit)                                \
  CG_ASSERT_WITHIN(                                                                \
      stalls, [&] { return (daemon).status().link.state == "commanding"; }, limit, \
      "not commanding: " << (daemon).status().link.state << ", " << (daemon).status().link.fault)

// The task's start pose, so that the controller's approach is short and reachable.
inline orca::JointVector start_pose(const std::string& config = kConfig,
                                    const std::string& scenario = kScenario) {
  const control::ControllerConfig c = config::load_controller_config(config, scenario);
  const sim::StartPoseResult pose = sim::solve_start_pose(c, sim::default_seed());
  orca::JointVector q{};
  for (int i = 0; i < control::kNumJoints; ++i) q[static_cast<std::size_t>(i)] = pose.q[i];
  return q;
}

// What the link of a configuration may do when it brakes on its own (daemon/runtime/link_loop.hpp).
struct LinkLimits {
  double period_s = 0.0;
  orca::JointVector max_acceleration{};  // rad/s^2 per joint
  int max_late_answers = 0;
};

inline LinkLimits link_limits(const std::string& config) {
  const config::DaemonConfig daemon = config::load_daemon_config(config);
  const control::ControllerParams params = config::load_controller_params(config);
  LinkLimits limits;
  limits.period_s = daemon.link.period;
  for (std::size_t j = 0; j < orca::kJoints; ++j) {
    limits.max_acceleration[j] = params.max_acceleration[static_cast<Eigen::Index>(j)];
  }
  limits.max_late_answers = daemon.link.max_late_answers;
  return limits;
}

// CPU time (s) used so far by the threads of this process named `name`, summed; -1 when no thread has
// that name. From each thread's schedstat (nanoseconds on the CPU); where the kernel has none, from stat's
// user + system time, whose clock ticks (10 ms) do not show a thread that ran only a few milliseconds.
inline double thread_cpu_s(const std::string& name) {
  DIR* tasks = ::opendir("/proc/self/task");
  if (tasks == nullptr) return -1.0;
  double total = -1.0;
  const double tick_s = 1.0 / static_cast<double>(::sysconf(_SC_CLK_TCK));
  while (const dirent* entry = ::readdir(tasks)) {
    if (entry->d_name[0] == '.') continue;
    const std::string task = std::string("/proc/self/task/") + entry->d_name;
    std::string comm = read_text(task + "/comm");
    if (!comm.empty() && comm.back() == '\n') comm.pop_back();
    if (comm != name) continue;
    std::istringstream schedstat(read_text(task + "/schedstat"));
    unsigned long long on_cpu_ns = 0;
    if (schedstat >> on_cpu_ns) {
      total = std::max(total, 0.0) + static_cast<double>(on_cpu_ns) * 1e-9;
      continue;
    }
    const std::string stat = read_text(task + "/stat");
    const std::size_t after_name = stat.rfind(')');
    if (after_name == std::string::npos) continue;
    std::istringstream fields(stat.substr(after_name + 2));
    std::string field;
    unsigned long long utime = 0, stime = 0;
    for (int i = 3; i <= 15 && fields >> field; ++i) {  // fields 14 and 15: utime, stime
      if (i == 14) utime = std::stoull(field);
      if (i == 15) stime = std::stoull(field);
    }
    total = std::max(total, 0.0) + static_cast<double>(utime + stime) * tick_s;
  }
  ::closedir(tasks);
  return total;
}

// The share of one CPU that each named thread used over `window` (-1: no such thread).
inline std::vector<double> cpu_shares(const std::vector<std::string>& names,
                                      std::chrono::milliseconds window) {
  std::vector<double> before;
  for (const auto& name : names) before.push_back(thread_cpu_s(name));
  const std::int64_t t0 = monotonic_ns();
  std::this_thread::sleep_for(window);
  const double elapsed_s = static_cast<double>(monotonic_ns() - t0) * 1e-9;
  std::vector<double> shares;
  for (std::size_t i = 0; i < names.size(); ++i) {
    const double after = thread_cpu_s(names[i]);
    shares.push_back(before[i] < 0.0 || after < 0.0 ? -1.0 : (after - before[i]) / elapsed_s);
  }
  return shares;
}

// Runs a command line; its output (standard output and error), and its exit code in `code`.
inline std::string run_command(const std::string& command, int& code) {
  std::string out;
  FILE* pipe = ::popen((command + " 2>&1").c_str(), "r");
  if (pipe == nullptr) {
    code = -1;
    return out;
  }
  char buffer[4096];
  for (std::size_t n = 0; (n = std::fread(buffer, 1, sizeof buffer, pipe)) > 0;) out.append(buffer, n);
  const int status = ::pclose(pipe);
  code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return out;
}

// A daemon of `config` with its socket and log in `dir`, on a port the kernel picks.
inline runtime::DaemonOptions daemon_options(const TempDir& dir, const std::string& config = kConfig) {
  runtime::DaemonOptions o;
  o.config_path = config;
  o.socket_path = dir.file("cg.sock");
  o.log_path = dir.file("run.log");
  o.bind_any_port = true;
  return o;
}

using cellguard::testing::FakeServiceManager;

// runtime::Daemon with run() on its own thread.
class DaemonThread {
 public:
  explicit DaemonThread(const runtime::DaemonOptions& options)
      : daemon_(std::make_unique<runtime::Daemon>(options)), thread_([this] {
          try {
            exit_code_ = daemon_->run();
          } catch (const std::exception& e) {
            ADD_FAILURE() << "run() threw: " << e.what();
          }
        }) {}
  ~DaemonThread() { stop(); }
  DaemonThread(const DaemonThread&) = delete;
  DaemonThread& operator=(const DaemonThread&) = delete;

  runtime::Daemon& daemon() { return *daemon_; }
  bool wait_ready(std::chrono::milliseconds limit = std::chrono::seconds(20)) {
    return wait_for([this] { return daemon_->ready(); }, limit);
  }
  // Ends run() as SIGTERM does; returns its exit code.
  int stop() {
    if (thread_.joinable()) {
      daemon_->request_stop();
      thread_.join();
    }
    return exit_code_;
  }

 private:
  std::unique_ptr<runtime::Daemon> daemon_;
  int exit_code_ = -1;
  std::thread thread_;
};

// The simulated IRC5 on its own thread (SCHED_FIFO where allowed, as a real controller would be).
class ControllerThread {
 public:
  explicit ControllerThread(const sim::ControllerConfig& config)
      : controller_(std::make_unique<sim::SimulatedController>(config)), thread_([this] {
          try_realtime();
          stats_ = controller_->run();
        }) {}
  ~ControllerThread() { stop(); }
  ControllerThread(const ControllerThread&) = delete;
  ControllerThread& operator=(const ControllerThread&) = delete;

  const sim::SimulatedController& controller() const { return *controller_; }
  const sim::ControllerStats& stop() {
    if (thread_.joinable()) {
      controller_->stop();
      thread_.join();
    }
    return stats_;
  }

 private:
  std::unique_ptr<sim::SimulatedController> controller_;
  sim::ControllerStats stats_;
  std::thread thread_;
};

inline sim::ControllerConfig controller_for(std::uint16_t daemon_port, const orca::JointVector& q0,
                                            double duration_s = 60.0) {
  sim::ControllerConfig c;
  c.daemon = udp::Address{udp::kLoopback, daemon_port};
  c.duration_s = duration_s;
  c.q0 = q0;
  return c;
}

}  // namespace cellguard::daemon_test
