#pragma once

// Runs a command of the build tree (bin/<program>), or any command line, through the shell and collects its
// exit code and its output, for tests of the command-line contract and of real clients (curl, ...).
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>

namespace cellguard::testing {

struct CommandResult {
  int exit_code = -1;
  std::string out;
};

// Any shell command line: its exit code and its standard output (add 2>&1 for stderr too).
inline CommandResult run_shell(const std::string& command) {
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

// `environment` (e.g. "PATH=/nowhere") is put in front of the command line.
inline CommandResult run_program(const std::string& program, const std::string& args,
                                 const std::string& environment = "") {
  return run_shell(environment + " " + std::string(CELLGUARD_BINARY_DIR) + "/bin/" + program + " " + args +
                   " 2>&1");
}

// The command-line tool of the build tree: `cellguard <args>`, stdout and stderr together.
inline CommandResult run_cellguard(const std::string& args) { return run_program("cellguard", args); }

}  // namespace cellguard::testing
