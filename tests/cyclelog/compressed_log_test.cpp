// The compressed cycle log: the same samples bit for bit, a torn last block, a damaged block, rotation.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "drivers/cyclelog/compressed_blocks.hpp"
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
using testing::synthetic_event;
using testing::synthetic_header;
using testing::synthetic_record;

fs::path temp_dir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  fs::path path =
      fs::temp_directory_path() / ("compressed_log_test_" + std::to_string(::getpid()) + "_" + info->name());
  fs::remove_all(path);
  fs::create_directories(path);
  return path;
}

std::vector<std::uint8_t> read_bytes(const fs::path& path) { return testing::read_bytes(path.string()); }

void write_bytes(const fs::path& path, const std::vector<std::uint8_t>& bytes, std::size_t size) {
  testing::write_bytes(path.string(), bytes.data(), size);
}

// Every sample of a log, encoded, in file order (records and events apart by a leading tag).
std::vector<std::vector<std::uint8_t>> samples_of(const fs::path& path, bool* truncated = nullptr) {
  LogReader reader(path.string());
  std::vector<std::vector<std::uint8_t>> out;
  for (LogReader::Item item; (item = reader.next()) != LogReader::Item::kEnd;) {
    std::vector<std::uint8_t> bytes =
        item == LogReader::Item::kRecord ? encoding(reader.record()) : encoding(reader.event());
    bytes.insert(bytes.begin(), item == LogReader::Item::kRecord ? 'r' : 'e');
    out.push_back(std::move(bytes));
  }
  if (truncated != nullptr) *truncated = reader.truncated();
  return out;
}

// 600 records with an event every 70, through a buffer that holds about 20 records: many blocks, and
// records blocks broken by events.
void write_log(const fs::path& path, int level, WriterOptions options = {}) {
  std::vector<std::uint8_t> buffer(LogWriter::min_buffer_bytes() * 2 +
                                   20 * labcomm::encoded_size(synthetic_record(0)));
  options.compression_level = level;
  LogWriter writer(buffer, options);
  ASSERT_EQ(writer.open(path.string(), synthetic_header()), WriteStatus::kOk);
  for (int k = 0; k < 600; ++k) {
    if (k % 70 == 0) {
      ASSERT_EQ(writer.write(synthetic_event(k * 0.004, EventKind::kNote, "note")), WriteStatus::kOk);
    }
    ASSERT_EQ(writer.write(synthetic_record(k)), WriteStatus::kOk);
  }
  ASSERT_EQ(writer.close(), WriteStatus::kOk);
  if (options.max_file_bytes == 0) {
    EXPECT_EQ(writer.stats().bytes_written, fs::file_size(path));
  }
  EXPECT_EQ(writer.stats().records_written, 600u);
}

TEST(CompressedLog, ReadsBackTheSamplesOfThePlainLogBitForBit) {
  const fs::path dir = temp_dir();
  write_log(dir / "plain.cglog", 0);
  write_log(dir / "packed.cglog", 3);
  const auto packed_bytes = read_bytes(dir / "packed.cglog");
  ASSERT_TRUE(starts_compressed(packed_bytes));
  EXPECT_FALSE(starts_compressed(read_bytes(dir / "plain.cglog")));
  EXPECT_LT(packed_bytes.size(), fs::file_size(dir / "plain.cglog"));

  const auto plain = samples_of(dir / "plain.cglog");
  ASSERT_EQ(plain.size(), 609u);
  EXPECT_EQ(samples_of(dir / "packed.cglog"), plain);
  LogReader header((dir / "packed.cglog").string());
  EXPECT_TRUE(header.compressed());
  EXPECT_EQ(header.header().config_text, synthetic_header().config_text);
  fs::remove_all(dir);
}

// The block header of the last block of a compressed file, found by walking the blocks.
std::size_t last_block_start(const std::vector<std::uint8_t>& bytes) {
  std::size_t at = kCompressedMagic.size();
  std::size_t last = at;
  while (at + kBlockHeaderBytes <= bytes.size()) {
    last = at;
    const std::size_t stored = (std::size_t{bytes[at + 8]} << 24) | (std::size_t{bytes[at + 9]} << 16) |
                               (std::size_t{bytes[at + 10]} << 8) | std::size_t{bytes[at + 11]};
    at += kBlockHeaderBytes + stored;
  }
  EXPECT_EQ(at, bytes.size());
  return last;
}

TEST(CompressedLog, AFileCutInsideItsLastBlockReadsEveryBlockBefore) {
  const fs::path dir = temp_dir();
  write_log(dir / "packed.cglog", 3);
  const auto bytes = read_bytes(dir / "packed.cglog");
  const std::size_t last = last_block_start(bytes);
  // The whole file without its last block: what a cut anywhere inside that block must read.
  write_bytes(dir / "before.cglog", bytes, last);
  bool truncated = true;
  const auto before = samples_of(dir / "before.cglog", &truncated);
  EXPECT_FALSE(truncated);
  const auto whole = samples_of(dir / "packed.cglog");
  ASSERT_LT(before.size(), whole.size());
  ASSERT_TRUE(std::equal(before.begin(), before.end(), whole.begin()));

  const std::size_t step = std::max<std::size_t>(1, (bytes.size() - last) / 40);
  for (std::size_t size = last + 1; size < bytes.size(); size += step) {
    write_bytes(dir / "cut.cglog", bytes, size);
    EXPECT_EQ(samples_of(dir / "cut.cglog", &truncated), before) << "cut at " << size;
    EXPECT_TRUE(truncated) << "cut at " << size;
    LogReader reader((dir / "cut.cglog").string());
    while (reader.next() != LogReader::Item::kEnd) {
    }
    EXPECT_EQ(reader.valid_bytes(), last) << "cut at " << size;
  }
  fs::remove_all(dir);
}

TEST(CompressedLog, ADamagedBlockIsAnErrorNamingWhere) {
  const fs::path dir = temp_dir();
  write_log(dir / "packed.cglog", 3);
  auto bytes = read_bytes(dir / "packed.cglog");
  const std::size_t last = last_block_start(bytes);
  bytes[last + kBlockHeaderBytes + 20] ^= 0x5a;  // inside the last block's frame
  write_bytes(dir / "damaged.cglog", bytes, bytes.size());
  try {
    samples_of(dir / "damaged.cglog");
    ADD_FAILURE() << "a damaged block was read";
  } catch (const LogError& e) {
    EXPECT_NE(std::string(e.what()).find("damaged block"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("at byte " + std::to_string(last)), std::string::npos) << e.what();
  }
  bytes = read_bytes(dir / "packed.cglog");
  bytes[last] = 7;  // no such block kind
  write_bytes(dir / "kind.cglog", bytes, bytes.size());
  EXPECT_THROW(samples_of(dir / "kind.cglog"), LogError);
  fs::remove_all(dir);
}

TEST(CompressedLog, RotatedFilesAreEachACompressedLogOfTheirOwn) {
  const fs::path dir = temp_dir();
  WriterOptions options;
  options.max_file_bytes = 12 * 1024;
  options.keep_files = 50;
  write_log(dir / "run.cglog", 3, options);
  std::vector<fs::path> files;
  for (int i = 50; i >= 1; --i) {
    if (fs::exists(dir / ("run.cglog." + std::to_string(i))))
      files.push_back(dir / ("run.cglog." + std::to_string(i)));
  }
  files.push_back(dir / "run.cglog");
  ASSERT_GE(files.size(), 3u);
  std::int64_t next_cycle = 0;
  for (const fs::path& file : files) {
    EXPECT_TRUE(starts_compressed(read_bytes(file))) << file;
    LogReader reader(file.string());
    for (LogReader::Item item; (item = reader.next()) != LogReader::Item::kEnd;) {
      if (item != LogReader::Item::kRecord) continue;
      EXPECT_EQ(reader.record().cycle, next_cycle) << file;
      next_cycle = reader.record().cycle + 1;
    }
    EXPECT_FALSE(reader.truncated()) << file;
  }
  EXPECT_EQ(next_cycle, 600);
  fs::remove_all(dir);
}

TEST(CompressedLog, ALevelOutsideZstdsRangeIsRefused) {
  const fs::path dir = temp_dir();
  std::vector<std::uint8_t> buffer(LogWriter::min_buffer_bytes());
  WriterOptions options;
  options.compression_level = 99;
  LogWriter writer(buffer, options);
  EXPECT_THROW((void)writer.open((dir / "x.cglog").string(), synthetic_header()), LogError);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace cellguard::cyclelog
