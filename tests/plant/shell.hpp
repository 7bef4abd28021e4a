#pragma once
// A shell command's exit code and standard output, for tests that use real clients (curl, mosquitto_sub).

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>

namespace cellguard::plant::test {

struct Shell {
  int exit_code = -1;
  std::string out;
};

inline Shell shell(const std::string& command) {
  Shell r;
  FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) return r;
  std::array<char, 4096> buffer{};
  while (const std::size_t n = std::fread(buffer.data(), 1, buffer.size(), pipe))
    r.out.append(buffer.data(), n);
  const int status = pclose(pipe);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

}  // namespace cellguard::plant::test
