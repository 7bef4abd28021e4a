// The control step's time per cycle as a distribution, and the cycle log's bytes per record, as the spot
// table and the number of detecting spots grow. Unlike bench_controller (medians of Google Benchmark
// repetitions) every single SafetyController::step is timed, so that the tail (p99, p99.99, max) is seen:
// what a 4 ms period has to absorb.
//
// The configuration is config/cellguard.yaml with the pick-and-place scenario, the robot at the task's
// start pose and moving. A table of N spots takes the first N of the configured table; above its size, the
// extra spots are copies of the table's spots turned by 0.5 rad about their mounting's x axis, so that they
// look elsewhere. Detecting spots read 0.30-0.40 m, the others nothing in range. The log bytes are those of
// cyclelog::LogWriter writing the records that cyclelog::fill_record makes of these cycles. The scale part
// also times the shipped tables of config/spots/ (22, 32, 48 and 64 spots) with every spot detecting.
//
//   bench_scale --cycles 100000 --scale-cycles 20000 [--part step|scale|all]
//
// The timing runs as the daemon's control thread does where the system allows it: memory locked, SCHED_FIFO
// at the control thread's priority, on one CPU (--cpu), so that ordinary work on the machine does not
// preempt it; the scheduling it got is part of the output.
//
// Prints one JSON object on stdout; tools/bench turns it into table rows.
#include <sched.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "control/safety_controller.hpp"
#include "daemon/config/cell_config.hpp"
#include "daemon/config/controller_config.hpp"
#include "daemon/rt/realtime_setup.hpp"
#include "drivers/cyclelog/cycle_record_fill.hpp"
#include "drivers/cyclelog/log_writer.hpp"
#include "tools/simulation/start_pose.hpp"

namespace {

using namespace cellguard;
using Json = nlohmann::json;

const std::string kSource = CELLGUARD_SOURCE_DIR;
const std::string kConfig = kSource + "/config/cellguard.yaml";
const std::string kScenario = kSource + "/config/scenarios/pick-and-place.yaml";
constexpr double kPeriodS = 0.004;
// 22: the simulated cell's table; 32: one board wired differentially; 64: one board single-ended; 128: two
// boards (control::kMaxSpots).
constexpr std::array<int, 8> kTableSizes{10, 20, 22, 32, 40, 48, 64, 128};
constexpr std::array<const char*, 4> kShippedTables{"irb140-22.yaml", "irb140-32-plan.yaml",
                                                    "irb140-48-plan.yaml", "irb140-64-plan.yaml"};
constexpr int kLogRecords = 2000;
constexpr int kControlPriority = 75;  // daemon.threads.control.priority of config/cellguard.yaml

std::int64_t now_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return std::int64_t{ts.tv_sec} * 1'000'000'000 + ts.tv_nsec;
}

control::ControllerConfig config_with_spots(const control::ControllerConfig& base, int spots) {
  control::ControllerConfig c = base;
  const std::vector<control::Spot> table = base.cell.spots.spots;
  c.cell.spots.spots.clear();
  for (int i = 0; i < spots; ++i) {
    control::Spot spot = table[static_cast<std::size_t>(i) % table.size()];
    if (i >= static_cast<int>(table.size())) {
      spot.id = 1000 + i;
      spot.channel = i % 64;
      spot.device = i / 64;
      spot.frame_to_spot =
          spot.frame_to_spot * control::Transform(Eigen::AngleAxisd(0.5, control::Vector3::UnitX()));
    }
    c.cell.spots.spots.push_back(spot);
  }
  return c;
}

struct Case {
  control::ControllerConfig config;
  control::CycleInput input;
  control::ControllerState state;
};

Case make_case(const control::ControllerConfig& config, const control::JointVector& q0, int detecting) {
  Case c;
  c.config = config;
  control::CycleInput& in = c.input;
  in.q = q0;
  in.qd << 0.3, -0.2, 0.25, 0.4, -0.3, 0.5;
  in.robot_state_fresh = true;
  in.spot_count = static_cast<int>(config.cell.spots.spots.size());
  for (int i = 0; i < in.spot_count; ++i) {
    in.spots[static_cast<std::size_t>(i)] =
        i < detecting
            ? control::SpotDistance{control::ReadingKind::kValid, 0.30 + 0.1 * i / in.spot_count, 0.01}
            : control::SpotDistance{control::ReadingKind::kNothingInRange, 1.2, 0.01};
  }
  control::SafetyController::reset(c.state, q0);
  control::SafetyController controller;
  control::CycleOutput out;
  for (int k = 0; k < 50; ++k) {  // past start-up, into the normal path
    in.time_s = kPeriodS * k;
    controller.step(c.config, in, c.state, out);
  }
  return c;
}

// Exact order statistics of the per-call times, in us.
Json distribution(std::vector<std::int64_t> ns) {
  std::sort(ns.begin(), ns.end());
  const auto at = [&](double q) {
    const auto rank = static_cast<std::size_t>(std::ceil(q * static_cast<double>(ns.size())));
    return static_cast<double>(ns[std::clamp<std::size_t>(rank, 1, ns.size()) - 1]) / 1000.0;
  };
  return {{"cycles", ns.size()},
          {"median_us", at(0.5)},
          {"p99_us", at(0.99)},
          {"p99.99_us", at(0.9999)},
          {"max_us", static_cast<double>(ns.back()) / 1000.0}};
}

// Each call steps the same cycle from the same state (copied outside the timed part), advancing time.
Json time_steps(const Case& c, int cycles, control::CycleOutput& out) {
  control::SafetyController controller;
  control::CycleInput in = c.input;
  std::vector<std::int64_t> ns(static_cast<std::size_t>(cycles));
  control::ControllerState state;
  for (int k = 0; k < cycles; ++k) {
    state = c.state;
    in.time_s = c.input.time_s + kPeriodS * k;
    const std::int64_t t0 = now_ns();
    controller.step(c.config, in, state, out);
    ns[static_cast<std::size_t>(k)] = now_ns() - t0;
  }
  Json d = distribution(std::move(ns));
  d["detected"] = out.detected_points;
  d["level"] = control::to_string(out.level);
  return d;
}

// Bytes per cycle record with this table, from the file LogWriter writes.
double log_bytes_per_record(const Case& c, const control::CycleOutput& out, const std::string& dir) {
  const std::size_t spots = c.config.cell.spots.spots.size();
  std::vector<std::uint8_t> buffer(std::max<std::size_t>(cyclelog::LogWriter::min_buffer_bytes(), 1 << 16));
  cyclelog::LogWriter writer(buffer);
  cyclelog::LogHeader header;
  header.spot_count = static_cast<std::int32_t>(spots);
  const std::string path = dir + "/scale-" + std::to_string(spots) + ".cglog";
  writer.open(path, header);
  writer.flush();
  const auto header_bytes = std::filesystem::file_size(path);
  std::vector<std::uint16_t> counts(spots, 2048);
  sensing::SensingFrame frame;
  frame.spot_count = spots;
  for (std::size_t i = 0; i < spots; ++i) {
    frame.spots[i].status = i < static_cast<std::size_t>(out.detected_points)
                                ? sensing::SpotStatus::kValid
                                : sensing::SpotStatus::kNothingInRange;
    frame.spots[i].distance_m = c.input.spots[i].distance;
    frame.spots[i].volts = 1.1;
  }
  cyclelog::CycleRecord record;
  for (int k = 0; k < kLogRecords; ++k) {
    cyclelog::RawInputs raw;
    raw.cycle = k;
    raw.counts = counts;
    raw.robot_seq = k;
    raw.compute_ns = 40'000 + k;
    raw.wakeup_latency_ns = 50'000 + k;
    cyclelog::fill_record(raw, c.input, out, frame, record);
    writer.write(record);
  }
  writer.close();
  const auto bytes = std::filesystem::file_size(path) - header_bytes;
  return static_cast<double>(bytes) / kLogRecords;
}

}  // namespace

int main(int argc, char** argv) {
  int cycles = 100000;
  int scale_cycles = 20000;
  std::string part = "all";
  int cpu = -1;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string arg = argv[i];
    if (arg == "--cycles") {
      cycles = std::atoi(argv[i + 1]);
    } else if (arg == "--scale-cycles") {
      scale_cycles = std::atoi(argv[i + 1]);
    } else if (arg == "--part") {
      part = argv[i + 1];
    } else if (arg == "--cpu") {
      cpu = std::atoi(argv[i + 1]);
    } else {
      std::fprintf(stderr,
                   "usage: bench_scale [--cycles N] [--scale-cycles N] [--part step|scale|all] [--cpu N]\n");
      return 2;
    }
  }
  if (argc % 2 == 0 || cycles <= 0 || scale_cycles <= 0 ||
      (part != "step" && part != "scale" && part != "all")) {
    std::fprintf(stderr,
                 "bench_scale: --cycles and --scale-cycles take a positive count, --part step|scale|all\n");
    return 2;
  }
  char pattern[] = "/tmp/cg-scale-XXXXXX";
  const char* made = ::mkdtemp(pattern);
  if (made == nullptr) return 1;
  const std::string dir = made;

  rt::SetupReport setup = rt::lock_memory(true);
  rt::ThreadPolicy policy;
  policy.name = "cg-bench-step";
  policy.priority = kControlPriority;
  if (cpu >= 0) policy.cpus = {cpu};
  setup.merge(rt::apply_to_current_thread(policy, true));
  if (setup.must_stop) {
    std::fprintf(stderr, "bench_scale: %s", setup.message().c_str());
    return 1;
  }

  const control::ControllerConfig base = config::load_controller_config(kConfig, kScenario);
  const control::JointVector q0 = sim::solve_start_pose(base, sim::default_seed()).q;
  Json out{{"max_spots", control::kMaxSpots},
           {"scheduling", sched_getscheduler(0) == SCHED_FIFO ? "SCHED_FIFO" : "SCHED_OTHER"},
           {"priority", kControlPriority},
           {"cpu", cpu},
           {"setup_issues", setup.message()},
           {"step", Json::array()},
           {"scale", Json::array()},
           {"tables", Json::array()}};

  // The figures the period has to absorb: the 20-spot table with 0, 5 and 20 spots detecting.
  const control::ControllerConfig table20 = config_with_spots(base, 20);
  for (const int detecting : {0, 5, 20}) {
    if (part == "scale") break;
    control::CycleOutput result;
    Json row = time_steps(make_case(table20, q0, detecting), cycles, result);
    row["spots"] = 20;
    row["detecting"] = detecting;
    out["step"].push_back(row);
  }

  // Growth with the table: nothing, half and all of it detecting; and the log record.
  for (const int spots : kTableSizes) {
    if (part == "step") break;
    if (spots > control::kMaxSpots) {
      out["scale"].push_back({{"spots", spots}, {"supported", false}});
      continue;
    }
    const control::ControllerConfig table = config_with_spots(base, spots);
    for (const int detecting : {0, spots / 2, spots}) {
      const Case c = make_case(table, q0, detecting);
      control::CycleOutput result;
      Json row = time_steps(c, scale_cycles, result);
      row["spots"] = spots;
      row["detecting"] = detecting;
      row["supported"] = true;
      row["log_bytes_per_record"] = log_bytes_per_record(c, result, dir);
      out["scale"].push_back(row);
    }
  }
  // The shipped tables of config/spots/, every spot detecting: where real mountings put the beams.
  for (const char* name : kShippedTables) {
    if (part == "step") break;
    control::ControllerConfig table = base;
    table.cell.spots = config::read_spot_table(kSource + "/config/spots/" + name, base.cell.robot);
    const int spots = static_cast<int>(table.cell.spots.spots.size());
    const Case c = make_case(table, q0, spots);
    control::CycleOutput result;
    Json row = time_steps(c, scale_cycles, result);
    row["spots"] = spots;
    row["detecting"] = spots;
    row["table"] = name;
    row["supported"] = true;
    row["log_bytes_per_record"] = log_bytes_per_record(c, result, dir);
    out["tables"].push_back(row);
  }
  std::error_code ignored;
  std::filesystem::remove_all(dir, ignored);
  std::cout << out.dump() << '\n';
  return 0;
}
