#include "daemon/config/daq_wiring.hpp"

#include <vector>

#include "daemon/config/yaml_reader.hpp"

namespace cellguard::config {
namespace {

const char* reference_name(DaqAref aref) {
  switch (aref) {
    case DaqAref::ground:
      return "rse";
    case DaqAref::common:
      return "nrse";
    case DaqAref::diff:
      return "diff";
  }
  return "?";
}

}  // namespace

std::size_t spot_capacity(const DaqSettings& daq) { return daq.boards().size() * board_inputs(daq.aref); }

void check_spot_wiring(const control::SpotTable& table, const DaqSettings& daq,
                       const std::string& config_path, bool scan_order) {
  const std::vector<DaqDevice> boards = daq.boards();
  const unsigned inputs = board_inputs(daq.aref);
  const std::string wiring = std::string("daemon.daq.reference: ") + reference_name(daq.aref);
  std::vector<std::size_t> on_board(boards.size(), 0);
  std::size_t position = 0;  // in the boards' channel lists, side by side
  for (std::size_t i = 0; i < table.spots.size(); ++i) {
    const control::Spot& spot = table.spots[i];
    const std::string where = config_path + ": spot " + std::to_string(spot.id) + " (position " +
                              std::to_string(i + 1) + " of the spot table): ";
    if (spot.device < 0 || static_cast<std::size_t>(spot.device) >= boards.size()) {
      throw ConfigError(where + "device: " + std::to_string(spot.device) + ", but daemon.daq lists " +
                        std::to_string(boards.size()) + (boards.size() == 1 ? " board" : " boards") +
                        " (daemon.daq.devices)");
    }
    const auto board = static_cast<std::size_t>(spot.device);
    if (spot.channel < 0 || static_cast<unsigned>(spot.channel) >= inputs) {
      throw ConfigError(where + "channel: " + std::to_string(spot.channel) +
                        " is not an input of a board with " + wiring + " (channels 0.." +
                        std::to_string(inputs - 1) + ")");
    }
    if (++on_board[board] > inputs) {
      throw ConfigError(where + wiring + " reads at most " + std::to_string(inputs) +
                        " spots per board, and " + boards[board].device + " would read " +
                        std::to_string(on_board[board]) +
                        ": wire the spots single-ended (reference: rse or nrse) or add a board to "
                        "daemon.daq.devices");
    }
    if (!scan_order) continue;
    // The i-th sample of the scan is read as the i-th spot: board 0's channels, then board 1's, ...
    std::size_t scanned_board = 0;
    std::size_t at = position;
    while (scanned_board < boards.size() && at >= boards[scanned_board].channels.size()) {
      at -= boards[scanned_board].channels.size();
      ++scanned_board;
    }
    const std::string key = daq.devices.empty()
                                ? std::string("daemon.daq.channels")
                                : "daemon.daq.devices[" + std::to_string(scanned_board) + "].channels";
    if (scanned_board == boards.size()) {
      throw ConfigError(where + "daemon.daq: the boards scan " + std::to_string(position) +
                        " channels, fewer than the table's " + std::to_string(table.spots.size()) + " spots");
    }
    const unsigned scanned = boards[scanned_board].channels[at];
    if (scanned_board != board || scanned != static_cast<unsigned>(spot.channel)) {
      throw ConfigError(where + key + ": position " + std::to_string(at + 1) + " scans channel " +
                        std::to_string(scanned) + " of " + boards[scanned_board].device +
                        ", but the spot is wired to channel " + std::to_string(spot.channel) + " of " +
                        boards[board].device + ": list the channels in the order of the spot table");
    }
    ++position;
  }
  if (scan_order) {
    std::size_t scanned = 0;
    for (const DaqDevice& b : boards) scanned += b.channels.size();
    if (scanned != table.spots.size()) {
      throw ConfigError(config_path + ": " +
                        (daq.devices.empty() ? std::string("daemon.daq.channels") : "daemon.daq.devices") +
                        ": " + std::to_string(scanned) + " channels for the spot table's " +
                        std::to_string(table.spots.size()) + " spots");
    }
  }
}

}  // namespace cellguard::config
