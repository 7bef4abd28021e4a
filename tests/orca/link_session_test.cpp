// Session life cycle: hello, accept / reject, bye, fault and re-arm.

#include <gtest/gtest.h>

#include "link_harness.hpp"

namespace cellguard::orca::test {
namespace {

TEST(OrcaSession, StartsIdle) {
  LinkHarness h;
  EXPECT_EQ(h.link.state(), LinkState::idle);
  EXPECT_EQ(h.link.tick(h.now_us).action, TickAction::none);
  EXPECT_FALSE(h.link.definitions_due(h.now_us));
}

TEST(OrcaSession, HelloIsAcceptedAndAnsweredToItsSource) {
  LinkHarness h;
  const Endpoint ephemeral{kController.address, 41234};
  EXPECT_EQ(h.link.on_session(ephemeral, make_hello(kSession), h.now_us, h.reply),
            RxVerdict::session_accepted);
  EXPECT_EQ(h.link.state(), LinkState::monitoring);
  EXPECT_EQ(h.link.session_id(), kSession);
  EXPECT_EQ(h.link.reply_to(), ephemeral);
  EXPECT_EQ(h.reply.kind, static_cast<int>(SessionKind::accept));
  EXPECT_EQ(h.reply.session_id, kSession);
  EXPECT_EQ(h.reply.protocol_version, kProtocolVersion);
  EXPECT_EQ(h.reply.period_us, kDefaultPeriodUs);
  EXPECT_EQ(h.reply.n_joints, 6);
  EXPECT_TRUE(h.link.definitions_due(h.now_us));
  EXPECT_EQ(h.link.counters().hellos_accepted, 1U);
}

struct RejectCase {
  void (*spoil)(Session&);
  RejectReason reason;
  const char* text;
};

class OrcaSessionReject : public ::testing::TestWithParam<RejectCase> {};

TEST_P(OrcaSessionReject, BadHelloIsRejectedWithAReason) {
  LinkHarness h;
  Session hello = make_hello(kSession);
  GetParam().spoil(hello);
  EXPECT_EQ(h.link.on_session(kController, hello, h.now_us, h.reply), RxVerdict::session_rejected);
  EXPECT_EQ(h.link.state(), LinkState::idle);
  EXPECT_EQ(h.link.last_reject_reason(), GetParam().reason);
  EXPECT_EQ(h.reply.kind, static_cast<int>(SessionKind::reject));
  EXPECT_EQ(h.reply.text.view(), GetParam().text);
  EXPECT_EQ(h.link.counters().hellos_rejected, 1U);
}

INSTANTIATE_TEST_SUITE_P(
    Reasons, OrcaSessionReject,
    ::testing::Values(
        RejectCase{[](Session& s) { s.protocol_version = 2; }, RejectReason::wrong_protocol_version,
                   "wrong protocol_version"},
        RejectCase{[](Session& s) { s.n_joints = 7; }, RejectReason::wrong_joint_count, "wrong n_joints"},
        RejectCase{[](Session& s) { s.period_us = 12000; }, RejectReason::wrong_period, "wrong period_us"},
        RejectCase{[](Session& s) { s.session_id = 0; }, RejectReason::invalid_session_id,
                   "invalid session_id: 0 is reserved"}));

TEST(OrcaSession, RejectedHelloEndsTheRunningSession) {
  LinkHarness h;
  h.hello();
  h.cycles(3);
  Session bad = make_hello(99);
  bad.n_joints = 5;
  EXPECT_EQ(h.link.on_session(kController, bad, h.now_us, h.reply), RxVerdict::session_rejected);
  EXPECT_EQ(h.link.state(), LinkState::idle);
}

TEST(OrcaSession, RepeatedHelloKeepsTheSession) {
  LinkHarness h;
  h.hello();
  h.cycles(10);
  EXPECT_EQ(h.hello(), RxVerdict::session_accepted);
  EXPECT_EQ(h.link.counters().hellos_accepted, 1U);
  EXPECT_EQ(h.link.quality().cycles, 10);
}

TEST(OrcaSession, ByeEndsTheSession) {
  LinkHarness h;
  h.hello();
  h.cycles(2);
  Session bye = make_hello(kSession);
  bye.kind = static_cast<int>(SessionKind::bye);
  EXPECT_EQ(h.link.on_session(kController, bye, h.now_us, h.reply), RxVerdict::session_ended);
  EXPECT_EQ(h.link.state(), LinkState::idle);
  EXPECT_EQ(h.cycle(), CommandOutcome::no_state);  // states of the ended session are not answered
}

TEST(OrcaSession, ByeOfAnotherSessionIsDropped) {
  LinkHarness h;
  h.hello();
  Session bye = make_hello(kSession + 1);
  bye.kind = static_cast<int>(SessionKind::bye);
  EXPECT_EQ(h.link.on_session(kController, bye, h.now_us, h.reply), RxVerdict::dropped_wrong_session);
  EXPECT_EQ(h.link.state(), LinkState::monitoring);
}

TEST(OrcaSession, AcceptFromTheControllerIsMalformed) {
  LinkHarness h;
  h.hello();
  Session accept = make_hello(kSession);
  accept.kind = static_cast<int>(SessionKind::accept);
  EXPECT_EQ(h.link.on_session(kController, accept, h.now_us, h.reply), RxVerdict::dropped_malformed);
  EXPECT_EQ(h.link.counters().malformed, 1U);
}

TEST(OrcaSession, NewSessionClearsAFault) {
  LinkHarness h;
  h.hello();
  for (int i = 0; i < 6; ++i) h.silent_cycle();
  ASSERT_EQ(h.link.state(), LinkState::fault);
  EXPECT_EQ(h.hello(kSession + 1), RxVerdict::session_accepted);
  EXPECT_EQ(h.link.state(), LinkState::monitoring);
  EXPECT_EQ(h.link.fault(), LinkFault::none);
  EXPECT_EQ(h.cycle(), CommandOutcome::hold);
}

TEST(OrcaSession, ExplicitClearReturnsToMonitoringWhenStatesAreFresh) {
  LinkHarness h;
  h.hello();
  h.cycles(2);
  for (int i = 0; i < 3; ++i) h.link.on_malformed(kController);
  ASSERT_EQ(h.link.state(), LinkState::fault);
  EXPECT_EQ(h.link.fault(), LinkFault::bad_datagrams);
  EXPECT_TRUE(h.link.clear_fault(h.now_us));
  EXPECT_EQ(h.link.state(), LinkState::monitoring);
  EXPECT_FALSE(h.link.clear_fault(h.now_us));
}

TEST(OrcaSession, ExplicitClearAfterTimeoutGoesIdle) {
  LinkHarness h;
  h.hello();
  for (int i = 0; i < 6; ++i) h.silent_cycle();
  ASSERT_EQ(h.link.fault(), LinkFault::comm_timeout);
  EXPECT_EQ(to_text(h.link.fault()), "comm timeout");
  EXPECT_TRUE(h.link.clear_fault(h.now_us));
  EXPECT_EQ(h.link.state(), LinkState::idle);
}

}  // namespace
}  // namespace cellguard::orca::test
