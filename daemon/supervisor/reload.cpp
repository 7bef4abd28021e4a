#include "daemon/supervisor/reload.hpp"

#include <cstdio>
#include <fstream>
#include <iterator>
#include <set>
#include <utility>

#include "daemon/config/yaml_reader.hpp"
#include "daemon/supervisor/yaml_compare.hpp"

namespace cellguard::supervisor {
namespace {

constexpr const char* kNeedsRestart = "; this needs a restart of cellguardd";

std::string read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw config::ConfigError(path + ": cannot be read");
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// FNV-1a, 64 bits: a change detector for the status, not a security measure.
class Fnv1a {
 public:
  void add(const std::string& bytes) {
    for (unsigned char c : bytes) {
      hash_ ^= c;
      hash_ *= 0x100000001b3ULL;
    }
    // A separator, so that moving bytes between files changes the fingerprint.
    hash_ ^= 0xff;
    hash_ *= 0x100000001b3ULL;
  }
  std::uint64_t value() const { return hash_; }

 private:
  std::uint64_t hash_ = 0xcbf29ce484222325ULL;
};

std::uint64_t hash_of(const std::string& bytes) {
  Fnv1a h;
  h.add(bytes);
  return h.value();
}

YAML::Node parse(const std::string& bytes, const std::string& file) {
  try {
    return YAML::Load(bytes);
  } catch (const YAML::Exception& e) {
    throw config::ConfigError(file + ":" + std::to_string(e.mark.line + 1) + ": not valid YAML: " + e.msg);
  }
}

int line_of(const YAML::Node& document, const char* section, const char* key) {
  const YAML::Node& d = document;
  if (!d.IsMap() || !d[section] || !d[section].IsMap() || !d[section][key]) return 0;
  const YAML::Mark mark = d[section][key].Mark();
  return mark.line >= 0 ? mark.line + 1 : 0;
}

}  // namespace

LoadedConfig load_config(const std::string& path) {
  // The documents are read first: should a file change while the configuration loads, the fingerprint
  // and the comparison refer to the older bytes, and the next reload sees the difference.
  const std::string main_bytes = read_bytes(path);
  auto cell = std::make_shared<config::CellConfig>(config::load_cell_config(path));

  LoadedConfig loaded;
  ConfigSource& s = loaded.source;
  s.path = path;
  s.document = parse(main_bytes, path);
  s.spots_path = cell->spots_path;
  const std::string spot_bytes = read_bytes(cell->spots_path);
  s.spot_table = parse(spot_bytes, cell->spots_path);
  s.urdf_path = cell->urdf_path;
  const std::string urdf_bytes = read_bytes(cell->urdf_path);
  s.urdf_hash = hash_of(urdf_bytes);

  Fnv1a fingerprint;
  fingerprint.add(main_bytes);
  fingerprint.add(urdf_bytes);
  fingerprint.add(spot_bytes);
  std::set<std::string> calibrations;
  for (const auto& spot : cell->cell.spots.spots) {
    if (!spot.calibration.empty()) calibrations.insert(spot.calibration);
  }
  for (const std::string& file : calibrations) fingerprint.add(read_bytes(file));
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(fingerprint.value()));
  s.fingerprint = hex;

  loaded.cell = std::move(cell);
  return loaded;
}

ReloadOutcome check_restart_only(const ConfigSource& running, const ConfigSource& candidate,
                                 const RestartPolicy& policy) {
  const auto main = compare_yaml(running.document, candidate.document, policy.main_keys, 1);
  if (!main.empty()) return ReloadOutcome::rejected(describe(main.front(), candidate.path) + kNeedsRestart);

  if (policy.robot_model_contents &&
      (running.urdf_path != candidate.urdf_path || running.urdf_hash != candidate.urdf_hash)) {
    std::string where = candidate.path;
    if (const int line = line_of(candidate.document, "robot", "urdf"); line > 0)
      where += ":" + std::to_string(line);
    const std::string why =
        running.urdf_path != candidate.urdf_path
            ? "the robot model is now '" + candidate.urdf_path + "', was '" + running.urdf_path + "'"
            : "the robot model file '" + candidate.urdf_path + "' changed";
    return ReloadOutcome::rejected(where + ": robot.urdf: " + why + kNeedsRestart);
  }

  const auto spots = compare_yaml(running.spot_table, candidate.spot_table, policy.spot_table_keys, 1);
  if (!spots.empty()) {
    return ReloadOutcome::rejected(describe(spots.front(), candidate.spots_path) + kNeedsRestart);
  }

  std::vector<std::string> changes;
  for (const auto& d : compare_yaml(running.document, candidate.document))
    changes.push_back(d.key + ": " + d.why);
  for (const auto& d : compare_yaml(running.spot_table, candidate.spot_table))
    changes.push_back(candidate.spots_path + ": " + d.key + ": " + d.why);
  if (changes.empty() && running.fingerprint != candidate.fingerprint) {
    changes.push_back("file contents changed (fingerprint " + running.fingerprint + " -> " +
                      candidate.fingerprint + ")");
  }
  return ReloadOutcome::applied(std::move(changes));
}

ReloadAttempt attempt_reload(const LoadedConfig& running, const RestartPolicy& policy,
                             const std::string& path, const CandidateCheck& check) {
  ReloadAttempt attempt;
  LoadedConfig candidate;
  try {
    candidate = load_config(path.empty() ? running.source.path : path);
    if (check) check(candidate);
  } catch (const config::ConfigError& e) {
    attempt.outcome = ReloadOutcome::rejected(e.what());
    return attempt;
  } catch (const std::exception& e) {
    attempt.outcome = ReloadOutcome::rejected((path.empty() ? running.source.path : path) + ": " + e.what());
    return attempt;
  }
  try {
    attempt.outcome = check_restart_only(running.source, candidate.source, policy);
  } catch (const std::exception& e) {
    attempt.outcome = ReloadOutcome::rejected(candidate.source.path + ": cannot be compared: " + e.what());
  }
  if (attempt.outcome.is_applied()) attempt.candidate = std::move(candidate);
  return attempt;
}

}  // namespace cellguard::supervisor
