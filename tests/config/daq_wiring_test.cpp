#include "daemon/config/daq_wiring.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "daemon/config/daemon_config.hpp"
#include "daemon/config/yaml_reader.hpp"

namespace cellguard::config {
namespace {

namespace fs = std::filesystem;

// n spots with ids 1..n, spot i on channel channel0 + i of board `device`.
control::SpotTable table_of(int n, int channel0 = 0, int device = 0) {
  control::SpotTable table;
  for (int i = 0; i < n; ++i) {
    control::Spot spot;
    spot.id = i + 1;
    spot.channel = channel0 + i;
    spot.device = device;
    table.spots.push_back(spot);
  }
  return table;
}

std::string refusal(const control::SpotTable& table, const DaqSettings& daq, bool scan_order = false) {
  try {
    check_spot_wiring(table, daq, "cell.yaml", scan_order);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

class DaqWiringFile : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("cellguard-daq-wiring-test-" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  DaqSettings load(const std::string& daq_yaml) {
    const fs::path path = dir_ / "daemon.yaml";
    std::ofstream(path) << "daemon:\n  daq:\n" << daq_yaml;
    return load_daemon_config(path.string()).daq;
  }
  std::string error_of(const std::string& daq_yaml) {
    try {
      load(daq_yaml);
    } catch (const ConfigError& e) {
      return e.what();
    }
    return "";
  }

  fs::path dir_;
};

TEST(DaqWiring, A33SpotTableOnDifferentialWiringIsRefusedNamingTheSpotAndTheKey) {
  DaqSettings daq;
  daq.aref = DaqAref::diff;
  const std::string message = refusal(table_of(33), daq);
  EXPECT_NE(message.find("cell.yaml: spot 33 (position 33 of the spot table): "), std::string::npos)
      << message;
  EXPECT_NE(message.find("daemon.daq.reference: diff"), std::string::npos) << message;
  // The first 32 fit, so none of them is named.
  EXPECT_EQ(message.find("spot 32 "), std::string::npos) << message;
  EXPECT_EQ(refusal(table_of(32), daq), "");
}

TEST(DaqWiring, TheSpotLimitFollowsTheReferenceAndTheBoards) {
  DaqSettings daq;
  daq.aref = DaqAref::ground;
  EXPECT_EQ(spot_capacity(daq), 64u);
  EXPECT_EQ(refusal(table_of(33), daq), "");
  EXPECT_EQ(refusal(table_of(64), daq), "");
  daq.aref = DaqAref::common;
  EXPECT_EQ(refusal(table_of(64), daq), "");
  daq.aref = DaqAref::diff;
  EXPECT_EQ(spot_capacity(daq), 32u);

  // Two differential boards: 32 spots each, the 33rd of the second board refused by its channel.
  daq.devices = {DaqDevice{"/dev/comedi0", {}, 0.0}, DaqDevice{"/dev/comedi1", {}, 0.0}};
  EXPECT_EQ(spot_capacity(daq), 64u);
  control::SpotTable two = table_of(32);
  for (const control::Spot& spot : table_of(32, 0, 1).spots) {
    control::Spot moved = spot;
    moved.id += 32;
    two.spots.push_back(moved);
  }
  EXPECT_EQ(refusal(two, daq), "");
  daq.aref = DaqAref::ground;
  EXPECT_EQ(spot_capacity(daq), 128u);

  // A spot on a board the wiring does not list.
  DaqSettings one;
  const std::string message = refusal(table_of(3, 0, 1), one);
  EXPECT_NE(message.find("spot 1 (position 1 of the spot table): device: 1"), std::string::npos) << message;
}

TEST(DaqWiring, TheBoardScansTheSpotsInTheOrderOfTheTable) {
  DaqSettings daq;
  daq.devices = {DaqDevice{"/dev/comedi0", {0, 1}, 0.0}, DaqDevice{"/dev/comedi1", {0, 1}, 0.0}};
  control::SpotTable table = table_of(2);
  for (const control::Spot& spot : table_of(2, 0, 1).spots) {
    control::Spot moved = spot;
    moved.id += 2;
    table.spots.push_back(moved);
  }
  EXPECT_EQ(refusal(table, daq, true), "");
  std::swap(daq.devices[1].channels[0], daq.devices[1].channels[1]);
  const std::string message = refusal(table, daq, true);
  EXPECT_NE(message.find("spot 3 (position 3 of the spot table): daemon.daq.devices[1].channels: position 1 "
                         "scans channel 1 of /dev/comedi1"),
            std::string::npos)
      << message;
  daq.devices[1].channels = {0};
  EXPECT_NE(refusal(table, daq, true).find("fewer than the table's 4 spots"), std::string::npos);
}

TEST_F(DaqWiringFile, ReferenceKeysAndTheOlderArefKeyLoad) {
  EXPECT_EQ(load("    reference: diff\n").aref, DaqAref::diff);
  EXPECT_EQ(load("    reference: rse\n").aref, DaqAref::ground);
  EXPECT_EQ(load("    reference: nrse\n").aref, DaqAref::common);
  EXPECT_EQ(load("    aref: common\n").aref, DaqAref::common);
  EXPECT_EQ(load("    source: simulated\n").aref, DaqAref::ground);
  EXPECT_NE(error_of("    reference: ground\n").find("daemon.daq.reference: 'ground' is not a reference"),
            std::string::npos);
  EXPECT_NE(
      error_of("    reference: rse\n    aref: ground\n").find("daemon.daq.aref: give reference or aref"),
      std::string::npos);
  EXPECT_NE(error_of("    reference: diff\n    channels: [0, 40]\n")
                .find("daemon.daq.channels[1]: channel 40 is not an input of a board wired differentially"),
            std::string::npos)
      << error_of("    reference: diff\n    channels: [0, 40]\n");
}

TEST_F(DaqWiringFile, DevicesListTheBoardsWithTheirChannelsAndScanTime) {
  const DaqSettings daq = load(
      "    reference: rse\n"
      "    devices:\n"
      "      - {device: /dev/comedi0, channels: [0, 1, 2], scan_time: 0.0001}\n"
      "      - {device: /dev/comedi1, channels: [0, 1]}\n");
  const std::vector<DaqDevice> boards = daq.boards();
  ASSERT_EQ(boards.size(), 2u);
  EXPECT_EQ(boards[0].device, "/dev/comedi0");
  EXPECT_EQ(boards[0].channels, (std::vector<unsigned>{0, 1, 2}));
  EXPECT_DOUBLE_EQ(boards[0].scan_time, 1e-4);
  EXPECT_EQ(boards[1].device, "/dev/comedi1");
  EXPECT_EQ(boards[1].scan_time, 0.0);

  // Without devices: the single-device keys, as before.
  const DaqSettings single = load("    device: /dev/comedi3\n    channels: [4, 5]\n");
  ASSERT_EQ(single.boards().size(), 1u);
  EXPECT_EQ(single.boards()[0].device, "/dev/comedi3");
  EXPECT_EQ(single.boards()[0].channels, (std::vector<unsigned>{4, 5}));

  EXPECT_NE(
      error_of("    device: /dev/comedi0\n    devices:\n      - {device: /dev/comedi0, channels: [0]}\n")
          .find("daemon.daq.device: give the boards in devices"),
      std::string::npos);
  const std::string twice = error_of(
      "    devices:\n      - {device: /dev/comedi0, channels: [0]}\n      - {device: /dev/comedi0, "
      "channels: [1]}\n");
  EXPECT_NE(twice.find("daemon.daq.devices[1].device: /dev/comedi0 is listed twice"), std::string::npos)
      << twice;
  // 64 channels at 1.25 MS/s need 51.2 us; 40 us is too short, 5 ms longer than the period.
  std::string all = "[0";
  for (int c = 1; c < 64; ++c) all += ", " + std::to_string(c);
  all += "]";
  const std::string short_scan =
      error_of("    devices:\n      - {device: /dev/comedi0, channels: " + all + ", scan_time: 0.00004}\n");
  EXPECT_NE(short_scan.find("daemon.daq.devices[0].scan_time: 40.000000 us is too short: 64 channels need at "
                            "least 51.200000 us"),
            std::string::npos)
      << short_scan;
  EXPECT_NE(error_of("    scan_time: 0.005\n").find("daemon.daq.scan_time: 5000.000000 us does not fit"),
            std::string::npos);
  EXPECT_EQ(
      error_of("    devices:\n      - {device: /dev/comedi0, channels: " + all + ", scan_time: 0.0001}\n"),
      "");
}

}  // namespace
}  // namespace cellguard::config
