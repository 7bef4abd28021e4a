#pragma once
// Test helper: the voltage a Sharp spot puts on its wire as the DAQ sees it at 250 Hz. The sensor measures
// every update_period_s and holds its output in between; the DAQ adds a little noise.

#include <cstdint>

namespace cellguard::sensing::testing {

// Deterministic noise source (a fixed LCG), so that tests do not depend on a library's random engine.
class Lcg {
 public:
  explicit Lcg(std::uint32_t seed) : state_(seed) {}
  // Uniform in [-1, 1).
  double next() {
    state_ = state_ * 1664525u + 1013904223u;
    return static_cast<double>(state_ >> 8) / static_cast<double>(1u << 23) - 1.0;
  }

 private:
  std::uint32_t state_;
};

class SharpSignal {
 public:
  SharpSignal(double update_period_s, double noise_v, std::uint32_t seed, double first_update_s)
      : update_period_s_(update_period_s), noise_v_(noise_v), noise_(seed), next_update_s_(first_update_s) {}

  // The sensor's next measurement will output target_v.
  void set_target(double target_v) { target_v_ = target_v; }

  // The sample at time_s (called with increasing times, one DAQ period apart).
  double sample(double time_s) {
    if (time_s >= next_update_s_) {
      held_v_ = target_v_;
      next_update_s_ += update_period_s_;
    }
    return held_v_ + noise_v_ * noise_.next();
  }

 private:
  double update_period_s_;
  double noise_v_;
  Lcg noise_;
  double next_update_s_;
  double target_v_ = 1.0;
  double held_v_ = 1.0;
};

}  // namespace cellguard::sensing::testing
