#pragma once
// `cellguard calibrate --record`: the live voltage of one spot of the running daemon, averaged over a few
// seconds while a target stands at a known distance, appended as a (distance, volts) pair to the CSV that
// `cellguard calibrate --pairs` fits.

#include <ostream>
#include <stdexcept>
#include <string>

namespace cellguard::tools {

class RecordingError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct RecordingRequest {
  std::string socket;
  double timeout_s = 10.0;  // per status request
  int spot = 0;             // the spot table's id
  double seconds = 3.0;     // averaging time
  double sample_period_s = 0.1;
  int min_samples = 10;  // fewer usable samples than this: refused
};

struct RecordedVolts {
  double mean_v = 0.0;
  double stddev_v = 0.0;
  int samples = 0;  // usable (not a fault, finite volts)
  int faults = 0;   // samples at which the spot reported a fault
};

// Polls the daemon's status; throws RecordingError when the spot is not in the daemon's table, the daemon
// cannot be reached, or too few usable samples came (the spot in fault). Progress goes to `progress`.
RecordedVolts record_spot_volts(const RecordingRequest& request, std::ostream& progress);

// Appends "distance,volts" to `path` in the column order of its header, writing the header
// `distance_m,volts` first when the file does not exist or is empty. Throws RecordingError when the file
// has a header naming other columns or cannot be written.
void append_pair(const std::string& path, double distance_m, double volts);

}  // namespace cellguard::tools
