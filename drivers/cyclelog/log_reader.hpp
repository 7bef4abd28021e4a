#pragma once
// Reads a cycle log (docs/log-format.md) sample by sample, without loading the file whole. A log whose
// writer stopped in the middle of a sample reads up to its last whole sample and reports truncated().

#include <cstdint>
#include <cstdio>
#include <map>
#include <memory>
#include <string>
#include <tuple>
#include <vector>

#include "drivers/cyclelog/compressed_blocks.hpp"
#include "drivers/cyclelog/log_samples.hpp"
#include "drivers/labcomm/decoder.hpp"
#include "drivers/labcomm/packet.hpp"

namespace cellguard::cyclelog {

class LogReader {
 public:
  enum class Item : std::uint8_t { kRecord, kEvent, kEnd };

  // Opens `path` and reads up to and including its log_header. Throws LogError (one line, naming the
  // file) when the file cannot be read, is not a cellguard log, has a format version this build does not
  // read, or ends before its header is whole.
  explicit LogReader(const std::string& path);
  ~LogReader();
  LogReader(const LogReader&) = delete;
  LogReader& operator=(const LogReader&) = delete;

  [[nodiscard]] const LogHeader& header() const noexcept { return *header_; }

  // The next record or event in file order; kEnd at the end of the file. Samples of types this build does
  // not know are skipped (counted in skipped_samples()). A later log_header (files concatenated) replaces
  // header(). Throws LogError for a damaged sample in the middle of the file.
  Item next();
  [[nodiscard]] const CycleRecord& record() const noexcept { return record_; }
  [[nodiscard]] const LogEvent& event() const noexcept { return event_; }
  // The reloaded configuration of `version` when the file held it up to here (ConfigSnapshot; next() reads
  // them as they come, without returning them), else nullptr.
  [[nodiscard]] const ConfigSnapshot* config_snapshot(std::int64_t version) const noexcept;
  // The configuration versions of the snapshots read so far, in ascending order.
  [[nodiscard]] std::vector<std::int64_t> config_snapshot_versions() const;

  // After kEnd: whether the file ended inside a sample, and how many bytes are whole samples.
  [[nodiscard]] bool truncated() const noexcept { return truncated_; }
  // Of a compressed log (docs/log-format.md), the bytes of the file up to its last whole block read.
  [[nodiscard]] std::uint64_t valid_bytes() const noexcept;
  [[nodiscard]] bool compressed() const noexcept { return decompressor_ != nullptr; }
  [[nodiscard]] std::uint64_t file_bytes() const noexcept { return file_bytes_; }
  [[nodiscard]] std::uint64_t records_read() const noexcept { return records_read_; }
  [[nodiscard]] std::uint64_t events_read() const noexcept { return events_read_; }
  [[nodiscard]] std::uint64_t skipped_samples() const noexcept { return skipped_; }
  [[nodiscard]] const std::string& path() const noexcept { return path_; }

 private:
  enum class Framing : std::uint8_t { kPacket, kEnd, kTruncated, kBroken };
  Framing next_packet(labcomm::Packet& packet);
  bool fill();
  [[noreturn]] void fail(const std::string& what) const;
  void read_header();
  void check_header_version(const labcomm::Packet& packet) const;
  void check_version(std::int32_t version, const std::string& where) const;
  // A record layout of an older format version, read through a decoder of its own (its SAMPLE_DEF has
  // another signature than this build's cycle_record).
  template <std::int32_t Version>
  struct OldLayout {
    labcomm::Decoder decoder;
    labcomm::IncomingSample<CycleRecordOfVersion<Version>> sample =
        decoder.add<CycleRecordOfVersion<Version>>();
    std::unique_ptr<CycleRecordOfVersion<Version>> decoded =
        std::make_unique<CycleRecordOfVersion<Version>>();
  };
  // The packet through `layout`'s decoder (every decoder sees every packet: VERSION and SAMPLE_DEFs); when
  // it is that version's record, decoded into record_ with the fields the version lacks set as absent.
  template <std::int32_t Version>
  bool take_old_record(OldLayout<Version>& layout, const labcomm::Packet& packet, std::uint64_t at);

  std::string path_;
  std::FILE* file_ = nullptr;
  std::unique_ptr<BlockDecompressor> decompressor_;  // a compressed log's blocks
  std::vector<std::uint8_t> window_;
  std::size_t begin_ = 0;
  std::size_t end_ = 0;
  bool eof_ = false;

  labcomm::Decoder decoder_;
  labcomm::IncomingSample<LogHeader> header_sample_;
  labcomm::IncomingSample<CycleRecord> record_sample_;
  labcomm::IncomingSample<LogEvent> event_sample_;
  labcomm::IncomingSample<ConfigSnapshot> snapshot_sample_;
  std::map<std::int64_t, std::unique_ptr<ConfigSnapshot>> snapshots_;
  // Records of format versions 1 to 5.
  std::tuple<OldLayout<1>, OldLayout<2>, OldLayout<3>, OldLayout<4>, OldLayout<5>> old_layouts_;
  std::map<std::uint32_t, std::string> defined_names_;  // the file's sample ids
  std::uint32_t foreign_header_id_ = 0;                 // a log_header defined with another layout (0: none)

  std::unique_ptr<LogHeader> header_;
  CycleRecord record_;
  LogEvent event_;
  bool truncated_ = false;
  std::uint64_t consumed_ = 0;
  std::uint64_t file_bytes_ = 0;
  std::uint64_t records_read_ = 0;
  std::uint64_t events_read_ = 0;
  std::uint64_t skipped_ = 0;
};

}  // namespace cellguard::cyclelog
