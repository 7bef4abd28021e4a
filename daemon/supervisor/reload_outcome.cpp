#include "daemon/supervisor/reload_outcome.hpp"

#include <utility>

namespace cellguard::supervisor {

ReloadOutcome ReloadOutcome::applied(std::vector<std::string> changes) {
  ReloadOutcome outcome;
  outcome.kind = Kind::applied;
  outcome.changes = std::move(changes);
  return outcome;
}

ReloadOutcome ReloadOutcome::rejected(std::string reason) {
  ReloadOutcome outcome;
  outcome.kind = Kind::rejected;
  outcome.reason = std::move(reason);
  return outcome;
}

const char* to_string(ReloadOutcome::Kind kind) noexcept {
  return kind == ReloadOutcome::Kind::applied ? "applied" : "rejected";
}

}  // namespace cellguard::supervisor
