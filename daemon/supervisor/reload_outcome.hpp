#pragma once

#include <string>
#include <vector>

// The answer to a reload request (SIGHUP or `cellguard reload`).
namespace cellguard::supervisor {

struct ReloadOutcome {
  enum class Kind { applied, rejected };

  Kind kind = Kind::rejected;
  std::string reason;                // rejected: "file:line: key: why"; the running configuration stays
  std::vector<std::string> changes;  // applied: what differs from the running configuration (key: what)

  static ReloadOutcome applied(std::vector<std::string> changes = {});
  static ReloadOutcome rejected(std::string reason);
  bool is_applied() const { return kind == Kind::applied; }
};

const char* to_string(ReloadOutcome::Kind kind) noexcept;

}  // namespace cellguard::supervisor
