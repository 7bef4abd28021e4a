#pragma once
// Where the simulated DAQ gets the robot's joint state from. In the daemon that is the link thread's latest
// robot state (a lock-free hand-off, wrapped later); tests and the offline simulator set it by hand.

#include <cstdint>

#include "control/types.hpp"

namespace cellguard::simdaq {

struct JointState {
  control::JointVector q = control::JointVector::Zero();   // rad
  control::JointVector qd = control::JointVector::Zero();  // rad/s
  std::int64_t timestamp_ns = 0;                           // CLOCK_MONOTONIC time of the measurement
};

class JointStateProvider {
 public:
  virtual ~JointStateProvider() = default;
  // Writes the latest joint state to out and returns true; false while there is none yet. Called from the
  // sensor thread: must be wait-free, allocation-free and must not throw.
  virtual bool latest(JointState& out) const noexcept = 0;
};

// A joint state set by the caller. Not synchronised: set and read it from the same thread (tests, the offline
// closed-loop simulator, which steps the robot and the sensor in turn).
class SettableJointState final : public JointStateProvider {
 public:
  void set(const control::JointVector& q, const control::JointVector& qd,
           std::int64_t timestamp_ns = 0) noexcept;
  // Back to "no joint state yet".
  void clear() noexcept { available_ = false; }

  bool latest(JointState& out) const noexcept override;

 private:
  JointState state_;
  bool available_ = false;
};

}  // namespace cellguard::simdaq
