#pragma once
// The samples of a cellguard cycle log (docs/log-format.md): one log_header at the start of every file,
// then one cycle_record per control cycle and an event whenever something noteworthy happens. Field order
// and types are the file format: change them only by the versioning rule of docs/log-format.md.
// Units are SI (m, s, rad); nanoseconds where the name says _ns.

#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <string_view>
#include <type_traits>

#include "drivers/labcomm/types.hpp"

namespace cellguard::cyclelog {

inline constexpr std::string_view kFormatName = "cellguard.cyclelog";
inline constexpr std::int32_t kFormatVersion = 6;
// The oldest version this build still reads (a version-1 record lacks spot_sigma_m, a version-2 record the
// simulator's truth and limit_reasons, a version-3 record what the control thread did to the controller
// outside its step, a version-4 record forced_spots_high, a version-5 record truth_separation_m; see
// docs/log-format.md).
inline constexpr std::int32_t kOldestReadVersion = 1;

inline constexpr std::size_t kMaxSpots = 128;  // control::kMaxSpots (the wire format has no bound)
inline constexpr std::size_t kJoints = 6;
inline constexpr std::size_t kConfigTextCapacity = 64 * 1024;
inline constexpr std::size_t kPathCapacity = 1024;
inline constexpr std::size_t kBuildFieldCapacity = 512;
inline constexpr std::size_t kEventTextCapacity = 120;

using Joints = std::array<double, kJoints>;
using Vector3 = std::array<double, 3>;
template <class T>
using PerSpot = labcomm::BoundedVector<T, kMaxSpots>;
// Six joint values, or none (empty).
using JointsOrNone = labcomm::BoundedVector<double, kJoints>;

// log_header.source.
enum class LogSource : std::uint8_t {
  kSimulate = 0,  // the simulated cell (`cellguard demo`, tests)
  kDaemon = 1,    // cellguardd on the cell PC
};

// event.kind. Codes are part of the format: never renumber, only add.
enum class EventKind : std::int32_t {
  kSessionStart = 1,    // recording started (text: what was started)
  kSessionEnd = 2,      // recording stopped cleanly
  kOverrideBegin = 3,   // value: control::OverrideReason code, spot: the spot or -1
  kOverrideEnd = 4,     // value: the reason that ended
  kReloadApplied = 5,   // text: the configuration file
  kReloadRejected = 6,  // text: the error message
  kRecordsDropped = 7,  // value: records lost since the last such event (ring full or write error)
  kNote = 8,            // free text
};

// The first sample of every file. A rotated file repeats it with file_index incremented.
struct LogHeader {
  static constexpr std::string_view labcomm_name = "log_header";

  // These two fields stay first in every version, so that any reader can name the version it meets.
  labcomm::BoundedString<32> format;  // kFormatName
  std::int32_t format_version = kFormatVersion;

  std::uint8_t source = 0;         // LogSource
  std::int32_t file_index = 0;     // 0 for the first file of a recording, +1 per rotation
  std::int64_t start_unix_ns = 0;  // wall clock (UTC) at the start of the recording
  double start_time_s = 0.0;       // the cycle clock (cycle_record.t_s) at that moment
  double period_s = 0.004;         // nominal control period
  std::int32_t spot_count = 0;     // spots in the table: the length of every per-spot array
  PerSpot<std::int32_t> spot_ids;  // id of each spot in table order (may be empty)
  std::int64_t seed = 0;           // simulation seed (0 for real runs)
  // Task-release thresholds of the controller configuration (eq. 19, 21); NaN when the writer does not know.
  double delta_th = std::numeric_limits<double>::quiet_NaN();
  double epsilon = std::numeric_limits<double>::quiet_NaN();
  double delta_th_f = std::numeric_limits<double>::quiet_NaN();
  double epsilon_f = std::numeric_limits<double>::quiet_NaN();

  labcomm::BoundedString<kBuildFieldCapacity> build_version;
  labcomm::BoundedString<kBuildFieldCapacity> build_commit;
  labcomm::BoundedString<kBuildFieldCapacity> build_compiler;
  labcomm::BoundedString<kBuildFieldCapacity> build_type;
  labcomm::BoundedString<kBuildFieldCapacity> build_flags;

  labcomm::BoundedString<kPathCapacity> config_path;
  labcomm::BoundedString<kConfigTextCapacity> config_text;  // the configuration file, verbatim
  labcomm::BoundedString<kPathCapacity> scenario_path;
  labcomm::BoundedString<kConfigTextCapacity> scenario_text;  // the scenario file; empty for real runs

  template <class Visitor, class Self>
  static constexpr void labcomm_fields(Visitor& visit, Self& self) {
    visit("format", self.format);
    visit("format_version", self.format_version);
    visit("source", self.source);
    visit("file_index", self.file_index);
    visit("start_unix_ns", self.start_unix_ns);
    visit("start_time_s", self.start_time_s);
    visit("period_s", self.period_s);
    visit("spot_count", self.spot_count);
    visit("spot_ids", self.spot_ids);
    visit("seed", self.seed);
    visit("delta_th", self.delta_th);
    visit("epsilon", self.epsilon);
    visit("delta_th_f", self.delta_th_f);
    visit("epsilon_f", self.epsilon_f);
    visit("build_version", self.build_version);
    visit("build_commit", self.build_commit);
    visit("build_compiler", self.build_compiler);
    visit("build_type", self.build_type);
    visit("build_flags", self.build_flags);
    visit("config_path", self.config_path);
    visit("config_text", self.config_text);
    visit("scenario_path", self.scenario_path);
    visit("scenario_text", self.scenario_text);
  }
};

// One control cycle: the raw inputs (enough to replay the cycle) and the outputs (to compare a replay with,
// and to export and plot). Fixed size, no heap: copied by value through the recorder's ring.
struct CycleRecord {
  static constexpr std::string_view labcomm_name = "cycle_record";

  std::int64_t cycle = 0;  // cycle counter since the start of the recording (gaps: dropped records)
  double t_s = 0.0;        // control::CycleInput::time_s

  // Sensor scan (sensing::SensingFrame and the DAQ's raw codes).
  std::int64_t scan_number = 0;
  double scan_time_s = 0.0;
  double sensor_age_s = 0.0;          // CycleInput::sensor_age_s
  PerSpot<std::int16_t> counts;       // raw 12-bit ADC codes (0..4095); empty when not known
  PerSpot<float> volts;               // filtered (median of 3) voltage, V; NaN when unknown
  PerSpot<double> distance_m;         // SpotReading::distance_m (NaN for faults)
  PerSpot<std::uint8_t> spot_status;  // sensing::SpotStatus
  PerSpot<std::uint8_t> spot_reason;  // sensing::SpotReason
  PerSpot<std::uint8_t> spot_kind;    // control::ReadingKind, as the controller received it
  PerSpot<double> spot_input_m;       // control::SpotDistance::distance, as the controller received it
  PerSpot<double> spot_sigma_m;       // control::SpotDistance::sigma (version 2 on; empty in version 1)

  // Robot state (measured).
  std::int64_t robot_seq = 0;
  double robot_time_s = 0.0;  // the robot controller's time stamp of the state
  std::int32_t robot_status = 0;
  bool robot_fresh = false;
  double robot_age_s = 0.0;
  Joints q{};   // rad
  Joints qd{};  // rad/s
  std::int32_t consecutive_overruns = 0;
  // What the control thread did to the controller outside its step (version 4 on): the configuration
  // snapshot the step ran with (1: the one loaded at start, +1 per applied reload; 0 when not known), a
  // reset at the measured pose before the step (a new session of the link), and the reference the link
  // sent on its own (it braked: the answer was late or said hold, or the link was in a controlled stop),
  // which the step continued from (empty when it did not).
  std::int64_t config_version = 0;
  bool controller_reset = false;
  JointsOrNone link_q_ref;   // rad
  JointsOrNone link_qd_ref;  // rad/s

  // Outputs (control::CycleOutput).
  Joints q_ref{};   // rad
  Joints qd_ref{};  // rad/s
  bool hold = false;
  double cdf_n = 0.0;
  std::int32_t cdf_n_spot = -1;
  double m = 1.0;
  double f = 1.0;
  std::uint8_t level = 0;  // control::DangerLevel
  std::int32_t detected_points = 0;
  PerSpot<std::uint8_t> fate;  // control::PointFate per spot
  Joints qd_evasion{};         // rad/s, eq. (16)
  std::uint8_t phase = 0;      // control::TaskPhase
  double task_time_s = 0.0;
  Vector3 e_pos{};                   // m
  Vector3 e_ori{};                   // rad (rotation vector)
  Vector3 x_pos{};                   // m, commanded tool position
  Vector3 x_pos_desired{};           // m
  std::uint8_t override_reason = 0;  // control::OverrideReason
  std::int32_t override_spot = -1;
  bool limited = false;
  std::uint8_t limit_reasons = 0;  // control::LimitReason bits (version 3 on)
  // Bit i: spot i counted at d_min (CycleOutput::forced_spots' first word as a 32-bit pattern; version 3 on,
  // 0 before), and bit i of forced_spots_high[k]: spot 32 (k + 1) + i (version 5 on, 0 before).
  std::int32_t forced_spots = 0;
  std::array<std::int32_t, 3> forced_spots_high{};

  // Ground truth and timing.
  double min_separation_m = std::numeric_limits<double>::quiet_NaN();  // simulator only; NaN for real logs
  // Simulator truth (version 3 on; empty or NaN for real logs, never zero):
  PerSpot<std::uint8_t> truth;  // TruthHit per spot: what the simulated beam hits first
  // Per spot, where its beam meets a person: that point's distance from the robot's surface, m; NaN where
  // the beam meets no person (version 6 on: "seen" is judged at the part of the body a beam meets).
  PerSpot<double> truth_separation_m;
  // Separation of each body region (BodyPart: head, torso, arm, leg) from the robot's surface, m.
  std::array<double, 4> sep_region{
      std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN(),
      std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN()};
  // From the measured joint speeds: the speed of the robot's surface point nearest to any person along the
  // separation direction, positive towards the person (m/s).
  double approach_speed_mps = std::numeric_limits<double>::quiet_NaN();
  std::int64_t compute_ns = 0;         // time spent in the cycle's computation
  std::int64_t wakeup_latency_ns = 0;  // wake-up after the cycle's due time; 0 in simulation

  template <class Visitor, class Self>
  static constexpr void labcomm_fields(Visitor& visit, Self& self) {
    fields_of_version<kFormatVersion>(visit, self);
  }

  // The record's layout in format version `Version` (versions 1 to 5 for reading older logs).
  template <std::int32_t Version, class Visitor, class Self>
  static constexpr void fields_of_version(Visitor& visit, Self& self) {
    visit("cycle", self.cycle);
    visit("t_s", self.t_s);
    visit("scan_number", self.scan_number);
    visit("scan_time_s", self.scan_time_s);
    visit("sensor_age_s", self.sensor_age_s);
    visit("counts", self.counts);
    visit("volts", self.volts);
    visit("distance_m", self.distance_m);
    visit("spot_status", self.spot_status);
    visit("spot_reason", self.spot_reason);
    visit("spot_kind", self.spot_kind);
    visit("spot_input_m", self.spot_input_m);
    if constexpr (Version >= 2) visit("spot_sigma_m", self.spot_sigma_m);
    visit("robot_seq", self.robot_seq);
    visit("robot_time_s", self.robot_time_s);
    visit("robot_status", self.robot_status);
    visit("robot_fresh", self.robot_fresh);
    visit("robot_age_s", self.robot_age_s);
    visit("q", self.q);
    visit("qd", self.qd);
    visit("consecutive_overruns", self.consecutive_overruns);
    if constexpr (Version >= 4) {
      visit("config_version", self.config_version);
      visit("controller_reset", self.controller_reset);
      visit("link_q_ref", self.link_q_ref);
      visit("link_qd_ref", self.link_qd_ref);
    }
    visit("q_ref", self.q_ref);
    visit("qd_ref", self.qd_ref);
    visit("hold", self.hold);
    visit("cdf_n", self.cdf_n);
    visit("cdf_n_spot", self.cdf_n_spot);
    visit("m", self.m);
    visit("f", self.f);
    visit("level", self.level);
    visit("detected_points", self.detected_points);
    visit("fate", self.fate);
    visit("qd_evasion", self.qd_evasion);
    visit("phase", self.phase);
    visit("task_time_s", self.task_time_s);
    visit("e_pos", self.e_pos);
    visit("e_ori", self.e_ori);
    visit("x_pos", self.x_pos);
    visit("x_pos_desired", self.x_pos_desired);
    visit("override_reason", self.override_reason);
    visit("override_spot", self.override_spot);
    visit("limited", self.limited);
    if constexpr (Version >= 3) {
      visit("limit_reasons", self.limit_reasons);
      visit("forced_spots", self.forced_spots);
    }
    if constexpr (Version >= 5) visit("forced_spots_high", self.forced_spots_high);
    visit("min_separation_m", self.min_separation_m);
    if constexpr (Version >= 3) {
      visit("truth", self.truth);
      if constexpr (Version >= 6) visit("truth_separation_m", self.truth_separation_m);
      visit("sep_region", self.sep_region);
      visit("approach_speed_mps", self.approach_speed_mps);
    }
    visit("compute_ns", self.compute_ns);
    visit("wakeup_latency_ns", self.wakeup_latency_ns);
  }
};

static_assert(std::is_trivially_copyable_v<CycleRecord>, "records are copied through a lock-free ring");
static_assert(kMaxSpots <= 32 * 4, "forced_spots and forced_spots_high hold 128 bits");

// A cycle_record as format version `Version` wrote it, read into a current CycleRecord; the fields that
// version lacks keep their defaults (LogReader marks them absent). What each version lacks:
// docs/log-format.md, "Versioning rule".
template <std::int32_t Version>
struct CycleRecordOfVersion {
  static_assert(Version >= kOldestReadVersion && Version < kFormatVersion, "an older version");
  static constexpr std::string_view labcomm_name = "cycle_record";
  CycleRecord record;

  template <class Visitor, class Self>
  static constexpr void labcomm_fields(Visitor& visit, Self& self) {
    CycleRecord::fields_of_version<Version>(visit, self.record);
  }
};

using CycleRecordV1 = CycleRecordOfVersion<1>;  // no spot_sigma_m
using CycleRecordV2 = CycleRecordOfVersion<2>;  // no limit_reasons, no simulator truth
using CycleRecordV3 = CycleRecordOfVersion<3>;  // nothing of what the control thread did outside the step
using CycleRecordV4 = CycleRecordOfVersion<4>;  // no forced_spots_high
using CycleRecordV5 = CycleRecordOfVersion<5>;  // no truth_separation_m

// log cycle_record.truth: what a simulated spot's beam hits first (codes are part of the format).
enum class TruthHit : std::uint8_t {
  kNone = 0,        // nothing within the sensor's range
  kRobot = 1,       // the robot itself (a link or the tool)
  kCell = 2,        // a fixture, a table, the floor, an object
  kPersonHead = 3,  // a person: head
  kPersonTorso = 4,
  kPersonArm = 5,  // an arm, a hand, or a board the person carries
  kPersonLeg = 6,
};

// cycle_record.sep_region's order.
enum class BodyPart : std::uint8_t { kHead = 0, kTorso = 1, kArm = 2, kLeg = 3 };
inline constexpr std::size_t kBodyParts = 4;

struct LogEvent {
  static constexpr std::string_view labcomm_name = "event";

  double t_s = 0.0;                                 // on the cycle clock
  std::int32_t kind = 0;                            // EventKind
  std::int64_t value = 0;                           // meaning by kind (reason code, drop count), else 0
  std::int32_t spot = -1;                           // the spot concerned, -1: none
  labcomm::BoundedString<kEventTextCapacity> text;  // UTF-8, cut at kEventTextCapacity bytes

  template <class Visitor, class Self>
  static constexpr void labcomm_fields(Visitor& visit, Self& self) {
    visit("t_s", self.t_s);
    visit("kind", self.kind);
    visit("value", self.value);
    visit("spot", self.spot);
    visit("text", self.text);
  }
};

static_assert(std::is_trivially_copyable_v<LogEvent>);

// The configuration a reload gave the controller (version 4 on), in the file before the first record that
// names its version (CycleRecord::config_version): the files as the daemon read them, verbatim, so that a
// replay goes on through the reload. The configuration of version 1 is the header's.
struct ConfigSnapshot {
  static constexpr std::string_view labcomm_name = "config_snapshot";

  std::int64_t config_version = 0;  // 2, 3, ... in the order the reloads were applied
  double t_s = 0.0;                 // when it was published, on the cycle clock
  labcomm::BoundedString<kPathCapacity> config_path;
  labcomm::BoundedString<kConfigTextCapacity> config_text;
  labcomm::BoundedString<kPathCapacity> scenario_path;
  labcomm::BoundedString<kConfigTextCapacity> scenario_text;

  template <class Visitor, class Self>
  static constexpr void labcomm_fields(Visitor& visit, Self& self) {
    visit("config_version", self.config_version);
    visit("t_s", self.t_s);
    visit("config_path", self.config_path);
    visit("config_text", self.config_text);
    visit("scenario_path", self.scenario_path);
    visit("scenario_text", self.scenario_text);
  }
};

}  // namespace cellguard::cyclelog
