#pragma once

// How this binary was built; recorded in logs and printed by `cellguard --version`.
namespace cellguard {

struct BuildInfo {
  const char* version;
  const char* git_commit;
  const char* compiler;
  const char* build_type;
  const char* cxx_flags;
};

const BuildInfo& build_info();

}  // namespace cellguard
