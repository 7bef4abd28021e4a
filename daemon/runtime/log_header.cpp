#include "daemon/runtime/log_header.hpp"

#include <chrono>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "control/build_info.hpp"

namespace cellguard::runtime {
namespace {

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot be read");
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

template <std::size_t Capacity>
void assign(labcomm::BoundedString<Capacity>& field, const std::string& value, const char* what) {
  if (!field.assign(value)) {
    throw std::runtime_error(std::string(what) + " is " + std::to_string(value.size()) +
                             " bytes, more than the log header holds (" + std::to_string(Capacity) + ")");
  }
}

// Build strings are informative: cut rather than refuse.
template <std::size_t Capacity>
void assign_cut(labcomm::BoundedString<Capacity>& field, std::string_view value) {
  (void)field.assign(value.substr(0, Capacity));
}

// The configuration and scenario files, verbatim (a header's or a reload's).
template <class Sample>
void assign_files(Sample& sample, const LogHeaderSources& sources) {
  assign(sample.config_path, sources.config_path, "the configuration path");
  assign(sample.config_text, read_text(sources.config_path), sources.config_path.c_str());
  if (!sources.scenario_path.empty()) {
    assign(sample.scenario_path, sources.scenario_path, "the scenario path");
    assign(sample.scenario_text, read_text(sources.scenario_path), sources.scenario_path.c_str());
  }
}

}  // namespace

std::unique_ptr<cyclelog::LogHeader> make_log_header(const control::ControllerConfig& config,
                                                     const LogHeaderSources& sources) {
  auto header = std::make_unique<cyclelog::LogHeader>();
  header->source = static_cast<std::uint8_t>(sources.source);
  header->start_unix_ns = sources.wall_clock ? std::chrono::duration_cast<std::chrono::nanoseconds>(
                                                   std::chrono::system_clock::now().time_since_epoch())
                                                   .count()
                                             : 0;
  header->start_time_s = sources.start_time_s;
  header->period_s = config.params.period_s;
  const auto& spots = config.cell.spots.spots;
  header->spot_count = static_cast<std::int32_t>(spots.size());
  for (const control::Spot& spot : spots) (void)header->spot_ids.push_back(spot.id);
  header->seed = static_cast<std::int64_t>(sources.seed);
  header->delta_th = config.params.delta_th;
  header->epsilon = config.params.epsilon;
  header->delta_th_f = config.params.delta_th_f;
  header->epsilon_f = config.params.epsilon_f;

  const BuildInfo& build = build_info();
  assign_cut(header->build_version, build.version);
  assign_cut(header->build_commit, build.git_commit);
  assign_cut(header->build_compiler, build.compiler);
  assign_cut(header->build_type, build.build_type);
  assign_cut(header->build_flags, build.cxx_flags);

  assign_files(*header, sources);
  return header;
}

std::unique_ptr<cyclelog::ConfigSnapshot> make_config_snapshot(std::int64_t config_version, double t_s,
                                                               const LogHeaderSources& sources) {
  auto snapshot = std::make_unique<cyclelog::ConfigSnapshot>();
  snapshot->config_version = config_version;
  snapshot->t_s = t_s;
  assign_files(*snapshot, sources);
  return snapshot;
}

}  // namespace cellguard::runtime
