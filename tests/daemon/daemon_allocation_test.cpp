// No heap allocation in the daemon's real-time threads after start-up (daemon/README.md): the daemon
// runs with the simulated IRC5, and after it has settled every allocation is counted by thread name.
// Slow: about 4 s each, with and without the view serving four clients.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <thread>

#include "tests/daemon/daemon_test_support.hpp"
#include "tests/support/thread_allocation_counter.hpp"

namespace cellguard::daemon_test {
namespace {

using namespace std::chrono_literals;
using cellguard::testing::ThreadAllocationCounter;

std::atomic<int*> sink{nullptr};

TEST(DaemonAllocationTest, CounterSeesAThreadByItsName) {
  ThreadAllocationCounter::arm({"cg-probe", "cg-quiet"});
  std::thread probe([] {
    pthread_setname_np(pthread_self(), "cg-probe");
    for (int i = 0; i < 3; ++i) {
      int* p = new int(i);
      sink.store(p);  // escapes, so the allocation cannot be elided
      delete sink.exchange(nullptr);
    }
  });
  probe.join();
  ThreadAllocationCounter::disarm();
  EXPECT_GE(ThreadAllocationCounter::count("cg-probe"), 3);
  EXPECT_EQ(ThreadAllocationCounter::count("cg-quiet"), 0);
  EXPECT_EQ(ThreadAllocationCounter::count("unwatched"), -1);
}

// A client of the view (docs/view.md) by hand: the WebSocket upgrade, one subscription to every channel,
// then everything it is sent read and dropped on a thread of its own.
class ViewClient {
 public:
  explicit ViewClient(std::uint16_t port) {
    fd_ = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(port);
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (::connect(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) return;
    const std::string upgrade =
        "GET / HTTP/1.1\r\nHost: 127.0.0.1\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
        "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n"
        "Sec-WebSocket-Protocol: foxglove.websocket.v1\r\n\r\n";
    (void)::send(fd_, upgrade.data(), upgrade.size(), MSG_NOSIGNAL);
    std::string answer;
    char c = 0;
    while (answer.find("\r\n\r\n") == std::string::npos && ::recv(fd_, &c, 1, 0) == 1) answer += c;
    accepted_ = answer.rfind("HTTP/1.1 101", 0) == 0;
    // A masked text frame (mask 0: the payload as it is).
    const std::string subscribe =
        R"({"op":"subscribe","subscriptions":[{"id":1,"channelId":1},{"id":2,"channelId":2},)"
        R"({"id":3,"channelId":3}]})";
    std::string frame{'\x81', static_cast<char>(0x80 | subscribe.size()), 0, 0, 0, 0};
    frame += subscribe;
    (void)::send(fd_, frame.data(), frame.size(), MSG_NOSIGNAL);
    reader_ = std::thread([this] {
      char buffer[65536];
      for (ssize_t n; (n = ::recv(fd_, buffer, sizeof buffer, 0)) > 0;)
        received_ += static_cast<std::uint64_t>(n);
    });
  }
  ~ViewClient() {
    ::shutdown(fd_, SHUT_RDWR);
    if (reader_.joinable()) reader_.join();
    ::close(fd_);
  }
  ViewClient(const ViewClient&) = delete;
  ViewClient& operator=(const ViewClient&) = delete;
  bool accepted() const { return accepted_; }
  std::uint64_t received() const { return received_.load(); }

 private:
  int fd_ = -1;
  bool accepted_ = false;
  std::atomic<std::uint64_t> received_{0};
  std::thread reader_;
};

// Runs the daemon on `config_path` with the simulated IRC5 (and four view clients when `view`) and counts
// the real-time threads' allocations.
void check_steady_operation(const std::string& config_path, bool view) {
  TempDir dir;
  runtime::DaemonOptions o = daemon_options(dir, config_path);
  o.view = view;
  DaemonThread d(o);
  ASSERT_TRUE(d.wait_ready());
  StallMonitor stalls;
  ControllerThread controller(controller_for(d.daemon().bound_port(), start_pose()));
  CG_ASSERT_COMMANDING(d.daemon(), stalls, 3s);
  std::vector<std::unique_ptr<ViewClient>> clients;
  if (view) {
    const std::string url = d.daemon().view_url();
    const auto port = static_cast<std::uint16_t>(std::stoi(url.substr(url.rfind(':') + 1)));
    for (int i = 0; i < 4; ++i) clients.push_back(std::make_unique<ViewClient>(port));
  }
  std::this_thread::sleep_for(1s);
  std::uint64_t view_bytes_before = 0;
  for (const auto& c : clients) view_bytes_before += c->received();

  // A count of 0 proves nothing for a thread that is not there (or was renamed): each watched thread
  // must run, by its name and using CPU, while the counter is armed.
  const std::vector<std::string> watched{"cg-sensor", "cg-link", "cg-control"};
  std::vector<double> cpu_before;
  for (const auto& name : watched) cpu_before.push_back(thread_cpu_s(name));
  ThreadAllocationCounter::arm({"cg-sensor", "cg-link", "cg-control"});
  // The supervisor keeps working meanwhile: status as `cellguard status` asks for it, and a reload, whose
  // new configuration snapshot the control thread picks up at a cycle boundary without allocating.
  bool reloaded = false;
  for (int i = 0; i < 20; ++i) {
    (void)d.daemon().status();
    if (i == 5) reloaded = d.daemon().reload().is_applied();
    std::this_thread::sleep_for(100ms);
  }
  std::vector<double> cpu_after;
  for (const auto& name : watched) cpu_after.push_back(thread_cpu_s(name));
  ThreadAllocationCounter::disarm();
  std::uint64_t view_bytes = 0;
  for (const auto& c : clients) {
    EXPECT_TRUE(c->accepted());
    view_bytes += c->received();
  }
  view_bytes -= view_bytes_before;
  clients.clear();
  const std::string summary = ThreadAllocationCounter::summary();
  const auto status = d.daemon().status();
  controller.stop();
  EXPECT_EQ(d.stop(), 0);

  std::cout << "allocations in 2 s of steady operation" << (view ? " with the view's four clients" : "")
            << ": " << summary << '\n';
  if (view) {
    std::cout << "the view sent its clients " << view_bytes << " bytes meanwhile\n";
    EXPECT_GT(view_bytes, 100'000U) << "the view's clients got no frames: nothing was measured";
  }
  // This test is about allocations: when the link left commanding (a host stall, or the reload in the
  // window: see the note of daemon/README.md "Known timing exposure"), the fault paths ran while counted
  // and must not allocate either. Whether the run stays commanding is checked by the runtime tests.
  if (status.link.state != "commanding") {
    std::cout << "note: the link left commanding (" << status.link.fault << "); host stalled up to "
              << stalls.worst_ms() << " ms; the fault paths were counted too\n";
  }
  EXPECT_TRUE(reloaded);
  for (std::size_t i = 0; i < watched.size(); ++i) {
    EXPECT_GE(cpu_before[i], 0.0) << "no thread named " << watched[i];
    EXPECT_GT(cpu_after[i], cpu_before[i]) << watched[i] << " did not run while counted";
  }
  EXPECT_EQ(ThreadAllocationCounter::count("cg-sensor"), 0) << summary;
  EXPECT_EQ(ThreadAllocationCounter::count("cg-link"), 0) << summary;
  EXPECT_EQ(ThreadAllocationCounter::count("cg-control"), 0) << summary;
}

TEST(DaemonAllocationTest, RealTimeThreadsDoNotAllocateInSteadyOperation) {
  check_steady_operation(kConfig, false);
}

// The view reads the same hand-offs as the status, from its own thread: nothing changes for the
// real-time threads while it serves four clients at 25 Hz.
TEST(DaemonAllocationTest, RealTimeThreadsDoNotAllocateWhileTheViewServesFourClients) {
  check_steady_operation(kConfig, true);
}

// The same with a 64-spot table (one board read single-ended): every per-spot array is sized at compile
// time, so the larger table changes the work per cycle, not the allocations.
TEST(DaemonAllocationTest, RealTimeThreadsDoNotAllocateWith64Spots) {
  TempDir dir;
  std::string text = absolute_config_text();
  ASSERT_TRUE(replace_once(text, source_path("config/spots/irb140-22.yaml"),
                           source_path("config/spots/irb140-64-plan.yaml")));
  const std::string config = dir.file("cellguard-64.yaml");
  write_text(config, text);
  check_steady_operation(config, false);
}

}  // namespace
}  // namespace cellguard::daemon_test
