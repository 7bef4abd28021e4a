#pragma once

#include <stdexcept>
#include <string>
#include <vector>

// Parsing of command-line values shared by the subcommands. Bad input throws UsageError, which the main
// program prints as one line and turns into exit code 2.
namespace cellguard::tools {

class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// "a,b,c" -> {a, b, c}; exactly `count` finite numbers. `what` names the option in messages.
std::vector<double> parse_numbers(const std::string& text, std::size_t count, const std::string& what);

// The whole file as bytes; empty when it cannot be read (callers compare it with a recorded text).
std::string read_text_file(const std::string& path);

}  // namespace cellguard::tools
