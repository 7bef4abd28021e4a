#pragma once

// The real-time threads' clock is the one the DAQ sources pace themselves with (drivers/daq): a small
// interface over CLOCK_MONOTONIC, so that the pacing and the loop bodies are testable with a fake clock that
// moves only when the test says so.
#include "drivers/daq/monotonic_clock.hpp"

namespace cellguard::rt {

using MonotonicClock = daq::MonotonicClock;
using SystemMonotonicClock = daq::SystemMonotonicClock;
using daq::system_monotonic_clock;

}  // namespace cellguard::rt
