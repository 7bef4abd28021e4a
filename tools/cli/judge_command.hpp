#pragma once
// `cellguard judge LOG [--json] [--config FILE]`: the ISO/TS 15066 oracle (tools/safety/,
// docs/safety-case.md) over a recorded cycle log: coverage, SSM, contacts with verdicts, lunges, stops
// clearing late, progress and presence-limited time. Also the JSON form of a safety case that `cellguard
// replay --json` shares.

#include <nlohmann/json.hpp>

namespace CLI {
class App;
}

namespace cellguard::safety {
struct SafetyCase;
}

namespace cellguard::tools {

// Registers the subcommand on app. A missing, unreadable or foreign log or configuration: one line, exit 2.
void add_judge_command(CLI::App& app);

// The safety case as `cellguard judge --json` prints it (docs/safety-case.md, "cellguard judge"): figures
// that need the simulator's truth are null without it.
nlohmann::json safety_case_json(const safety::SafetyCase& figures);

}  // namespace cellguard::tools
