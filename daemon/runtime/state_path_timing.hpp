#pragma once

// The daemon's share of the path from a robot state to the command that answers it, by stage
// (docs/performance.md, "State to command"). The link thread measures it for every state answered on
// time, from its own timestamps and the two the control thread puts in its answer; it is part of the
// reaction time T_r of every separation distance (docs/safety-case.md). Plain histograms: a value type the
// link thread publishes with its status.
#include "daemon/rt/latency_histogram.hpp"

namespace cellguard::runtime {

struct StatePathTiming {
  rt::LatencyHistogram receive;     // link thread awake on its socket -> state handed to the control thread
  rt::LatencyHistogram to_control;  // handed over -> the control thread running (its wake-up)
  rt::LatencyHistogram step;        // control thread running -> answer published (sensor frame, the step)
  rt::LatencyHistogram to_link;     // answer published -> the link thread running again (its wake-up)
  rt::LatencyHistogram send;        // link thread running -> command sent (link rules, encoding, sendto)
  rt::LatencyHistogram total;       // link thread awake on its socket -> command sent
};

}  // namespace cellguard::runtime
