#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

// The daemon's own settings: the optional `daemon:` section of the configuration file (threads and their
// real-time priorities, the controller link, the DAQ source, the control socket, the recorder and the
// watchdog). Every key has a default for the simulated cell; errors are ConfigError("file:line: key: why")
// like the rest of the configuration. Units are SI (s, bytes).
namespace cellguard::config {

// One thread. Real-time threads (sensor, link, control) run SCHED_FIFO at `priority` (1-99); the recorder
// is an ordinary thread (priority 0).
struct ThreadSettings {
  int priority = 0;
  int cpu = -1;                         // CPU the thread is pinned to; -1: any
  std::size_t stack_size = 256 * 1024;  // bytes, locked and prefaulted with the rest of the memory
};

struct ThreadsSettings {
  // The link thread decodes state k before the control thread (woken by it) computes the answer; the
  // sensor thread's frame is a latest value, so it may wait behind both.
  ThreadSettings sensor{.priority = 70};
  ThreadSettings link{.priority = 80};
  ThreadSettings control{.priority = 75};
  ThreadSettings recorder{.priority = 0};
};

enum class LinkProtocol : std::uint8_t { orca, egm };

struct LinkSettings {
  LinkProtocol protocol = LinkProtocol::orca;
  std::string bind_address = "127.0.0.1";  // local IPv4 address the daemon listens on
  std::uint16_t bind_port = 6510;          // default 6510 (orca) or 6511 (egm)
  std::string peer_address = "127.0.0.1";  // the robot controller; datagrams from elsewhere are dropped
  std::uint16_t peer_port = 0;             // 0: any source port
  double period = 0.004;                   // s, the controller's period (250 Hz)
  double comm_timeout = 0.020;             // s without a robot state: controlled stop, fault "comm timeout"
  int max_bad_in_a_row = 3;                // K malformed / wrong-session / non-finite datagrams: fault
  int max_late_answers = 3;                // states in a row the control step did not answer in time: fault
  // EGM only: EgmRobot carries no joint speeds, so they are differenced from the positions and filtered
  // with this time constant (s); and each EgmSensor carries speedRef joints unless send_speed_ref is off.
  double speed_filter = 0.008;
  bool send_speed_ref = true;

  // comm_timeout in whole periods (rounded up), as the link state machines count it.
  [[nodiscard]] int timeout_periods() const;
};

enum class DaqSource : std::uint8_t { comedi, simulated, replay };
// The boards' analogue reference, daq.reference: rse (comedilib's AREF_GROUND), nrse (AREF_COMMON), diff
// (AREF_DIFF); the older key daq.aref names them ground, common, diff.
enum class DaqAref : std::uint8_t { ground, common, diff };

// Inputs of one PCI-6071E in this wiring: 64 single-ended, 32 differential (docs/daq.md, "Wiring").
[[nodiscard]] unsigned board_inputs(DaqAref aref) noexcept;
// The board's fastest conversion: 1.25 MS/s aggregate, so a scan of n channels takes at least n x 0.8 us.
inline constexpr double kBoardConvertTime = 0.8e-6;  // s

// One board of daq.devices.
struct DaqDevice {
  std::string device = "/dev/comedi0";
  std::vector<unsigned> channels;  // board channels in scan order
  double scan_time = 0.0;          // s the board may take for its scan within the period; 0: not given
};

struct DaqSettings {
  DaqSource source = DaqSource::simulated;
  std::string device = "/dev/comedi0";
  int subdevice = -1;  // -1: the first analog input subdevice
  // Board channels in scan order: the 20 spots on channels 0-19.
  std::vector<unsigned> channels{0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19};
  DaqAref aref = DaqAref::ground;
  // Input span in volts: the narrowest board range covering it is used, unless range_index >= 0 fixes
  // the range by its index (comedi_get_range).
  double range_min = 0.0;
  double range_max = 3.0;
  int range_index = -1;
  double sample_period = 0.004;  // s, the scan period (250 Hz)
  // s without a scan (reads that fail or do not return) after which the DAQ is lost: a latched fault,
  // the robot stays stopped and the service watchdog is no longer fed. Shorter gaps are ridden out (the
  // control thread stops the robot on a stale frame meanwhile).
  double lost_after = 0.5;
  double scan_time = 0.0;  // s, of the single board (device, channels); 0: not given
  // daq.devices: the boards, each with its channels, read side by side (board 0's channels first). Empty:
  // the single board of device, channels and scan_time. boards() gives either as a list.
  std::vector<DaqDevice> devices;
  std::string scenario;     // simulated: scenario file (resolved); empty: a cell without people
  std::string replay_file;  // replay: recorded scans (resolved); required for that source

  [[nodiscard]] std::vector<DaqDevice> boards() const;
};

struct ControlSocketSettings {
  std::string path = "/run/cellguard/cellguard.sock";
  unsigned mode = 0660;  // owner and group (the members of group cellguard may query and reload)
};

struct RecorderSettings {
  std::string folder;                                 // resolved; see load_daemon_config for the default
  std::uint64_t max_file_size = 64ULL * 1024 * 1024;  // bytes; then the next file starts
  int files_kept = 20;                                // oldest files beyond this are deleted
  std::size_t ring_capacity = 8192;                   // records between control and recorder thread (2^n)
  int compression_level = 3;  // zstd level of the log's blocks (docs/log-format.md); 0: not compressed
};

struct WatchdogSettings {
  bool enabled = true;  // pings systemd's watchdog (WatchdogSec= of the unit) while the cycle runs
};

// Plant interfaces (docs/plant.md), off by default: the cell's state for the plant, from the supervisor.
struct MetricsSettings {
  bool enabled = false;
  std::string address = "127.0.0.1";  // a local port: expose it through the plant's own proxy if needed
  std::uint16_t port = 9467;
};

struct MqttSettings {
  bool enabled = false;
  std::string host = "127.0.0.1";  // the broker
  std::uint16_t port = 1883;
  std::string topic_prefix = "cellguard";
  std::string client_id = "cellguardd";
  int qos = 1;
};

// The live view (docs/view.md): a read-only Foxglove WebSocket server and its page. Off by default in
// cellguardd, on in `cellguard demo`. Loopback unless another address is named here.
struct ViewSettings {
  bool enabled = false;
  std::string address = "127.0.0.1";
  std::uint16_t port = 8765;
  double rate_hz = 25.0;
  int max_clients = 4;
};

struct DaemonConfig {
  ThreadsSettings threads;
  // Run with ordinary scheduling when SCHED_FIFO or mlockall is refused (warned and reported in the
  // status). Default: allowed for the simulated and replay sources, refused with the real board.
  bool allow_degraded = true;
  bool lock_memory = true;  // mlockall(MCL_CURRENT | MCL_FUTURE) before the real-time threads start
  // The robot's task: a file with a `task:` section (resolved). Empty: the simulated source's scenario
  // gives it (daq.scenario), or cellguardd's --scenario.
  std::string task;
  LinkSettings link;
  DaqSettings daq;
  ControlSocketSettings control_socket;
  RecorderSettings recorder;
  WatchdogSettings watchdog;
  MetricsSettings metrics;
  MqttSettings mqtt;
  ViewSettings view;
};

// Reads the `daemon:` section of the configuration file at `path` (defaults when it has none). Relative
// paths (task, daq.scenario, daq.replay_file, recorder.folder) are relative to the file. Without
// recorder.folder, logs go to $LOGS_DIRECTORY (set by systemd's LogsDirectory=) or, when that is unset,
// to ./cellguard-logs in the working directory. Throws ConfigError.
DaemonConfig load_daemon_config(const std::string& path);

// "ADDRESS:PORT" with an IPv4 address and a port in [1, 65535] (0 too when port_zero: any free port);
// false when the text is not that.
bool parse_listen(const std::string& text, bool port_zero, std::string& address, std::uint16_t& port);

const char* to_string(LinkProtocol protocol);
const char* to_string(DaqSource source);

}  // namespace cellguard::config
