#pragma once
// One picture of the cell for the view (docs/view.md): what the daemon's supervisor reads from its
// hand-offs, or what a recorded cycle holds. Plain values, SI units; built and read off the real-time path.
#include <array>
#include <string>
#include <vector>

namespace cellguard::view {

struct ViewSpot {
  int id = 0;
  std::string link;       // the frame that carries the spot
  double volts = 0.0;     // V, NaN when unknown
  double distance_m = 0;  // m, NaN: nothing in range or a fault
  std::string fate;       // person, cell, self, none, fault
  double expected_m = 0;  // m, the range the cell model expects (inf: nothing on the beam)
  std::string status;     // sensing::SpotStatus name
};

// A simulated person's body part as a capsule (the simulator's truth, drawn apart from what was sensed).
struct ViewBody {
  std::array<double, 3> a{};
  std::array<double, 3> b{};
  double radius_m = 0.0;
};

// A recorded log's playback (`cellguard view`).
struct ViewReplay {
  bool active = false;
  bool playing = false;
  double start_s = 0.0;  // the log's first and last cycle times
  double end_s = 0.0;
  double speed = 1.0;
};

struct ViewFrame {
  double time_s = 0.0;        // the cycle's time (the log's t, or the daemon's monotonic time)
  std::array<double, 6> q{};  // rad, measured
  std::string level = "stop";
  std::string phase;
  double cdf_n = 0.0;
  double m = 1.0;
  double f = 1.0;
  std::string override_reason = "none";
  int override_spot = -1;  // spot id, -1: none
  std::string limited;     // why the reference was slowed, empty: it was not
  std::string link_state;
  std::string link_quality;
  double link_success_rate = 0.0;
  std::vector<std::string> faults;
  std::vector<ViewSpot> spots;   // spot table order
  std::vector<ViewBody> people;  // simulated cell only
  ViewReplay replay;
};

}  // namespace cellguard::view
