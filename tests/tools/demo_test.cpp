// `cellguard demo` through the real executable: a short real-time run of the fixed-pose scenario (daemon,
// simulated DAQ, simulated IRC5 over loopback), its summary, log and plot; an interrupted run; bad options.
#include <gtest/gtest.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <regex>
#include <string>
#include <vector>

#include "drivers/cyclelog/log_reader.hpp"
#include "tests/support/read_file.hpp"

namespace cellguard::tools {
namespace {

namespace fs = std::filesystem;

// A generous bound on a whole demo run, so that a hang fails the test instead of blocking ctest.
constexpr auto kRunLimit = std::chrono::seconds(60);

struct DemoRun {
  int exit_code = -1;
  std::string out;
  std::string err;
};

// Runs `cellguard ARGS...`, collecting stdout and stderr apart. on_stderr sees stderr as it grows and may
// return a signal to send to the process (once), 0 for none.
DemoRun run_cellguard(const std::vector<std::string>& args,
                      const std::function<int(const std::string&)>& on_stderr = nullptr) {
  const std::string exe = std::string(CELLGUARD_BINARY_DIR) + "/bin/cellguard";
  std::array<int, 2> out_pipe{};
  std::array<int, 2> err_pipe{};
  DemoRun run;
  if (::pipe(out_pipe.data()) != 0 || ::pipe(err_pipe.data()) != 0) return run;
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::dup2(out_pipe[1], STDOUT_FILENO);
    ::dup2(err_pipe[1], STDERR_FILENO);
    ::close(out_pipe[0]);
    ::close(err_pipe[0]);
    std::vector<char*> argv;
    argv.push_back(const_cast<char*>(exe.c_str()));
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(exe.c_str(), argv.data());
    std::_Exit(127);
  }
  ::close(out_pipe[1]);
  ::close(err_pipe[1]);
  std::array<pollfd, 2> fds{pollfd{out_pipe[0], POLLIN, 0}, pollfd{err_pipe[0], POLLIN, 0}};
  const auto deadline = std::chrono::steady_clock::now() + kRunLimit;
  bool signalled = false;
  int open_fds = 2;
  while (open_fds > 0) {
    if (std::chrono::steady_clock::now() > deadline) {
      ::kill(pid, SIGKILL);
      ADD_FAILURE() << "cellguard did not finish within " << kRunLimit.count() << " s";
      break;
    }
    if (::poll(fds.data(), fds.size(), 200) <= 0) continue;
    for (std::size_t i = 0; i < fds.size(); ++i) {
      if (fds[i].fd < 0 || (fds[i].revents & (POLLIN | POLLHUP)) == 0) continue;
      std::array<char, 4096> buffer{};
      const ssize_t n = ::read(fds[i].fd, buffer.data(), buffer.size());
      if (n <= 0) {
        ::close(fds[i].fd);
        fds[i].fd = -1;
        --open_fds;
        continue;
      }
      (i == 0 ? run.out : run.err).append(buffer.data(), static_cast<std::size_t>(n));
      if (i == 1 && on_stderr && !signalled) {
        if (const int signal = on_stderr(run.err); signal != 0) {
          ::kill(pid, signal);
          signalled = true;
        }
      }
    }
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  run.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return run;
}

class TempDir {
 public:
  TempDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    path_ = fs::temp_directory_path() / ("demo_test_" + std::to_string(::getpid()) + "_" + info->name());
    fs::remove_all(path_);
  }
  ~TempDir() { fs::remove_all(path_); }
  std::string str() const { return path_.string(); }
  std::string file(const std::string& name) const { return (path_ / name).string(); }

 private:
  fs::path path_;
};

bool gnuplot_installed() { return std::system("command -v gnuplot >/dev/null 2>&1") == 0; }

std::uint64_t records_in(const std::string& log_path) {
  cyclelog::LogReader reader(log_path);
  while (reader.next() != cyclelog::LogReader::Item::kEnd) {
  }
  return reader.records_read();
}

// Records that carry the simulated cell's truth (all but those before the first scan with a joint state),
// checked on the way: a truth per spot, the region separations' minimum the true minimum separation and an
// approach speed, with a person in the cell.
std::uint64_t records_with_truth(const std::string& log_path) {
  cyclelog::LogReader reader(log_path);
  const auto spots = static_cast<std::size_t>(reader.header().spot_count);
  std::uint64_t with_truth = 0;
  for (cyclelog::LogReader::Item item; (item = reader.next()) != cyclelog::LogReader::Item::kEnd;) {
    if (item != cyclelog::LogReader::Item::kRecord) continue;
    const cyclelog::CycleRecord& r = reader.record();
    if (r.truth.empty()) {
      EXPECT_TRUE(std::isnan(r.min_separation_m)) << "cycle " << r.cycle;
      EXPECT_TRUE(std::isnan(r.approach_speed_mps)) << "cycle " << r.cycle;
      continue;
    }
    EXPECT_EQ(r.truth.size(), spots) << "cycle " << r.cycle;
    EXPECT_EQ(*std::min_element(r.sep_region.begin(), r.sep_region.end()), r.min_separation_m)
        << "cycle " << r.cycle;
    EXPECT_TRUE(std::isfinite(r.approach_speed_mps)) << "cycle " << r.cycle;
    ++with_truth;
  }
  return with_truth;
}

// The number after `prefix` on the summary line that starts with it; -1 when there is none.
long long number_after(const std::string& text, const std::string& prefix) {
  const std::regex pattern("(^|\n)" + prefix + "([0-9]+)");
  std::smatch match;
  if (!std::regex_search(text, match, pattern)) return -1;
  return std::stoll(match[2].str());
}

using cellguard::testing::read_file;

TEST(DemoCommand, RunsTheCellAndSummarisesItsLog) {
  TempDir dir;
  const DemoRun run =
      run_cellguard({"demo", "--scenario", "fixed-pose", "--duration", "4", "--out-dir", dir.str()});
  ASSERT_EQ(run.exit_code, 0) << run.out << run.err;

  // Progress once per second on stderr, the summary on stdout.
  EXPECT_NE(run.err.find("demo    1.0/4.0 s  level "), std::string::npos) << run.err;
  EXPECT_NE(run.err.find("demo    3.0/4.0 s"), std::string::npos) << run.err;
  EXPECT_EQ(run.out.find("demo    1.0/"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("cellguard demo: scenario fixed-pose ("), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("ran 4.0 s in real time"), std::string::npos) << run.out;
  for (const char* level : {"\n  low ", "\n  medium ", "\n  high ", "\n  stop "})
    EXPECT_NE(run.out.find(level), std::string::npos) << level << "\n" << run.out;
  EXPECT_NE(run.out.find("  minimum separation: "), std::string::npos) << run.out;
  EXPECT_EQ(run.out.find("minimum separation: unknown"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("\n  stops by cause: "), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("\n  task progress: "), std::string::npos) << run.out;
  EXPECT_EQ(run.out.find("task progress: unknown (no task clock)"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("\n    near      (< 0.25 m): "), std::string::npos) << run.out;
  for (const char* thread : {"\n  sensor ", "\n  link ", "\n  control ", "\n  recorder "})
    EXPECT_NE(run.out.find(thread), std::string::npos) << thread << "\n" << run.out;

  // The link ran: the controller's commands answered its states, and the link reached commanding.
  EXPECT_NE(run.out.find("link: orca over loopback UDP"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("commanding "), std::string::npos) << run.out;
  const std::regex commands("([0-9]+) commands: ([0-9]+) on time");
  std::smatch match;
  ASSERT_TRUE(std::regex_search(run.out, match, commands)) << run.out;
  const long long answered = std::stoll(match[1].str());
  EXPECT_GT(answered, 500) << "4 s at 250 Hz";  // most of the 1000 periods, whatever the host load
  EXPECT_NE(run.out.find("round trip (state to command): min "), std::string::npos) << run.out;

  // The summary describes the log: every record is either left out as waiting or in the figures.
  const std::string log = dir.file("cellguard-demo.log");
  ASSERT_TRUE(fs::exists(log));
  EXPECT_NE(run.out.find("log: " + log + " ("), std::string::npos) << run.out;
  const std::uint64_t records = records_in(log);
  EXPECT_EQ(number_after(run.out, "recorded: "), static_cast<long long>(records)) << run.out;
  const std::regex figures("\n([0-9]+) cycles, [0-9.]+ s\n");  // the first line of the run's figures
  ASSERT_TRUE(std::regex_search(run.out, match, figures)) << run.out;
  const long long summarised = std::stoll(match[1].str());
  EXPECT_GT(summarised, 0) << run.out;
  EXPECT_LE(summarised, static_cast<long long>(records));
  EXPECT_GT(records, 500u);
  // The simulated DAQ's truth reached the log through the sensor and control threads.
  EXPECT_GT(records_with_truth(log), records / 2);

  // The same summary in the output folder.
  EXPECT_EQ(read_file(dir.file("summary.txt")), run.out);

  // The daemon's log replays bit for bit: its three threads recorded everything the controller read.
  const DemoRun replay = run_cellguard({"replay", log, "--quiet"});
  EXPECT_EQ(replay.exit_code, 0) << replay.out << replay.err;
  EXPECT_NE(replay.out.find(std::to_string(records) + " records, " + std::to_string(records) +
                            " checked, 0 divergent"),
            std::string::npos)
      << replay.out;
  EXPECT_NE(replay.out.find("every checked cycle matched bit for bit"), std::string::npos) << replay.out;

  const std::string png = dir.file("cellguard-demo.png");
  if (gnuplot_installed()) {
    EXPECT_NE(run.out.find("plot: " + png + "\n"), std::string::npos) << run.out;
    const std::string bytes = read_file(png);
    ASSERT_GT(bytes.size(), 8u);
    EXPECT_EQ(bytes.substr(1, 3), "PNG");
  } else {
    EXPECT_NE(run.out.find("plot: not written: gnuplot is not installed"), std::string::npos) << run.out;
  }
  // The control socket is gone after the run.
  EXPECT_FALSE(fs::exists(dir.file("cellguard.sock")));
}

// Over ABB EGM the cell runs the same and the summary has the same lines; the link names the protocol.
TEST(DemoCommand, RunsOverEgmWithTheSameSummary) {
  TempDir dir;
  const DemoRun run = run_cellguard({"demo", "--protocol", "egm", "--scenario", "fixed-pose", "--duration",
                                     "4", "--out-dir", dir.str(), "--no-plot", "--quiet"});
  ASSERT_EQ(run.exit_code, 0) << run.out << run.err;
  for (const char* line : {"ran 4.0 s in real time", "\n  low ", "\n  stop ",
                           "  minimum separation: ", "\n  task progress: ", "\n  link ", "\n  control ",
                           "round trip (state to command): min "}) {
    EXPECT_NE(run.out.find(line), std::string::npos) << line << "\n" << run.out;
  }
  EXPECT_NE(run.out.find("link: egm over loopback UDP"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("commanding "), std::string::npos) << run.out;
  const std::regex commands("([0-9]+) commands: ([0-9]+) on time");
  std::smatch match;
  ASSERT_TRUE(std::regex_search(run.out, match, commands)) << run.out;
  EXPECT_GT(std::stoll(match[2].str()), 500) << "4 s at 250 Hz, answered on time";
  // The log replays bit for bit: the joint speeds the link estimated are recorded inputs.
  const DemoRun replay = run_cellguard({"replay", dir.file("cellguard-demo.log"), "--quiet"});
  EXPECT_EQ(replay.exit_code, 0) << replay.out << replay.err;
  EXPECT_NE(replay.out.find("every checked cycle matched bit for bit"), std::string::npos) << replay.out;

  const DemoRun bad = run_cellguard({"demo", "--protocol", "profinet", "--out-dir", dir.str(), "--quiet"});
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_NE(bad.err.find("--protocol must be orca or egm"), std::string::npos) << bad.err;
}

TEST(DemoCommand, CtrlCStopsTheCellAndStillSummarises) {
  TempDir dir;
  // SIGINT once the first progress line shows that the cell runs.
  const DemoRun run = run_cellguard(
      {"demo", "--scenario", "fixed-pose", "--duration", "30", "--out-dir", dir.str(), "--no-plot"},
      [](const std::string& err) { return err.find("demo    1.0/") != std::string::npos ? SIGINT : 0; });
  EXPECT_EQ(run.exit_code, 130) << run.out << run.err;
  EXPECT_NE(run.out.find("stopped after "), std::string::npos) << run.out;
  EXPECT_NE(run.out.find(" of 30.0 s: "), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("plot: not written (--no-plot)"), std::string::npos) << run.out;
  EXPECT_FALSE(fs::exists(dir.file("cellguard-demo.png")));
  const std::string log = dir.file("cellguard-demo.log");
  ASSERT_TRUE(fs::exists(log));
  EXPECT_EQ(number_after(run.out, "recorded: "), static_cast<long long>(records_in(log))) << run.out;
  EXPECT_FALSE(fs::exists(dir.file("cellguard.sock")));
}

TEST(DemoCommand, UnknownScenarioNamesTheScenariosThereAre) {
  TempDir dir;
  const DemoRun run = run_cellguard({"demo", "--scenario", "no-such-scenario", "--out-dir", dir.str()});
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.err.find("no-such-scenario"), std::string::npos) << run.err;
  EXPECT_NE(run.err.find("pick-and-place"), std::string::npos) << run.err;
  EXPECT_NE(run.err.find("fixed-pose"), std::string::npos) << run.err;
  EXPECT_TRUE(run.out.empty()) << run.out;
  EXPECT_FALSE(fs::exists(dir.file("cellguard-demo.log")));
}

TEST(DemoCommand, RefusesANegativeDuration) {
  const DemoRun run = run_cellguard({"demo", "--duration", "-1"});
  EXPECT_EQ(run.exit_code, 2) << run.err;
  EXPECT_NE(run.err.find("--duration"), std::string::npos) << run.err;
}

}  // namespace
}  // namespace cellguard::tools
