#pragma once

#include <stdexcept>

namespace cellguard::cyclelog {

// Set-up failures (a file that cannot be opened, is not a cellguard log, or has an unknown format
// version). The message names the file and says what is wrong, in one line.
class LogError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace cellguard::cyclelog
