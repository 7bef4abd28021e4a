#include "daemon/rt/mode_switches.hpp"

#include <gtest/gtest.h>
#include <pthread.h>

#include <atomic>
#include <cerrno>
#include <csignal>
#include <thread>

#include "daemon/handoff/latest_value.hpp"
#include "daemon/rt/realtime_setup.hpp"
#include "daemon/rt/thread_stats.hpp"

// The SIGDEBUG handler's logic on a signal of the test's choosing: Cobalt is not needed to queue a signal
// with the marker and reason it would send.
namespace cellguard::rt {
namespace {

constexpr int kTestSignal = SIGUSR2;

std::atomic<int> previous_handler_calls{0};

void previous_handler(int, siginfo_t*, void*) { previous_handler_calls.fetch_add(1); }

// The test's stand-in for Cobalt's own handler, then ours on top, once for the whole binary.
void install_handlers_once() {
  static const int installed = [] {
    struct sigaction action {};
    action.sa_sigaction = previous_handler;
    action.sa_flags = SA_SIGINFO;
    sigemptyset(&action.sa_mask);
    if (sigaction(kTestSignal, &action, nullptr) != 0) return errno;
    return install_mode_switch_handler(kTestSignal);
  }();
  ASSERT_EQ(installed, 0);
}

// Queues the signal to the calling thread; it is handled before pthread_sigqueue returns.
void send_to_this_thread(std::uint32_t code) {
  sigval value{};
  value.sival_int = static_cast<int>(code);
  ASSERT_EQ(pthread_sigqueue(pthread_self(), kTestSignal, value), 0);
}

std::uint32_t cobalt_code(ModeSwitchReason reason) {
  return kSigdebugMarker | static_cast<std::uint32_t>(reason);
}

TEST(ModeSwitches, HandlerCountsTheSwitchesOfTheThreadThatRegisteredItsCounter) {
  install_handlers_once();
  ModeSwitchCounter counter;
  ModeSwitchCounter other_thread_counter;
  const int previous_before = previous_handler_calls.load();
  std::thread([&] {
    count_mode_switches_of_this_thread(&counter);
    send_to_this_thread(cobalt_code(ModeSwitchReason::syscall));
    send_to_this_thread(cobalt_code(ModeSwitchReason::syscall));
    send_to_this_thread(cobalt_code(ModeSwitchReason::fault));
  }).join();
  std::thread([&] {
    count_mode_switches_of_this_thread(&other_thread_counter);
    send_to_this_thread(cobalt_code(ModeSwitchReason::signal));
  }).join();
  EXPECT_EQ(counter.switches.load(), 3U);
  EXPECT_EQ(counter.last_reason.load(), static_cast<int>(ModeSwitchReason::fault));
  EXPECT_EQ(other_thread_counter.switches.load(), 1U);
  EXPECT_EQ(other_thread_counter.last_reason.load(), static_cast<int>(ModeSwitchReason::signal));
  EXPECT_EQ(previous_handler_calls.load(), previous_before) << "switches are not forwarded";
}

TEST(ModeSwitches, OtherNotificationsAndForeignSignalsGoToThePreviousHandler) {
  install_handlers_once();
  ModeSwitchCounter counter;
  const int previous_before = previous_handler_calls.load();
  std::thread([&] {
    count_mode_switches_of_this_thread(&counter);
    send_to_this_thread(kSigdebugMarker | 5U);  // SIGDEBUG_NOMLOCK: Cobalt's handler reports it
    send_to_this_thread(kSigdebugMarker | 6U);  // SIGDEBUG_WATCHDOG
    send_to_this_thread(static_cast<std::uint32_t>(ModeSwitchReason::syscall));  // no marker: not Cobalt's
  }).join();
  EXPECT_EQ(counter.switches.load(), 0U);
  EXPECT_EQ(previous_handler_calls.load(), previous_before + 3);
}

TEST(ModeSwitches, ASwitchOfAThreadWithoutCounterIsDroppedNotFatal) {
  install_handlers_once();
  const int previous_before = previous_handler_calls.load();
  std::thread([] {
    count_mode_switches_of_this_thread(nullptr);
    send_to_this_thread(cobalt_code(ModeSwitchReason::syscall));
  }).join();
  EXPECT_EQ(previous_handler_calls.load(), previous_before);
}

TEST(ModeSwitches, TheHandlerIsInstalledForOneSignalOnly) {
  install_handlers_once();
  EXPECT_EQ(install_mode_switch_handler(kTestSignal), 0);
  EXPECT_EQ(install_mode_switch_handler(SIGUSR1), EBUSY);
}

TEST(ModeSwitches, RealtimeThreadRegistersThePolicysCounterBeforeItsBody) {
  install_handlers_once();
  ModeSwitchCounter counter;
  ThreadPolicy policy;
  policy.name = "cg-switch-test";
  policy.mode_switches = &counter;
  auto started = RealtimeThread::start(policy, true, [] {
    send_to_this_thread(cobalt_code(ModeSwitchReason::syscall));
    send_to_this_thread(cobalt_code(ModeSwitchReason::signal));
  });
  ASSERT_TRUE(started.thread.joinable()) << started.report.message();
  started.thread.join();
  EXPECT_EQ(counter.switches.load(), 2U);
  EXPECT_EQ(counter.last_reason.load(), static_cast<int>(ModeSwitchReason::signal));
}

TEST(ModeSwitches, PublishedStatisticsCarryTheCount) {
  handoff::LatestValue<ThreadStats> out;
  ThreadStatsRecorder recorder(out, 2);
  recorder.mode_switch_counter().switches.fetch_add(4);
  recorder.mode_switch_counter().last_reason.store(static_cast<int>(ModeSwitchReason::syscall));
  recorder.record_cycle(1'000, 10, 20);
  EXPECT_FALSE(out.read().valid()) << "nothing published before publish_every cycles";
  recorder.record_cycle(2'000, 10, 20);
  EXPECT_EQ(out.read().value.mode_switches, 4U);
  EXPECT_EQ(out.read().value.last_mode_switch, ModeSwitchReason::syscall);
  recorder.mode_switch_counter().switches.fetch_add(1);
  recorder.publish(3'000);
  EXPECT_EQ(out.read().value.mode_switches, 5U);
}

// This binary is not a Cobalt application, in a POSIX and in a Xenomai build alike.
TEST(ModeSwitches, AProcessThatIsNotACobaltApplicationCountsNothingAndSaysSo) {
  EXPECT_FALSE(mode_switches_counted());
  EXPECT_STREQ(realtime_platform_name(), "posix");
  EXPECT_EQ(prepare_mode_switch_counting(), 0);
  EXPECT_EQ(warn_on_mode_switches_of_this_thread(), 0);
  EXPECT_EQ(mode_switches_text(ThreadStats{}), "n/a (posix)");
  EXPECT_NE(format_thread_stats("link", ThreadStats{}).find("mode switches n/a (posix)"), std::string::npos);
}

TEST(ModeSwitches, ReasonsHaveNames) {
  EXPECT_STREQ(to_string(ModeSwitchReason::syscall), "syscall");
  EXPECT_STREQ(to_string(ModeSwitchReason::signal), "signal");
  EXPECT_STREQ(to_string(ModeSwitchReason::fault), "fault");
  EXPECT_STREQ(to_string(ModeSwitchReason::none), "none");
}

}  // namespace
}  // namespace cellguard::rt
