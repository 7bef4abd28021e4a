// The cellguardd executable as systemd runs it: READY=1 and STOPPING=1 on NOTIFY_SOCKET, `cellguard status`
// and `cellguard reload` over its control socket, a clean exit on SIGTERM, and exit code 2 with file, line
// and key for a bad configuration. Slow: about 4 s.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <nlohmann/json.hpp>
#include <vector>

#include "drivers/cyclelog/log_reader.hpp"
#include "tests/daemon/daemon_test_support.hpp"

extern char** environ;

namespace cellguard::daemon_test {
namespace {

using namespace std::chrono_literals;

const std::string kDaemon = std::string(CELLGUARD_BINARY_DIR) + "/bin/cellguardd";
const std::string kCli = std::string(CELLGUARD_BINARY_DIR) + "/bin/cellguard";

// A datagram socket standing in for systemd's notification socket.
class NotifySocket {
 public:
  explicit NotifySocket(const std::string& path) : path_(path) {
    fd_ = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    sockaddr_un a{};
    a.sun_family = AF_UNIX;
    std::strncpy(a.sun_path, path.c_str(), sizeof a.sun_path - 1);
    bound_ = ::bind(fd_, reinterpret_cast<const sockaddr*>(&a), sizeof a) == 0;
  }
  ~NotifySocket() { ::close(fd_); }
  NotifySocket(const NotifySocket&) = delete;
  NotifySocket& operator=(const NotifySocket&) = delete;
  bool bound() const { return bound_; }

  // Collects messages until one contains `line` (true) or `limit` passes (false).
  bool wait_for_line(const std::string& line, std::chrono::milliseconds limit) {
    const auto end = std::chrono::steady_clock::now() + limit;
    for (;;) {
      for (const std::string& m : messages_) {
        if (("\n" + m + "\n").find("\n" + line + "\n") != std::string::npos) return true;
      }
      const auto left =
          std::chrono::duration_cast<std::chrono::milliseconds>(end - std::chrono::steady_clock::now());
      if (left.count() <= 0) return false;
      pollfd p{fd_, POLLIN, 0};
      if (::poll(&p, 1, static_cast<int>(left.count())) <= 0) continue;
      char buffer[4096];
      const ssize_t n = ::recv(fd_, buffer, sizeof buffer, 0);
      if (n > 0) messages_.emplace_back(buffer, static_cast<std::size_t>(n));
    }
  }
  const std::vector<std::string>& messages() const { return messages_; }

 private:
  std::string path_;
  int fd_ = -1;
  bool bound_ = false;
  std::vector<std::string> messages_;
};

// A child process with stdout and stderr in a file.
class Child {
  static constexpr const char* kSetpriv = "/usr/bin/setpriv";

 public:
  Child(const std::vector<std::string>& args, const std::string& output, const std::string& notify_socket) {
    // Through setpriv (util-linux) where it exists: the child gets SIGKILL when this test process ends,
    // however it ends, instead of running on as a daemon.
    std::vector<std::string> command;
    if (::access(kSetpriv, X_OK) == 0) command = {kSetpriv, "--pdeathsig", "KILL", "--"};
    command.insert(command.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (const std::string& a : command) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    std::vector<std::string> env_text;
    for (char** e = environ; *e != nullptr; ++e) {
      const std::string entry = *e;
      if (entry.rfind("NOTIFY_SOCKET=", 0) == 0 || entry.rfind("WATCHDOG_", 0) == 0 ||
          entry.rfind("JOURNAL_STREAM=", 0) == 0)
        continue;
      env_text.push_back(entry);
    }
    if (!notify_socket.empty()) env_text.push_back("NOTIFY_SOCKET=" + notify_socket);
    std::vector<char*> envp;
    for (std::string& e : env_text) envp.push_back(e.data());
    envp.push_back(nullptr);

    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 1, output.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_adddup2(&actions, 1, 2);
    posix_spawnattr_t attributes;
    posix_spawnattr_init(&attributes);
    sigset_t none;
    sigemptyset(&none);
    posix_spawnattr_setsigmask(&attributes, &none);
    posix_spawnattr_setflags(&attributes, POSIX_SPAWN_SETSIGMASK);
    if (posix_spawn(&pid_, argv[0], &actions, &attributes, argv.data(), envp.data()) != 0) pid_ = -1;
    posix_spawn_file_actions_destroy(&actions);
    posix_spawnattr_destroy(&attributes);
  }
  ~Child() {
    if (pid_ > 0 && !exited_) {
      ::kill(pid_, SIGKILL);
      (void)wait(10s);
    }
  }
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;

  pid_t pid() const { return pid_; }
  // The exit code, or nullopt when it did not exit within `limit` (or died of a signal: -signal).
  std::optional<int> wait(std::chrono::milliseconds limit) {
    const auto end = std::chrono::steady_clock::now() + limit;
    for (;;) {
      int status = 0;
      const pid_t r = ::waitpid(pid_, &status, WNOHANG);
      if (r == pid_) {
        exited_ = true;
        return WIFEXITED(status) ? WEXITSTATUS(status) : -WTERMSIG(status);
      }
      if (r < 0 || std::chrono::steady_clock::now() >= end) return std::nullopt;
      std::this_thread::sleep_for(5ms);
    }
  }

 private:
  pid_t pid_ = -1;
  bool exited_ = false;
};

// The link's bound address from the daemon's "running: ..." line: "127.0.0.1:<port>".
std::uint16_t port_from(const std::string& output) {
  static const std::regex link(R"(link 127\.0\.0\.1:(\d+))");
  std::smatch m;
  if (!std::regex_search(output, m, link)) return 0;
  return static_cast<std::uint16_t>(std::stoi(m[1]));
}

// In a CELLGUARD_RT=xenomai build cellguardd is a Cobalt application: it starts only on a Cobalt kernel.
class CellguarddProcessTest : public ::testing::Test {
 protected:
  void SetUp() override {
#if defined(CELLGUARD_DAEMON_IS_COBALT_APPLICATION)
    if (::access("/proc/xenomai", F_OK) != 0) {
      GTEST_SKIP() << "cellguardd is a Cobalt application and this kernel has no Cobalt core";
    }
#endif
  }
};

TEST_F(CellguarddProcessTest, NotifiesAnswersReloadsAndStopsCleanlyOnSigterm) {
  TempDir dir;
  const std::string notify_path = dir.file("notify");
  NotifySocket notify(notify_path);
  ASSERT_TRUE(notify.bound());
  const std::string config = dir.file("cellguard.yaml");
  write_text(config, absolute_config_text());
  const std::string socket = dir.file("cg.sock");
  const std::string log = dir.file("run.log");
  const std::string output = dir.file("cellguardd.out");

  Child daemon({kDaemon, "--config", config, "--socket", socket, "--log", log, "--port", "0"}, output,
               notify_path);
  ASSERT_GT(daemon.pid(), 0);
  ASSERT_TRUE(notify.wait_for_line("READY=1", 20s)) << read_text(output);
  // The "running:" line, which names the bound port, follows READY=1.
  std::uint16_t port = 0;
  ASSERT_TRUE(wait_for([&] { return (port = port_from(read_text(output))) != 0; }, 5s)) << read_text(output);
  ControllerThread controller(controller_for(port, start_pose(config)));

  int code = -1;
  bool commanding = false;
  nlohmann::json status;
  ASSERT_TRUE(wait_for(
      [&] {
        const std::string text = run_command(kCli + " status --json --socket " + socket, code);
        if (code != 0) return false;
        status = nlohmann::json::parse(text, nullptr, false);
        commanding = !status.is_discarded() && status["link"]["state"] == "commanding";
        return commanding;
      },
      5s))
      << "exit code " << code << ": " << status.dump();
  EXPECT_EQ(status["state"], "running");
  EXPECT_EQ(status["pid"], daemon.pid());

  const std::string reload = run_command(kCli + " reload --socket " + socket, code);
  EXPECT_EQ(code, 0) << reload;
  EXPECT_EQ(reload.rfind("applied", 0), 0u) << reload;

  controller.stop();
  ASSERT_EQ(::kill(daemon.pid(), SIGTERM), 0);
  const std::optional<int> exit_code = daemon.wait(10s);
  ASSERT_TRUE(exit_code.has_value()) << "cellguardd did not stop within 10 s of SIGTERM";
  EXPECT_EQ(*exit_code, 0) << read_text(output);
  EXPECT_TRUE(notify.wait_for_line("STOPPING=1", 1s));
  EXPECT_NE(read_text(output).find("control:"), std::string::npos) << "no statistics at the end";

  cyclelog::LogReader reader(log);
  EXPECT_EQ(reader.header().spot_count, 22);
  while (reader.next() != cyclelog::LogReader::Item::kEnd) {
  }
  EXPECT_FALSE(reader.truncated()) << reader.valid_bytes() << " of " << reader.file_bytes() << " bytes whole";
  EXPECT_GT(reader.records_read(), 0u);
  EXPECT_EQ(reader.valid_bytes(), reader.file_bytes());
}

// A cellguardd that is expected to refuse to start: its exit code (empty when it still ran after 20 s)
// and what it printed.
struct Refusal {
  std::optional<int> exit_code;
  std::string message;
};

Refusal run_to_refusal(const std::vector<std::string>& args, const std::string& output) {
  Child daemon(args, output, "");
  EXPECT_GT(daemon.pid(), 0);
  Refusal r;
  if (daemon.pid() > 0) r.exit_code = daemon.wait(20s);
  r.message = read_text(output);
  return r;
}

TEST_F(CellguarddProcessTest, BadConfigurationExitsWithCode2NamingFileLineAndKey) {
  TempDir dir;
  std::string text = absolute_config_text();
  ASSERT_TRUE(replace_once(text, "max_bad_in_a_row: 3", "max_bad_in_row: 3"));
  const std::string config = dir.file("bad.yaml");
  write_text(config, text);
  const Refusal r = run_to_refusal(
      {kDaemon, "--config", config, "--socket", dir.file("cg.sock"), "--log", dir.file("run.log")},
      dir.file("cellguardd.out"));
  ASSERT_TRUE(r.exit_code.has_value());
  EXPECT_EQ(*r.exit_code, 2);
  const std::string& message = r.message;
  const std::string where = config + ":" + std::to_string(line_of(text, "max_bad_in_row:")) + ":";
  EXPECT_NE(message.find(where), std::string::npos) << message;
  EXPECT_NE(message.find("max_bad_in_row"), std::string::npos) << message;
  EXPECT_FALSE(std::filesystem::exists(dir.file("cg.sock"))) << "a control socket without a daemon";
}

// The shipped cell-PC configuration, as the service starts it, on a machine without the board: it gets as
// far as the DAQ (its task comes from daemon.task, not from the simulator) and exits 4 naming the device.
TEST_F(CellguarddProcessTest, TheCellPcConfigurationWithoutTheBoardExitsFourNamingTheDevice) {
  if (std::filesystem::exists("/dev/comedi0"))
    GTEST_SKIP() << "/dev/comedi0 exists: this machine has a board";
  TempDir dir;
  const Refusal r = run_to_refusal({kDaemon, "--config", source_path("config/cell-pc.yaml"), "--socket",
                                    dir.file("cg.sock"), "--log", dir.file("run.log")},
                                   dir.file("cellguardd.out"));
  const std::string& message = r.message;
  ASSERT_TRUE(r.exit_code.has_value()) << message;
  EXPECT_EQ(*r.exit_code, 4) << message;
  EXPECT_NE(message.find("cannot open /dev/comedi0"), std::string::npos) << message;
  EXPECT_EQ(std::count(message.begin(), message.end(), '\n'), 1) << "one line, nothing else:\n" << message;
}

// With the board, the i-th channel scanned is read as the i-th spot: a wiring list that disagrees with the
// spot table's channels is a configuration error (exit 2, naming the spot), before the device is opened.
TEST_F(CellguarddProcessTest, ChannelsOutOfTheSpotTablesOrderAreRefused) {
  TempDir dir;
  std::string text = read_text(source_path("config/cell-pc.yaml"));
  // The file's relative paths (robots/..., spots/..., ...) made absolute: the copy lives elsewhere.
  for (const std::string folder : {"robots/", "spots/", "scenarios/", "thresholds/"}) {
    const std::string absolute = source_path("config/" + folder);
    std::size_t at = 0;
    while ((at = text.find(": " + folder, at)) != std::string::npos) {
      text.replace(at + 2, folder.size(), absolute);
      at += absolute.size();
    }
  }
  ASSERT_TRUE(replace_once(text, "channels: [0, 1, 2,", "channels: [0, 2, 1,"));
  const std::string config = dir.file("cell-pc.yaml");
  write_text(config, text);
  const Refusal r = run_to_refusal(
      {kDaemon, "--config", config, "--socket", dir.file("cg.sock"), "--log", dir.file("run.log")},
      dir.file("cellguardd.out"));
  ASSERT_TRUE(r.exit_code.has_value()) << r.message;
  EXPECT_EQ(*r.exit_code, 2) << r.message;
  EXPECT_NE(
      r.message.find("spot 2 (position 2 of the spot table): daemon.daq.channels: position 2 scans channel 2 "
                     "of /dev/comedi0, but the spot is wired to channel 1 of /dev/comedi0"),
      std::string::npos)
      << r.message;
}

// --log and --socket name files in folders that exist: a missing folder is refused (exit 4, naming it)
// instead of being created.
TEST_F(CellguarddProcessTest, AMissingFolderForLogOrSocketIsRefusedNotCreated) {
  TempDir dir;
  const std::string missing = dir.file("no-such-folder");
  for (const bool log : {true, false}) {
    const Refusal r = run_to_refusal(
        {kDaemon, "--config", kConfig, "--socket", log ? dir.file("cg.sock") : missing + "/cg.sock", "--log",
         log ? missing + "/run.log" : dir.file("run.log"), "--port", "0"},
        dir.file(log ? "log.out" : "socket.out"));
    const std::string& message = r.message;
    ASSERT_TRUE(r.exit_code.has_value()) << message;
    EXPECT_EQ(*r.exit_code, 4) << message;
    EXPECT_NE(message.find(std::string(log ? "--log " : "--socket ") + missing), std::string::npos)
        << message;
    EXPECT_NE(message.find("the folder " + missing + " does not exist"), std::string::npos) << message;
    EXPECT_FALSE(std::filesystem::exists(missing)) << "the folder was created";
  }
}

}  // namespace
}  // namespace cellguard::daemon_test
