#pragma once
// Measured (distance, voltage) pairs for `cellguard calibrate`, as CSV.

#include <istream>
#include <stdexcept>
#include <string>
#include <vector>

namespace cellguard::sensing {

struct MeasuredPair {
  double distance_m = 0.0;
  double volts = 0.0;
  int line = 0;  // line in the source file, for messages
};

// A refused pairs file. what() reads "<file>:<line>: <why>".
class PairsFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Reads "distance_m,volts" rows. Blank lines and lines starting with '#' are skipped. The first other line
// must be the header naming the two columns, `distance_m,volts` or `volts,distance_m`: the columns are read
// in that order (both hold plausible numbers either way round). Values must be finite, distance in (0, 3] m,
// volts in (0, 5.5] V. Throws PairsFileError naming source_name and the line.
std::vector<MeasuredPair> parse_pairs_csv(std::istream& in, const std::string& source_name);

// The same, with what the file says about itself: whether it has its header yet (an empty file has none)
// and the header's column order, for a writer that appends to it (`cellguard calibrate --record`).
struct PairsCsv {
  std::vector<MeasuredPair> pairs;
  bool has_header = false;
  bool volts_first = false;
};
PairsCsv read_pairs_csv(std::istream& in, const std::string& source_name);

}  // namespace cellguard::sensing
