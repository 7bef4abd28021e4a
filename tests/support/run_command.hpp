#pragma once

// Runs a command of the build tree (bin/<program>) through the shell and collects its exit code and its
// output (stdout and stderr together), for tests of the command-line contract.
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>

namespace cellguard::testing {

struct CommandResult {
  int exit_code = -1;
  std::string out;
};

// `environment` (e.g. "PATH=/nowhere") is put in front of the command line.
inline CommandResult run_program(const std::string& program, const std::string& args,
                                 const std::string& environment = "") {
  const std::string command =
      environment + " " + std::string(CELLGUARD_BINARY_DIR) + "/bin/" + program + " " + args + " 2>&1";
  CommandResult r;
  FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) return r;
  std::array<char, 4096> buffer{};
  while (const std::size_t n = std::fread(buffer.data(), 1, buffer.size(), pipe))
    r.out.append(buffer.data(), n);
  const int status = pclose(pipe);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

}  // namespace cellguard::testing
