// No heap allocation in the daemon's real-time threads after start-up (daemon/README.md): the daemon
// runs with the simulated IRC5, and after it has settled every allocation is counted by thread name.
// Slow: about 4 s.
#include <gtest/gtest.h>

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

// Runs the daemon on `config_path` with the simulated IRC5 and counts the real-time threads' allocations.
void expect_no_allocation_in_steady_operation(const std::string& config_path) {
  TempDir dir;
  runtime::DaemonOptions o;
  o.config_path = config_path;
  o.socket_path = dir.file("cg.sock");
  o.log_path = dir.file("run.log");
  o.bind_any_port = true;
  DaemonThread d(o);
  ASSERT_TRUE(d.wait_ready());
  StallMonitor stalls;
  ControllerThread controller(controller_for(d.daemon().bound_port(), start_pose()));
  CG_ASSERT_COMMANDING(d.daemon(), stalls, 3s);
  std::this_thread::sleep_for(1s);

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
  const std::string summary = ThreadAllocationCounter::summary();
  const auto status = d.daemon().status();
  controller.stop();
  EXPECT_EQ(d.stop(), 0);

  std::cout << "allocations in 2 s of steady operation: " << summary << '\n';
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
  expect_no_allocation_in_steady_operation(kConfig);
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
  expect_no_allocation_in_steady_operation(config);
}

}  // namespace
}  // namespace cellguard::daemon_test
