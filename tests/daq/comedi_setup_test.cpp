// Opening the board and preparing the command: subdevice, channels, ranges, converters, command_test.

#include <gtest/gtest.h>

#include <cerrno>

#include "source_fixture.hpp"

namespace cellguard::daq::test {
namespace {

TEST(DaqComediSetup, CommandIsHardwareTimedAt250HzWithWakeEos) {
  SourceFixture f;
  ASSERT_EQ(f.source->start(), DaqError::ok) << f.source->error_message();
  EXPECT_EQ(f.fake->opened_path, "/dev/comedi0");
  ASSERT_EQ(f.fake->commands.size(), 1U);
  const AcquisitionCommand& cmd = f.fake->commands[0];
  EXPECT_EQ(cmd.subdevice, 0U);
  EXPECT_NE(cmd.flags & comedi::kWakeEos, 0U);
  EXPECT_EQ(cmd.start_src, comedi::kTrigNow);
  EXPECT_EQ(cmd.scan_begin_src, comedi::kTrigTimer);
  EXPECT_EQ(cmd.scan_begin_arg, 4'000'000U);
  EXPECT_EQ(cmd.scan_end_src, comedi::kTrigCount);
  EXPECT_EQ(cmd.scan_end_arg, 20U);
  EXPECT_EQ(cmd.stop_src, comedi::kTrigNone);  // runs until cancelled
  ASSERT_EQ(cmd.chanlist_len, 20U);
  for (unsigned i = 0; i < 20; ++i) {
    // Ground-referenced (RSE), range 10 = 0..5 V.
    EXPECT_EQ(cmd.chanlist[i], comedi::cr_pack(i, 10, 0)) << i;
  }
  const SourceInfo& info = f.source->info();
  EXPECT_EQ(info.channel_count, 20);
  EXPECT_EQ(info.period_ns, kPeriod);
  EXPECT_TRUE(info.has_counts);
  EXPECT_TRUE(info.has_volts);
  EXPECT_EQ(info.maxdata, 4095U);
  EXPECT_DOUBLE_EQ(info.range_min_v, 0.0);
  EXPECT_DOUBLE_EQ(info.range_max_v, 5.0);
}

TEST(DaqComediSetup, ChannelListFollowsTheConfiguration) {
  DaqConfig config;
  config.channels = {30, 3, 17};
  config.aref = Aref::diff;
  config.period_ns = 2'000'000;
  SourceFixture f(config);
  ASSERT_EQ(f.source->start(), DaqError::ok) << f.source->error_message();
  const AcquisitionCommand& cmd = f.fake->commands.at(0);
  EXPECT_EQ(cmd.scan_begin_arg, 2'000'000U);
  ASSERT_EQ(cmd.chanlist_len, 3U);
  EXPECT_EQ(cmd.chanlist[0], comedi::cr_pack(30, 10, 2));
  EXPECT_EQ(cmd.chanlist[1], comedi::cr_pack(3, 10, 2));
  EXPECT_EQ(cmd.chanlist[2], comedi::cr_pack(17, 10, 2));
  EXPECT_EQ(comedi::cr_aref(cmd.chanlist[2]), 2U);
}

TEST(DaqComediSetup, MissingDeviceSaysSoAndNamesTheSimulatedSource) {
  SourceFixture f;
  f.fake->board.open_errno = ENOENT;
  EXPECT_EQ(f.source->start(), DaqError::device_missing);
  EXPECT_EQ(f.source->last_errno(), ENOENT);
  EXPECT_EQ(
      f.source->error_message(),
      "cannot open /dev/comedi0: No such file or directory; no DAQ board? use `daq: {source: simulated}` "
      "for the simulated cell");
  EXPECT_FALSE(f.source->is_open());
  Scan scan;
  EXPECT_EQ(f.source->read_scan(scan), DaqError::not_running);
}

TEST(DaqComediSetup, UnattachedDeviceCountsAsMissing) {
  DaqConfig config;
  config.device = "/dev/comedi3";
  SourceFixture f(config);
  f.fake->board.open_errno = ENODEV;
  EXPECT_EQ(f.source->open(), DaqError::device_missing);
  EXPECT_NE(f.source->error_message().find("cannot open /dev/comedi3: No such device; no DAQ board?"),
            std::string::npos);
}

TEST(DaqComediSetup, PermissionDeniedNamesTheDevice) {
  SourceFixture f;
  f.fake->board.open_errno = EACCES;
  EXPECT_EQ(f.source->open(), DaqError::permission_denied);
  EXPECT_NE(f.source->error_message().find("cannot open /dev/comedi0: Permission denied"), std::string::npos);
}

TEST(DaqComediSetup, NoAnalogInputSubdevice) {
  SourceFixture f;
  f.fake->board.subdevice_types = {2, 5};
  EXPECT_EQ(f.source->open(), DaqError::no_analog_input);
  EXPECT_EQ(f.fake->closes, 1);  // a failed set-up leaves nothing open
}

TEST(DaqComediSetup, ConfiguredSubdeviceMustBeAnalogInput) {
  DaqConfig config;
  config.subdevice = 1;
  SourceFixture f(config);
  EXPECT_EQ(f.source->open(), DaqError::no_analog_input);
  EXPECT_NE(f.source->error_message().find("subdevice 1 is not one"), std::string::npos);
}

TEST(DaqComediSetup, FindsTheAnalogInputWhereverItIs) {
  SourceFixture f;
  f.fake->board.subdevice_types = {2, 5, comedi::kSubdeviceAnalogInput};
  f.fake->board.read_subdevice = 0;
  ASSERT_EQ(f.source->open(), DaqError::ok) << f.source->error_message();
  EXPECT_EQ(f.source->subdevice(), 2U);
  // read() reads the read subdevice, so it is switched to the analog input.
  EXPECT_EQ(f.fake->read_subdevice_set, 2U);
}

TEST(DaqComediSetup, SubdeviceWithoutCommands) {
  SourceFixture f;
  f.fake->board.ai_flags &= ~comedi::kSdfCmdRead;
  EXPECT_EQ(f.source->open(), DaqError::no_command_support);
}

TEST(DaqComediSetup, ReferenceModeTheBoardLacks) {
  SourceFixture f;
  f.fake->board.ai_flags &= ~comedi::kSdfGround;
  EXPECT_EQ(f.source->open(), DaqError::invalid_config);
  EXPECT_NE(f.source->error_message().find("aref: ground"), std::string::npos);
}

TEST(DaqComediSetup, ChannelTheBoardDoesNotHave) {
  DaqConfig config;
  config.channels = {0, 1, 20};
  SourceFixture f(config);
  f.fake->board.n_channels = 16;
  EXPECT_EQ(f.source->open(), DaqError::invalid_config);
  EXPECT_NE(f.source->error_message().find("channels[2]: channel 20 does not exist"), std::string::npos)
      << f.source->error_message();
}

// A PCI-6071E has 64 single-ended inputs and 32 differential pairs: a channel the wiring lacks is refused
// before the board is asked.
TEST(DaqComediSetup, ChannelTheWiringDoesNotHave) {
  DaqConfig single;
  single.channels = {0, 1, 64};
  SourceFixture f(single);
  EXPECT_EQ(f.source->open(), DaqError::invalid_config);
  EXPECT_NE(f.source->error_message().find("channels[2]: channel 64 is not an input of this wiring (0..63)"),
            std::string::npos)
      << f.source->error_message();
  DaqConfig diff;
  diff.aref = Aref::diff;
  diff.channels = {0, 32};
  SourceFixture g(diff);
  EXPECT_EQ(g.source->open(), DaqError::invalid_config);
  EXPECT_NE(g.source->error_message().find("channels[1]: channel 32 is not an input of this wiring (0..31)"),
            std::string::npos)
      << g.source->error_message();
  diff.channels = {0, 31};
  SourceFixture h(diff);
  EXPECT_EQ(h.source->open(), DaqError::ok) << h.source->error_message();
}

TEST(DaqComediSetup, ChannelCountBounds) {
  DaqConfig none;
  none.channels.clear();
  SourceFixture f0(none);
  EXPECT_EQ(f0.source->open(), DaqError::invalid_config);
  DaqConfig many;
  many.channels.assign(kBoardChannels + 1, 0);
  SourceFixture f1(many);
  EXPECT_EQ(f1.source->open(), DaqError::invalid_config);
  DaqConfig all;
  all.channels.assign(kBoardChannels, 0);
  SourceFixture f2(all);
  EXPECT_EQ(f2.source->open(), DaqError::ok) << f2.source->error_message();
  DaqConfig diff = all;
  diff.aref = Aref::diff;
  SourceFixture f3(diff);
  EXPECT_EQ(f3.source->open(), DaqError::invalid_config);
  EXPECT_NE(f3.source->error_message().find("64 given, 1 to 32 allowed wired differentially"),
            std::string::npos)
      << f3.source->error_message();
  diff.channels.assign(kBoardDiffChannels, 0);
  SourceFixture f4(diff);
  EXPECT_EQ(f4.source->open(), DaqError::ok) << f4.source->error_message();
}

// scan_time_ns spaces the conversions over the time given; a board that spaces them wider than that (its
// command test raised convert_arg) does not fit and is refused.
TEST(DaqComediSetup, ScanTimeSpacesTheConversions) {
  DaqConfig config;
  config.scan_time_ns = 64'000;  // 20 channels: 3.2 us apart
  SourceFixture f(config);
  ASSERT_EQ(f.source->start(), DaqError::ok) << f.source->error_message();
  EXPECT_EQ(f.fake->commands.at(0).convert_arg, 3'200U);

  SourceFixture slow(config);
  slow.fake->board.command_test = [](AcquisitionCommand& cmd) {
    if (cmd.convert_arg >= 4'000) return 0;
    cmd.convert_arg = 4'000;
    return 3;
  };
  EXPECT_EQ(slow.source->open(), DaqError::command_rejected);
  EXPECT_NE(slow.source->error_message().find("80000 ns per scan, more than the 64000 ns given"),
            std::string::npos)
      << slow.source->error_message();
}

TEST(DaqComediSetup, SelectsTheSmallestRangeCoveringTheSignal) {
  DaqConfig config;
  config.range_max_v = 1.8;
  SourceFixture f(config);
  ASSERT_EQ(f.source->open(), DaqError::ok);
  EXPECT_EQ(f.source->range_index(0), 11U);  // 0..2 V
  EXPECT_EQ(comedi::cr_range(f.source->command().chanlist[19]), 11U);
}

TEST(DaqComediSetup, BoardWithBipolarRangesOnly) {
  SourceFixture f;
  f.fake->board.ranges = {{-10, 10}, {-5, 5}, {-1, 1}};
  ASSERT_EQ(f.source->open(), DaqError::ok);
  EXPECT_EQ(f.source->range_index(0), 1U);
  EXPECT_DOUBLE_EQ(f.source->info().range_min_v, -5.0);
}

TEST(DaqComediSetup, NoRangeCoversTheSignal) {
  SourceFixture f;
  f.fake->board.ranges = {{-1, 1}, {0, 2}};
  EXPECT_EQ(f.source->open(), DaqError::no_matching_range);
  EXPECT_NE(f.source->error_message().find("no range containing [0.000000, 3.000000] V"), std::string::npos);
}

TEST(DaqComediSetup, FixedRangeIndex) {
  DaqConfig config;
  config.range_policy = RangePolicy::fixed_index;
  config.range_index = 0;
  SourceFixture f(config);
  ASSERT_EQ(f.source->open(), DaqError::ok);
  EXPECT_EQ(f.source->range_index(5), 0U);
  DaqConfig bad = config;
  bad.range_index = 16;
  SourceFixture g(bad);
  EXPECT_EQ(g.source->open(), DaqError::no_matching_range);
}

TEST(DaqComediSetup, CommandTestAdjustmentsConverge) {
  SourceFixture f;
  int pass = 0;
  f.fake->board.command_test = [&pass](AcquisitionCommand& cmd) {
    ++pass;
    if (pass == 1) {
      cmd.convert_arg = 1000;  // stage 4: an argument the board rounds
      return 4;
    }
    return 0;
  };
  ASSERT_EQ(f.source->start(), DaqError::ok) << f.source->error_message();
  EXPECT_EQ(pass, 2);
  EXPECT_EQ(f.fake->commands.at(0).convert_arg, 1000U);
}

TEST(DaqComediSetup, AdjustedScanPeriodIsRefused) {
  SourceFixture f;
  f.fake->board.command_test = [](AcquisitionCommand& cmd) {
    if (cmd.scan_begin_arg != 4'000'050) {
      cmd.scan_begin_arg = 4'000'050;
      return 4;
    }
    return 0;
  };
  EXPECT_EQ(f.source->open(), DaqError::period_not_exact);
  EXPECT_NE(f.source->error_message().find("configured 4000000 ns, the board offers 4000050 ns"),
            std::string::npos);
  EXPECT_TRUE(f.fake->commands.empty());
}

TEST(DaqComediSetup, CommandTestThatNeverSettles) {
  SourceFixture f;
  f.fake->board.command_test = [](AcquisitionCommand&) { return 3; };
  EXPECT_EQ(f.source->open(), DaqError::command_rejected);
  EXPECT_EQ(f.fake->command_tests, 5);
}

TEST(DaqComediSetup, BoardThatDropsWakeEosIsRefused) {
  SourceFixture f;
  f.fake->board.command_test = [](AcquisitionCommand& cmd) {
    if ((cmd.flags & comedi::kWakeEos) != 0) {
      cmd.flags &= ~comedi::kWakeEos;
      return 4;
    }
    return 0;
  };
  EXPECT_EQ(f.source->open(), DaqError::command_rejected);
}

TEST(DaqComediSetup, BusySubdevice) {
  SourceFixture f;
  f.fake->board.command_errnos = {-EBUSY};
  EXPECT_EQ(f.source->start(), DaqError::device_busy);
  EXPECT_NE(f.source->error_message().find("busy"), std::string::npos);
}

TEST(DaqComediSetup, CalibratedConverterIsUsed) {
  SourceFixture f;
  f.fake->board.converter = ConversionPolynomial{{0.01, 0.001, 0.0, 0.0}, 0.0, 1};
  ASSERT_EQ(f.source->open(), DaqError::ok);
  EXPECT_EQ(f.source->info().calibration, Calibration::hardware);
  EXPECT_DOUBLE_EQ(to_physical(1000, f.source->converter(7)), 1.01);
  // Calibration applied for every channel with its range and reference.
  ASSERT_EQ(f.fake->calibrations_applied.size(), 20U);
  EXPECT_EQ(f.fake->calibrations_applied[3], comedi::cr_pack(3, 10, 0));
}

TEST(DaqComediSetup, SoftwareCalibration) {
  SourceFixture f;
  f.fake->board.converter_kind = ComediApi::ConverterKind::software;
  ASSERT_EQ(f.source->open(), DaqError::ok);
  EXPECT_EQ(f.source->info().calibration, Calibration::software);
}

TEST(DaqComediSetup, WithoutConverterVoltsAreTheLinearMapOfTheRange) {
  SourceFixture f;
  f.fake->board.has_converter = false;
  ASSERT_EQ(f.source->open(), DaqError::ok);
  EXPECT_EQ(f.source->info().calibration, Calibration::linear);
  EXPECT_DOUBLE_EQ(to_physical(4095, f.source->converter(0)), 5.0);
  EXPECT_DOUBLE_EQ(to_physical(819, f.source->converter(0)), 1.0);
}

TEST(DaqComediSetup, CalibrationCanBeTurnedOff) {
  DaqConfig config;
  config.use_calibration = false;
  SourceFixture f(config);
  f.fake->board.converter = ConversionPolynomial{{1.0, 1.0, 0.0, 0.0}, 0.0, 1};
  ASSERT_EQ(f.source->open(), DaqError::ok);
  EXPECT_EQ(f.source->info().calibration, Calibration::linear);
  EXPECT_TRUE(f.fake->calibrations_applied.empty());
  EXPECT_DOUBLE_EQ(to_physical(0, f.source->converter(0)), 0.0);
}

TEST(DaqComediSetup, DestructorCancelsAndCloses) {
  FakeComedi::Tally tally;
  {
    SourceFixture f;
    f.fake->tally = &tally;
    ASSERT_EQ(f.source->start(), DaqError::ok);
    EXPECT_EQ(tally.cancels, 0);
  }
  EXPECT_EQ(tally.cancels, 1);
  EXPECT_EQ(tally.closes, 1);
}

TEST(DaqComediSetup, StopCancelsOnce) {
  SourceFixture f;
  ASSERT_EQ(f.source->start(), DaqError::ok);
  f.source->stop();
  f.source->stop();
  EXPECT_EQ(f.fake->cancels, 1);
  Scan scan;
  EXPECT_EQ(f.source->read_scan(scan), DaqError::not_running);
}

}  // namespace
}  // namespace cellguard::daq::test
