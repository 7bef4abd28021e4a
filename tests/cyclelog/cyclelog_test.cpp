// The cycle log: round trip, truncation, foreign files, rotation and write errors.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "control/cycle.hpp"
#include "drivers/cyclelog/cycle_record_fill.hpp"
#include "drivers/cyclelog/log_codes.hpp"
#include "drivers/cyclelog/log_error.hpp"
#include "drivers/cyclelog/log_reader.hpp"
#include "drivers/cyclelog/log_writer.hpp"
#include "drivers/labcomm/labcomm.hpp"
#include "tests/cyclelog/log_bytes.hpp"
#include "tests/cyclelog/synthetic_log.hpp"

namespace cellguard::cyclelog {
namespace {

namespace fs = std::filesystem;
using testing::encoding;
using testing::read_bytes;
using testing::synthetic_event;
using testing::synthetic_header;
using testing::synthetic_record;
using testing::write_bytes;

class TempDir {
 public:
  TempDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    path_ = fs::temp_directory_path() / ("cyclelog_test_" + std::to_string(::getpid()) + "_" + info->name());
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() { fs::remove_all(path_); }
  std::string file(const std::string& name) const { return (path_ / name).string(); }

 private:
  fs::path path_;
};

// A LabComm sample of another application.
struct Other {
  static constexpr std::string_view labcomm_name = "robot_state";
  std::int32_t seq = 0;
  template <class V, class S>
  static constexpr void labcomm_fields(V& visit, S& self) {
    visit("seq", self.seq);
  }
};

// log_header as a future format version might change it.
struct FutureHeader {
  static constexpr std::string_view labcomm_name = "log_header";
  labcomm::BoundedString<32> format;
  std::int32_t format_version = kFormatVersion + 1;
  double new_field = 1.0;
  template <class V, class S>
  static constexpr void labcomm_fields(V& visit, S& self) {
    visit("format", self.format);
    visit("format_version", self.format_version);
    visit("new_field", self.new_field);
  }
};

std::string error_of(const std::string& path) {
  try {
    LogReader reader(path);
  } catch (const LogError& e) {
    return e.what();
  }
  return "";
}

TEST(CycleLog, RoundTripIsBitExact) {
  TempDir dir;
  const std::string path = dir.file("run.cglog");
  std::vector<std::uint8_t> buffer(LogWriter::min_buffer_bytes());  // smallest buffer: many flushes
  std::vector<CycleRecord> written;
  std::vector<LogEvent> events;
  {
    LogWriter writer(buffer);
    ASSERT_EQ(writer.open(path, synthetic_header()), WriteStatus::kOk);
    for (int k = 0; k < 200; ++k) {
      if (k % 50 == 0) {
        events.push_back(synthetic_event(k * 0.004, EventKind::kNote, "note " + std::to_string(k)));
        ASSERT_EQ(writer.write(events.back()), WriteStatus::kOk);
      }
      written.push_back(synthetic_record(k));
      ASSERT_EQ(writer.write(written.back()), WriteStatus::kOk);
    }
    ASSERT_EQ(writer.close(), WriteStatus::kOk);
    EXPECT_EQ(writer.stats().records_written, 200u);
    EXPECT_EQ(writer.stats().events_written, 4u);
    EXPECT_EQ(writer.stats().bytes_written, fs::file_size(path));
  }
  // Awkward values survive: NaN (a fault distance), +inf (no person), -0.0 and a subnormal.
  ASSERT_TRUE(std::isnan(written[3].distance_m[3]));
  ASSERT_TRUE(std::isinf(written[0].min_separation_m));
  ASSERT_TRUE(std::signbit(written[0].qd_evasion[0]));

  LogReader reader(path);
  EXPECT_EQ(encoding(reader.header()), encoding([] {
              LogHeader h = synthetic_header();
              h.format.assign(kFormatName);
              return h;
            }()));
  EXPECT_EQ(reader.header().format.view(), kFormatName);
  EXPECT_EQ(reader.header().format_version, kFormatVersion);
  EXPECT_EQ(reader.header().spot_count, testing::kSpots);

  std::size_t records = 0;
  std::size_t event_count = 0;
  for (LogReader::Item item; (item = reader.next()) != LogReader::Item::kEnd;) {
    if (item == LogReader::Item::kRecord) {
      ASSERT_LT(records, written.size());
      const CycleRecord& r = reader.record();
      const CycleRecord& w = written[records];
      EXPECT_EQ(encoding(r), encoding(w)) << "record " << records;
      EXPECT_EQ(std::bit_cast<std::uint64_t>(r.t_s), std::bit_cast<std::uint64_t>(w.t_s));
      EXPECT_EQ(std::bit_cast<std::uint64_t>(r.q_ref[5]), std::bit_cast<std::uint64_t>(w.q_ref[5]));
      EXPECT_EQ(std::bit_cast<std::uint64_t>(r.min_separation_m),
                std::bit_cast<std::uint64_t>(w.min_separation_m));
      ASSERT_EQ(r.distance_m.size(), w.distance_m.size());
      for (std::size_t i = 0; i < r.distance_m.size(); ++i) {
        EXPECT_EQ(std::bit_cast<std::uint64_t>(r.distance_m[i]),
                  std::bit_cast<std::uint64_t>(w.distance_m[i]));
      }
      ++records;
    } else {
      ASSERT_LT(event_count, events.size());
      EXPECT_EQ(encoding(reader.event()), encoding(events[event_count]));
      // Events come in file order, before the record they preceded.
      EXPECT_EQ(records, event_count * 50);
      ++event_count;
    }
  }
  EXPECT_EQ(records, written.size());
  EXPECT_EQ(event_count, events.size());
  EXPECT_FALSE(reader.truncated());
  EXPECT_EQ(reader.valid_bytes(), reader.file_bytes());
}

TEST(CycleLog, FillRecordCopiesInputsAndOutputs) {
  const CycleRecord r = synthetic_record(35);
  EXPECT_EQ(r.cycle, 35);
  EXPECT_EQ(r.counts.size(), static_cast<std::size_t>(testing::kSpots));
  EXPECT_EQ(r.counts[2], static_cast<std::int16_t>((35 * 37 + 2 * 211) % 4096));
  EXPECT_EQ(r.distance_m.size(), static_cast<std::size_t>(testing::kSpots));
  EXPECT_EQ(r.spot_kind.size(), static_cast<std::size_t>(testing::kSpots));
  EXPECT_EQ(r.scan_number, 1035);
  EXPECT_EQ(r.level, static_cast<std::uint8_t>(control::DangerLevel::kStop));
  EXPECT_EQ(override_name(r.override_reason), "minimum_range");
  EXPECT_EQ(r.override_spot, 5);
  EXPECT_EQ(level_name(r.level), "stop");
  EXPECT_EQ(r.robot_seq, 5035);
  EXPECT_EQ(r.robot_status, 3);
  EXPECT_DOUBLE_EQ(r.e_pos[0], 4e-3);
  EXPECT_EQ(phase_name(r.phase), "suspended");
  EXPECT_EQ(level_name(200), "code 200");
}

// Cutting the file anywhere inside its last sample leaves every earlier sample readable.
TEST(CycleLog, TruncatedFileReadsUpToTheLastWholeSample) {
  TempDir dir;
  const std::string whole = dir.file("whole.cglog");
  testing::write_synthetic_log(whole, 5);
  const std::vector<std::uint8_t> bytes = read_bytes(whole);
  labcomm::Encoder encoder;
  encoder.add<LogHeader>();
  const auto record_id = encoder.add<CycleRecord>();
  std::vector<std::uint8_t> last(labcomm::max_packet_size<CycleRecord>());
  const auto encoded = encoder.write(record_id, synthetic_record(4), last);
  ASSERT_TRUE(encoded.ok());
  const std::size_t last_start = bytes.size() - encoded.size;
  ASSERT_TRUE(std::equal(last.begin(), last.begin() + static_cast<std::ptrdiff_t>(encoded.size),
                         bytes.begin() + static_cast<std::ptrdiff_t>(last_start)));

  const std::string cut = dir.file("cut.cglog");
  for (std::size_t size = last_start; size < bytes.size(); ++size) {
    write_bytes(cut, bytes.data(), size);
    LogReader reader(cut);
    std::size_t records = 0;
    std::size_t events = 0;
    for (LogReader::Item item; (item = reader.next()) != LogReader::Item::kEnd;) {
      (item == LogReader::Item::kRecord ? records : events) += 1;
    }
    EXPECT_EQ(records, 4u) << "cut at " << size;
    EXPECT_EQ(events, 1u) << "cut at " << size;
    EXPECT_EQ(reader.truncated(), size > last_start) << "cut at " << size;
    EXPECT_EQ(reader.valid_bytes(), last_start) << "cut at " << size;
  }
}

TEST(CycleLog, FileCutInsideTheHeaderIsRejectedClearly) {
  TempDir dir;
  const std::string whole = dir.file("whole.cglog");
  testing::write_synthetic_log(whole, 1);
  const std::vector<std::uint8_t> bytes = read_bytes(whole);
  const std::string cut = dir.file("cut.cglog");
  write_bytes(cut, bytes.data(), 300);
  EXPECT_NE(error_of(cut).find("log_header"), std::string::npos) << error_of(cut);
}

TEST(CycleLog, ForeignFilesAreRejectedWithAClearError) {
  TempDir dir;
  EXPECT_NE(error_of(dir.file("missing.cglog")).find("cannot be read"), std::string::npos);

  const std::string empty = dir.file("empty");
  write_bytes(empty, nullptr, 0);
  EXPECT_NE(error_of(empty).find("is empty, not a cellguard log"), std::string::npos) << error_of(empty);

  const std::string text = dir.file("text.csv");
  const std::string csv = "t,level\n0,low\n";
  write_bytes(text, reinterpret_cast<const std::uint8_t*>(csv.data()), csv.size());
  EXPECT_NE(error_of(text).find("not a cellguard log"), std::string::npos) << error_of(text);

  std::mt19937 rng(7);
  std::vector<std::uint8_t> noise(4096);
  for (int trial = 0; trial < 50; ++trial) {
    for (auto& b : noise) b = static_cast<std::uint8_t>(rng());
    const std::string garbage = dir.file("garbage");
    write_bytes(garbage, noise.data(), noise.size());
    EXPECT_NE(error_of(garbage).find("not a cellguard log"), std::string::npos) << error_of(garbage);
  }

  // A LabComm stream of another application.
  labcomm::Encoder encoder;
  const auto other = encoder.add<Other>();
  std::vector<std::uint8_t> stream(256);
  std::size_t used = encoder.write_preamble(stream).size;
  used += encoder.write(other, Other{}, std::span(stream).subspan(used)).size;
  const std::string foreign = dir.file("foreign.lc");
  write_bytes(foreign, stream.data(), used);
  const std::string message = error_of(foreign);
  EXPECT_NE(message.find("not a cellguard log"), std::string::npos) << message;
  EXPECT_NE(message.find("robot_state"), std::string::npos) << message;
  EXPECT_NE(message.find(foreign), std::string::npos) << message;
}

// A future version that changed log_header's layout: the reader names the version instead of failing on
// the signature.
TEST(CycleLog, UnknownFormatVersionIsNamed) {
  TempDir dir;
  labcomm::Encoder encoder;
  const auto future = encoder.add<FutureHeader>();
  FutureHeader h;
  h.format.assign(kFormatName);
  std::vector<std::uint8_t> stream(1024);
  std::size_t used = encoder.write_preamble(stream).size;
  used += encoder.write(future, h, std::span(stream).subspan(used)).size;
  const std::string path = dir.file("future.cglog");
  write_bytes(path, stream.data(), used);
  const std::string message = error_of(path);
  EXPECT_NE(message.find("format version " + std::to_string(kFormatVersion + 1) + " is not supported"),
            std::string::npos)
      << message;

  // The same layout with another version number.
  labcomm::Encoder same;
  const auto header = same.add<LogHeader>();
  auto v9 = std::make_unique<LogHeader>(synthetic_header());
  v9->format.assign(kFormatName);
  v9->format_version = 9;
  std::vector<std::uint8_t> bytes(64 * 1024);
  used = same.write_preamble(bytes).size;
  used += same.write(header, *v9, std::span(bytes).subspan(used)).size;
  write_bytes(path, bytes.data(), used);
  EXPECT_NE(error_of(path).find("format version 9 is not supported"), std::string::npos) << error_of(path);
}

// A record as a version-3 build read it back: nothing of what the control thread did outside the step.
CycleRecord as_version_three(CycleRecord record) {
  record.config_version = 0;
  record.controller_reset = false;
  record.link_q_ref.resize(0);
  record.link_qd_ref.resize(0);
  return record;
}

// A record as a version-2 build read it back: no simulator truth (empty, NaN), limit_reasons from limited.
CycleRecord as_version_two(CycleRecord record) {
  record = as_version_three(record);
  record.truth.resize(0);
  record.sep_region.fill(std::numeric_limits<double>::quiet_NaN());
  record.approach_speed_mps = std::numeric_limits<double>::quiet_NaN();
  record.limit_reasons = record.limited ? control::kLimitJoints : control::kLimitNone;
  return record;
}

// Writes the synthetic records 0 .. count-1 in the layout of an older format version (OldRecord: the
// CycleRecordV1, V2 or V3 wrapper, which encodes that version's fields only) and returns them.
template <class OldRecord>
std::vector<CycleRecord> write_old_log(const std::string& path, std::int32_t version, int count) {
  labcomm::Encoder encoder;
  const auto header_id = encoder.add<LogHeader>();
  const auto record_id = encoder.add<OldRecord>();
  auto header = std::make_unique<LogHeader>(synthetic_header());
  header->format.assign(kFormatName);
  header->format_version = version;
  std::vector<std::uint8_t> bytes(256 * 1024);
  std::size_t used = encoder.write_preamble(bytes).size;
  used += encoder.write(header_id, *header, std::span(bytes).subspan(used)).size;
  std::vector<CycleRecord> written;
  for (int k = 0; k < count; ++k) {
    auto old = std::make_unique<OldRecord>();
    old->record = synthetic_record(k);
    written.push_back(old->record);
    // Version 6's truth_separation_m has no place in an older record: it reads back empty.
    if (version < 6) written.back().truth_separation_m.resize(0);
    const auto encoded = encoder.write(record_id, *old, std::span(bytes).subspan(used));
    EXPECT_TRUE(encoded.ok());
    used += encoded.size;
  }
  write_bytes(path, bytes.data(), used);
  return written;
}

// A log written by a version-1 build (its cycle_record has no spot_sigma_m) still reads, field for field,
// with spot_sigma_m empty.
TEST(CycleLog, VersionOneLogsStillRead) {
  TempDir dir;
  const std::string path = dir.file("v1.cglog");
  const std::vector<CycleRecord> written = write_old_log<CycleRecordV1>(path, 1, 3);
  ASSERT_FALSE(written[0].spot_sigma_m.empty());

  LogReader reader(path);
  EXPECT_EQ(reader.header().format_version, 1);
  for (const CycleRecord& expected : written) {
    ASSERT_EQ(reader.next(), LogReader::Item::kRecord);
    CycleRecord without_sigma = as_version_two(expected);
    without_sigma.spot_sigma_m.resize(0);
    EXPECT_EQ(encoding(reader.record()), encoding(without_sigma));
    EXPECT_TRUE(reader.record().spot_sigma_m.empty());
  }
  EXPECT_EQ(reader.next(), LogReader::Item::kEnd);
  EXPECT_FALSE(reader.truncated());
}

// A log written by a version-2 build (no limit_reasons, no simulator truth) still reads, field for field:
// the truth absent (empty, NaN: never zero) and limit_reasons the joints bit where `limited` is set.
TEST(CycleLog, VersionTwoLogsStillRead) {
  TempDir dir;
  const std::string path = dir.file("v2.cglog");
  constexpr int kCount = 40;
  const std::vector<CycleRecord> written = write_old_log<CycleRecordV2>(path, 2, kCount);

  LogReader reader(path);
  EXPECT_EQ(reader.header().format_version, 2);
  int limited = 0;
  for (const CycleRecord& expected : written) {
    ASSERT_EQ(reader.next(), LogReader::Item::kRecord);
    const CycleRecord& r = reader.record();
    EXPECT_EQ(encoding(r), encoding(as_version_two(expected)));
    EXPECT_FALSE(r.spot_sigma_m.empty());
    ASSERT_EQ(r.spot_sigma_m.size(), expected.spot_sigma_m.size());
    EXPECT_EQ(std::bit_cast<std::uint64_t>(r.spot_sigma_m[2]),
              std::bit_cast<std::uint64_t>(expected.spot_sigma_m[2]));
    EXPECT_TRUE(r.truth.empty());
    for (const double sep : r.sep_region) EXPECT_TRUE(std::isnan(sep));
    EXPECT_TRUE(std::isnan(r.approach_speed_mps));
    EXPECT_EQ(r.limit_reasons, r.limited ? control::kLimitJoints : control::kLimitNone);
    if (r.limited) ++limited;
  }
  EXPECT_GT(limited, 0);
  EXPECT_EQ(reader.next(), LogReader::Item::kEnd);
  EXPECT_FALSE(reader.truncated());
  EXPECT_EQ(reader.records_read(), static_cast<std::uint64_t>(kCount));
  EXPECT_EQ(reader.skipped_samples(), 0u);
}

// A log written by a version-3 build (nothing of what the control thread did outside the step) still
// reads, field for field, with those fields absent: configuration version 0, no reset, no link reference.
TEST(CycleLog, VersionThreeLogsStillRead) {
  TempDir dir;
  const std::string path = dir.file("v3.cglog");
  constexpr int kCount = 30;
  const std::vector<CycleRecord> written = write_old_log<CycleRecordV3>(path, 3, kCount);
  ASSERT_EQ(written[2].link_q_ref.size(), kJoints);
  ASSERT_TRUE(written[0].controller_reset);

  LogReader reader(path);
  EXPECT_EQ(reader.header().format_version, 3);
  for (const CycleRecord& expected : written) {
    ASSERT_EQ(reader.next(), LogReader::Item::kRecord);
    const CycleRecord& r = reader.record();
    EXPECT_EQ(r.config_version, 0);
    EXPECT_FALSE(r.controller_reset);
    EXPECT_TRUE(r.link_q_ref.empty());
    EXPECT_TRUE(r.link_qd_ref.empty());
    EXPECT_EQ(encoding(r), encoding(as_version_three(expected)));
    for (const std::int32_t high : r.forced_spots_high) EXPECT_EQ(high, 0);
  }
  EXPECT_EQ(reader.next(), LogReader::Item::kEnd);
  EXPECT_EQ(reader.skipped_samples(), 0u);
}

// A log written by a version-4 build (no forced_spots_high) still reads, field for field, with no spot
// beyond the 32nd counted at d_min.
TEST(CycleLog, VersionFourLogsStillRead) {
  TempDir dir;
  const std::string path = dir.file("v4-old.cglog");
  constexpr int kCount = 30;
  const std::vector<CycleRecord> written = write_old_log<CycleRecordV4>(path, 4, kCount);
  LogReader reader(path);
  EXPECT_EQ(reader.header().format_version, 4);
  for (const CycleRecord& expected : written) {
    ASSERT_EQ(reader.next(), LogReader::Item::kRecord);
    EXPECT_EQ(encoding(reader.record()), encoding(expected));
    for (const std::int32_t high : reader.record().forced_spots_high) EXPECT_EQ(high, 0);
  }
  EXPECT_EQ(reader.next(), LogReader::Item::kEnd);
  EXPECT_EQ(reader.records_read(), static_cast<std::uint64_t>(kCount));
}

// A log written by a version-5 build (no truth_separation_m) still reads, field for field, with the
// truth's separations absent while the truth itself is there.
TEST(CycleLog, VersionFiveLogsStillRead) {
  TempDir dir;
  const std::string path = dir.file("v5.cglog");
  constexpr int kCount = 30;
  const std::vector<CycleRecord> written = write_old_log<CycleRecordV5>(path, 5, kCount);
  ASSERT_FALSE(synthetic_record(0).truth_separation_m.empty());
  LogReader reader(path);
  EXPECT_EQ(reader.header().format_version, 5);
  for (const CycleRecord& expected : written) {
    ASSERT_EQ(reader.next(), LogReader::Item::kRecord);
    EXPECT_EQ(encoding(reader.record()), encoding(expected));
    EXPECT_FALSE(reader.record().truth.empty());
    EXPECT_TRUE(reader.record().truth_separation_m.empty());
  }
  EXPECT_EQ(reader.next(), LogReader::Item::kEnd);
  EXPECT_EQ(reader.records_read(), static_cast<std::uint64_t>(kCount));
}

// Version 5: every spot of a 128-spot table counted at d_min reaches the log, spots 0-31 in forced_spots and
// the others in forced_spots_high, and reads back as written.
TEST(CycleLog, VersionFiveCarriesForcedSpotsBeyondThe32nd) {
  TempDir dir;
  const std::string path = dir.file("v5.cglog");
  std::vector<std::uint8_t> buffer(64 * 1024);
  LogWriter writer(buffer);
  ASSERT_EQ(writer.open(path, testing::synthetic_header(LogSource::kSimulate)), WriteStatus::kOk);
  const std::vector<std::vector<int>> forced{{}, {5}, {31, 32}, {40, 95, 96, 127}};
  for (std::size_t k = 0; k < forced.size(); ++k) {
    CycleRecord record = testing::synthetic_record(static_cast<std::int64_t>(k));
    control::CycleOutput out;
    for (const int spot : forced[k]) out.forced_spots.set(spot);
    fill_outputs(out, record.fate.size(), record);
    ASSERT_EQ(writer.write(record), WriteStatus::kOk);
  }
  ASSERT_EQ(writer.close(), WriteStatus::kOk);

  LogReader reader(path);
  EXPECT_EQ(reader.header().format_version, kFormatVersion);
  for (const std::vector<int>& spots : forced) {
    LogReader::Item item;
    while ((item = reader.next()) == LogReader::Item::kEvent) {
    }
    ASSERT_EQ(item, LogReader::Item::kRecord);
    const CycleRecord& r = reader.record();
    for (int spot = 0; spot < 128; ++spot) {
      const auto word = static_cast<std::uint32_t>(
          spot < 32 ? r.forced_spots : r.forced_spots_high[static_cast<std::size_t>(spot / 32 - 1)]);
      const bool set = ((word >> (spot % 32)) & 1u) != 0;
      EXPECT_EQ(set, std::find(spots.begin(), spots.end(), spot) != spots.end()) << "spot " << spot;
    }
  }
}

// The fields of versions 3 and 4 read back as written: limit_reasons, the truth per spot, the region
// separations (+inf with nobody in the cell) and the approach speed (NaN with nobody); the configuration
// version, the controller's reset and the link's braking reference (six joints or none).
TEST(CycleLog, VersionsThreeAndFourFieldsReadBackAsWritten) {
  TempDir dir;
  const std::string path = dir.file("v3.cglog");
  constexpr int kCount = 60;
  testing::write_synthetic_log(path, kCount, LogSource::kSimulate);
  LogReader reader(path);
  EXPECT_EQ(reader.header().format_version, kFormatVersion);
  std::set<std::uint8_t> codes;
  std::set<std::uint8_t> reasons;
  int nobody = 0, resets = 0, references = 0;
  for (int k = 0; k < kCount;) {
    const LogReader::Item item = reader.next();
    ASSERT_NE(item, LogReader::Item::kEnd);
    if (item != LogReader::Item::kRecord) continue;
    const CycleRecord& r = reader.record();
    const CycleRecord w = synthetic_record(k, LogSource::kSimulate);
    EXPECT_EQ(r.limit_reasons, w.limit_reasons);
    reasons.insert(r.limit_reasons);
    ASSERT_EQ(r.truth.size(), static_cast<std::size_t>(testing::kSpots));
    for (std::size_t i = 0; i < r.truth.size(); ++i) {
      EXPECT_EQ(r.truth[i], static_cast<std::uint8_t>((k + static_cast<int>(i)) % 7));
      codes.insert(r.truth[i]);
    }
    for (std::size_t part = 0; part < kBodyParts; ++part) {
      EXPECT_EQ(std::bit_cast<std::uint64_t>(r.sep_region[part]),
                std::bit_cast<std::uint64_t>(w.sep_region[part]));
    }
    EXPECT_EQ(std::bit_cast<std::uint64_t>(r.approach_speed_mps),
              std::bit_cast<std::uint64_t>(w.approach_speed_mps));
    if (std::isinf(r.sep_region[0])) {
      ++nobody;
      EXPECT_TRUE(std::isnan(r.approach_speed_mps));
    } else {
      EXPECT_FALSE(std::isnan(r.approach_speed_mps));
    }
    EXPECT_EQ(r.config_version, k < 25 ? 1 : 2);
    EXPECT_EQ(r.controller_reset, k % 19 == 0);
    resets += r.controller_reset ? 1 : 0;
    ASSERT_EQ(r.link_q_ref.size(), k % 5 == 2 ? kJoints : 0u);
    ASSERT_EQ(r.link_qd_ref.size(), r.link_q_ref.size());
    for (std::size_t j = 0; j < r.link_q_ref.size(); ++j) {
      EXPECT_EQ(std::bit_cast<std::uint64_t>(r.link_q_ref[j]), std::bit_cast<std::uint64_t>(w.link_q_ref[j]));
      EXPECT_EQ(std::bit_cast<std::uint64_t>(r.link_qd_ref[j]),
                std::bit_cast<std::uint64_t>(w.link_qd_ref[j]));
    }
    references += r.link_q_ref.empty() ? 0 : 1;
    ++k;
  }
  EXPECT_EQ(resets, 4);       // 0, 19, 38, 57
  EXPECT_EQ(references, 12);  // 2, 7, ..., 57
  EXPECT_EQ(codes.size(), 7u);
  EXPECT_EQ(reasons, (std::set<std::uint8_t>{0, control::kLimitJoints, control::kLimitPresence,
                                             control::kLimitJoints | control::kLimitPresence}));
  EXPECT_GT(nobody, 0);

  // A real log: the truth absent, not zero.
  const std::string real = dir.file("real.cglog");
  testing::write_synthetic_log(real, 5, LogSource::kDaemon);
  LogReader real_reader(real);
  for (LogReader::Item item; (item = real_reader.next()) != LogReader::Item::kEnd;) {
    if (item != LogReader::Item::kRecord) continue;
    EXPECT_TRUE(real_reader.record().truth.empty());
    for (const double sep : real_reader.record().sep_region) EXPECT_TRUE(std::isnan(sep));
    EXPECT_TRUE(std::isnan(real_reader.record().approach_speed_mps));
  }
}

TEST(CycleLog, TruthAndBodyPartNames) {
  EXPECT_EQ(truth_name(static_cast<std::uint8_t>(TruthHit::kNone)), "none");
  EXPECT_EQ(truth_name(static_cast<std::uint8_t>(TruthHit::kRobot)), "robot");
  EXPECT_EQ(truth_name(static_cast<std::uint8_t>(TruthHit::kCell)), "cell");
  EXPECT_EQ(truth_name(static_cast<std::uint8_t>(TruthHit::kPersonHead)), "person:head");
  EXPECT_EQ(truth_name(static_cast<std::uint8_t>(TruthHit::kPersonTorso)), "person:torso");
  EXPECT_EQ(truth_name(static_cast<std::uint8_t>(TruthHit::kPersonArm)), "person:arm");
  EXPECT_EQ(truth_name(static_cast<std::uint8_t>(TruthHit::kPersonLeg)), "person:leg");
  EXPECT_EQ(truth_name(99), "code 99");
  EXPECT_EQ(body_part_name(static_cast<std::uint8_t>(BodyPart::kHead)), "head");
  EXPECT_EQ(body_part_name(static_cast<std::uint8_t>(BodyPart::kLeg)), "leg");
  EXPECT_EQ(body_part_name(4), "code 4");
}

TEST(CycleLog, RotationKeepsEveryFileSelfContained) {
  TempDir dir;
  const std::string path = dir.file("run.cglog");
  std::vector<std::uint8_t> buffer(LogWriter::min_buffer_bytes() * 4);
  const auto header = synthetic_header();
  WriterOptions options;
  std::uint64_t header_bytes = 0;
  {
    LogWriter probe(buffer);
    ASSERT_EQ(probe.open(dir.file("probe"), header), WriteStatus::kOk);
    header_bytes = probe.file_bytes();
  }
  const std::size_t record_bytes = labcomm::encoded_size(synthetic_record(0)) + 4;
  options.max_file_bytes = header_bytes + 6 * record_bytes;
  options.keep_files = 2;
  LogWriter writer(buffer, options);
  ASSERT_EQ(writer.open(path, header), WriteStatus::kOk);
  constexpr int kRecords = 100;
  for (int k = 0; k < kRecords; ++k) ASSERT_EQ(writer.write(synthetic_record(k)), WriteStatus::kOk);
  ASSERT_EQ(writer.close(), WriteStatus::kOk);
  EXPECT_GT(writer.stats().files_started, 3u);
  EXPECT_EQ(writer.stats().records_written, static_cast<std::uint64_t>(kRecords));

  EXPECT_FALSE(fs::exists(path + ".3"));
  std::int64_t next_cycle = -1;
  std::int32_t previous_index = -1;
  for (const std::string& file : {path + ".2", path + ".1", path}) {
    ASSERT_TRUE(fs::exists(file)) << file;
    EXPECT_LE(fs::file_size(file), options.max_file_bytes) << file;
    LogReader reader(file);  // each file opens on its own: signatures and header again
    EXPECT_EQ(reader.header().spot_count, header.spot_count);
    EXPECT_EQ(reader.header().config_text, header.config_text);
    if (previous_index >= 0) {
      EXPECT_EQ(reader.header().file_index, previous_index + 1);
    }
    previous_index = reader.header().file_index;
    std::size_t records = 0;
    while (reader.next() == LogReader::Item::kRecord) {
      if (next_cycle >= 0) {
        EXPECT_EQ(reader.record().cycle, next_cycle) << file;
      }
      next_cycle = reader.record().cycle + 1;
      ++records;
    }
    EXPECT_FALSE(reader.truncated());
    EXPECT_GE(records, 1u);
  }
  EXPECT_EQ(previous_index, static_cast<std::int32_t>(writer.stats().files_started) - 1);
  EXPECT_EQ(next_cycle, kRecords);
}

TEST(CycleLog, FullDiskIsReportedAndCountedWithoutThrowing) {
  if (!fs::exists("/dev/full")) GTEST_SKIP() << "no /dev/full";
  std::vector<std::uint8_t> buffer(LogWriter::min_buffer_bytes() * 2);
  LogWriter writer(buffer);
  EXPECT_EQ(writer.open("/dev/full", synthetic_header()), WriteStatus::kWriteFailed);
  EXPECT_EQ(writer.stats().last_errno, ENOSPC);
  int failures = 0;
  constexpr int kRecords = 50;
  for (int k = 0; k < kRecords; ++k) {
    if (writer.write(synthetic_record(k)) == WriteStatus::kWriteFailed) ++failures;
  }
  EXPECT_GT(failures, 0);
  EXPECT_EQ(writer.write(synthetic_event(1.0, EventKind::kRecordsDropped, "disk full")),
            WriteStatus::kOk);  // buffered
  EXPECT_EQ(writer.flush(), WriteStatus::kWriteFailed);
  EXPECT_EQ(writer.stats().records_written, 0u);
  EXPECT_EQ(writer.stats().records_lost, static_cast<std::uint64_t>(kRecords));
  EXPECT_EQ(writer.stats().events_lost, 1u);
  EXPECT_GE(writer.stats().write_errors, static_cast<std::uint64_t>(failures) + 1);
  EXPECT_EQ(writer.stats().last_errno, ENOSPC);
  EXPECT_EQ(writer.buffered_bytes(), 0u);
  EXPECT_EQ(writer.close(), WriteStatus::kWriteFailed);
  EXPECT_EQ(writer.write(synthetic_record(0)), WriteStatus::kNotOpen);
}

TEST(CycleLog, WriterRefusesABufferThatCannotHoldARecord) {
  std::vector<std::uint8_t> buffer(LogWriter::min_buffer_bytes() - 1);
  EXPECT_THROW(LogWriter writer(buffer), std::invalid_argument);
}

TEST(CycleLog, OpenFailureThrowsLogErrorNamingTheFile) {
  std::vector<std::uint8_t> buffer(LogWriter::min_buffer_bytes());
  LogWriter writer(buffer);
  try {
    writer.open("/nonexistent-dir/run.cglog", synthetic_header());
    FAIL() << "no error";
  } catch (const LogError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent-dir/run.cglog"), std::string::npos);
  }
}

}  // namespace
}  // namespace cellguard::cyclelog
