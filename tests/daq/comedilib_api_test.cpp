// The real comedilib implementation: what can be checked without a board (and so in CI), plus a smoke test
// that runs only where /dev/comedi0 exists.

#include "drivers/daq/comedilib_api.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cerrno>

#include "drivers/daq/comedi_scan_source.hpp"

namespace cellguard::daq::test {
namespace {

TEST(DaqComedilib, OpeningAMissingDeviceFailsWithEnoent) {
  auto api = make_comedilib_api();
  EXPECT_EQ(api->open("/dev/comedi-cellguard-test-missing"), -1);
  EXPECT_EQ(api->error(), ENOENT);
  EXPECT_EQ(api->error_text(ENOENT), "No such file or directory");
  api->close();  // harmless when nothing is open
}

TEST(DaqComedilib, SourceOnAMissingDeviceNamesTheSimulatedSource) {
  DaqConfig config;
  config.device = "/dev/comedi-cellguard-test-missing";
  ComediScanSource source(config, make_comedilib_api());
  EXPECT_EQ(source.start(), DaqError::device_missing);
  EXPECT_EQ(source.error_message(),
            "cannot open /dev/comedi-cellguard-test-missing: No such file or directory; no DAQ board? use "
            "`daq: {source: simulated}` for the simulated cell");
}

// On the cell PC: 25 scans (100 ms) from the board with the default configuration.
TEST(DaqComedilib, HardwareSmoke) {
  if (access("/dev/comedi0", R_OK | W_OK) != 0) {
    GTEST_SKIP() << "no accessible /dev/comedi0";
  }
  ComediScanSource source(DaqConfig{}, make_comedilib_api());
  ASSERT_EQ(source.start(), DaqError::ok) << source.error_message();
  Scan scan;
  for (std::uint64_t n = 0; n < 25; ++n) {
    ASSERT_EQ(source.read_scan(scan), DaqError::ok) << source.error_message();
    EXPECT_EQ(scan.scan_number, n);
    EXPECT_TRUE(scan.valid);
  }
  source.stop();
}

}  // namespace
}  // namespace cellguard::daq::test
