// Writing records (with flushes and rotations) does not touch the heap. A separate binary: it replaces the
// global allocation functions.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <vector>

#include "drivers/cyclelog/log_writer.hpp"
#include "tests/cyclelog/synthetic_log.hpp"
#include "tests/support/allocation_counter.hpp"

namespace cellguard::cyclelog {
namespace {

namespace fs = std::filesystem;

TEST(CycleLogAllocation, WritingRecordsDoesNotAllocate) {
  const fs::path dir = fs::temp_directory_path() / ("cyclelog_alloc_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string path = (dir / "run.cglog").string();

  std::vector<CycleRecord> records;
  for (int k = 0; k < 2000; ++k) records.push_back(testing::synthetic_record(k));
  const LogEvent event = testing::synthetic_event(1.0, EventKind::kNote, "checkpoint");

  std::vector<std::uint8_t> buffer(16 * 1024);
  WriterOptions options;
  options.max_file_bytes = 200 * 1024;  // several rotations in 2000 records
  options.keep_files = 2;
  LogWriter writer(buffer, options);
  ASSERT_EQ(writer.open(path, testing::synthetic_header()), WriteStatus::kOk);

  const cellguard::testing::AllocationCounter counter;
  for (std::size_t k = 0; k < records.size(); ++k) {
    ASSERT_EQ(writer.write(records[k]), WriteStatus::kOk);
    if (k % 100 == 0) {
      ASSERT_EQ(writer.write(event), WriteStatus::kOk);
      ASSERT_EQ(writer.flush(), WriteStatus::kOk);
    }
  }
  ASSERT_EQ(writer.flush(), WriteStatus::kOk);
  const long allocations = counter.count();
  EXPECT_EQ(allocations, 0);
  EXPECT_GT(writer.stats().files_started, 2u);
  writer.close();
  fs::remove_all(dir);
}

TEST(CycleLogAllocation, WritingToAFullDiskDoesNotAllocate) {
  if (!fs::exists("/dev/full")) GTEST_SKIP() << "no /dev/full";
  const CycleRecord record = testing::synthetic_record(1);
  std::vector<std::uint8_t> buffer(16 * 1024);
  LogWriter writer(buffer);
  writer.open("/dev/full", testing::synthetic_header());
  const cellguard::testing::AllocationCounter counter;
  for (int k = 0; k < 500; ++k) writer.write(record);
  writer.flush();
  EXPECT_EQ(counter.count(), 0);
  EXPECT_GT(writer.stats().records_lost, 0u);
}

}  // namespace
}  // namespace cellguard::cyclelog
